#!/usr/bin/env bash
# The largest Courant number at which the truck-in-duct LES case runs stably: vehaero-flow on the
# case of benchmarks/support/truck_les_case.sh (Smagorinsky, central + 5 % upwind, AB2) on each mesh
# type, impulsively started, to --end-time at each target Courant number in turn; prints for each
# run whether it finished, the steps, the largest kinetic energy over the run relative to the
# initial one, the largest Courant number per unit time step over the run (1/s; flow-determined, so
# equal for all stable runs of one mesh) and the wall time per simulated second. (The divergence guard stops a blown-up run:
# a speed above 100 times the inflow's, or a NaN.)
#
#   benchmarks/time_step/courant_runs.sh [--elements "hexa tetra mixed"] [--size 0.5]
#        [--courant "0.5 0.6 0.7 0.8 0.9 1.0"] [--end-time 3] [--build build] [--work out/courant_runs]
set -euo pipefail
cd "$(dirname "$0")/../.."
elements="hexa tetra mixed" size=0.5 courants="0.5 0.6 0.7 0.8 0.9 1.0" end_time=3 build=build
work=out/courant_runs
while [ $# -gt 0 ]; do
  case "$1" in
    --elements) elements=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --courant) courants=$2; shift 2 ;;
    --end-time) end_time=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    *) echo "courant_runs.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
for app in vehaero-mesh vehaero-flow; do
  [ -x "$build/apps/$app" ] || { echo "courant_runs.sh: $build/apps/$app not built" >&2; exit 2; }
done
source benchmarks/support/truck_les_case.sh
mkdir -p "$work"
work=$(cd "$work" && pwd)
printf '%-6s %6s %9s %7s %16s %12s %14s\n' mesh C finished steps "max KE / KE(0)" "max Co/dt" "wall per sim. s"
for el in $elements; do
  mesh=$work/truck_${el}_${size}.cgns
  [ -f "$mesh" ] || "$build/apps/vehaero-mesh" --size "$size" --elements "$el" --output "$mesh" > "$work/mesh_${el}.log"
  for c in $courants; do
    run=$work/${el}_C${c}
    mkdir -p "$run"
    write_truck_les_case "$run/case.toml" "$mesh" "$end_time"
    printf '\n[flow.time_step]\ncourant = %s\n' "$c" >> "$run/case.toml"
    finished=yes
    "$build/apps/vehaero-flow" "$run/case.toml" --output-dir "$run" > "$run/log" 2>&1 || finished=no
    python3 - "$run/history.csv" "$el" "$c" "$finished" <<'PY'
import csv, sys
path, el, c, finished = sys.argv[1:5]
try:
    rows = list(csv.DictReader(l for l in open(path) if not l.startswith("#")))
except FileNotFoundError:
    rows = []
if not rows:  # stopped by the divergence guard before the history was written
    print(f"{el:<6} {c:>6} {finished:>9} {'-':>7} {'-':>16} {'-':>12} {'-':>14}")
    sys.exit(0)
ke = [float(r["kinetic_energy"]) for r in rows]
# The Courant number per unit time step, max_i sum_j |mdot_ij| / (2 rho V_i): set by the flow, so the
# same at every target Courant number while the scheme is stable; a local instability shows as a
# growing rate (the Courant control then shortens the step) long before the energy changes.
rate = [float(r["courant"]) / float(r["dt"]) for r in rows]
wall = sum(float(r["wall_seconds"]) for r in rows)
sim = float(rows[-1]["time"])
print(f"{el:<6} {c:>6} {finished:>9} {len(rows):>7} {max(ke) / ke[0]:>16.4f} {max(rate):>12.1f} {wall / sim:>14.2f}")
PY
  done
done
