#!/usr/bin/env bash
# reduced_models.sh CROSSWIND QUASI_STEADY COMPARE_CSV SOURCE_DIR WORK
set -euo pipefail
crosswind=$1 quasi_steady=$2 compare=$3 src=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
ex="$src/examples/crosswind_truck"
fail() { echo "FAILED: $*" >&2; exit 1; }

# 1. --aero quasi-steady = vehaero-quasi-steady with the same table and the same wind (quasi_steady.toml
#    is coupled.toml's region; --ramp-length 20 its edges), 6 s. Both integrate the same equations with
#    the same step; they differ in the order the start is trimmed, which leaves ~1e-10 of each column's
#    scale (measured 6e-11 in Y, 3e-10 in M_z): 1e-8 fails on any real difference.
"$crosswind" "$ex/coupled.toml" --aero quasi-steady --output-dir "$work/qs" >"$work/qs.log"
"$quasi_steady" "$ex/quasi_steady.toml" --output-dir "$work/qs_app" --ramp-length 20 --duration 6 \
  --coefficients "$ex/truck_coefficients_les_size05.csv" >"$work/qs_app.log" 2>&1
"$compare" "$work/qs/coupled_quasi_steady.csv" "$work/qs_app/quasi_steady.csv" 1e-8 || fail "quasi-steady differs"

# 2. --aero strip with the committed calibration: outputs, finite peaks, the yaw-moment peak named.
"$crosswind" "$ex/coupled.toml" --aero strip --output-dir "$work/strip" >"$work/strip.log"
for f in coupled_strip.csv coupled_strip_summary.toml; do
  [ -s "$work/strip/$f" ] || fail "no $f"
done
grep -q "peak yaw moment" "$work/strip.log" || fail "no summary line"
if grep -qiE "nan|inf" "$work/strip/coupled_strip_summary.toml"; then fail "non-finite summary"; fi

# 3. A case without [reduced_order] lags: refused, naming the case and the table.
sed -e '/^lags = /d' -e "s#\"truck_#\"$ex/truck_#" -e "s#\"../vehicles#\"$src/examples/vehicles#" \
  "$ex/coupled.toml" >"$work/no_lags.toml"
if "$crosswind" "$work/no_lags.toml" --aero strip --output-dir "$work/no_lags" >"$work/no_lags.log" 2>&1; then
  fail "a case without lags was accepted"
fi
grep -q "no_lags.toml.*reduced_order.*lags" "$work/no_lags.log" || { cat "$work/no_lags.log"; fail "error does not name the table"; }
echo "reduced-order models: all checks passed"
