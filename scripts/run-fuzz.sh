#!/usr/bin/env bash
# Builds the libFuzzer harnesses of the readers (fuzz/) with clang-14, AddressSanitizer and UBSan,
# and runs each on its seed corpus for RUNS inputs (default 100000). Not part of the test suite.
#   VEHAERO_FUZZ=ON bash scripts/setup.sh     # once: clang-14 and the libFuzzer runtime
#   bash scripts/run-fuzz.sh [build-dir]      # default build-fuzz
# FUZZERS chooses harnesses (default: the four readers; fuzz_app_cases, the apps' case readers on top
# of fuzz_case_file, needs the whole library built and is run only when named), RUNS the inputs per harness, JOBS the parallel
# libFuzzer workers per harness (default 1). Findings (crash-*, timeout-*, oom-* files) go to
# <build-dir>/findings/<harness>/; a finding makes the script fail. The corpus grown by a run stays
# in <build-dir>/corpus/<harness>/ and seeds the next run.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
build=${1:-build-fuzz}
runs=${RUNS:-100000}
fuzzers=${FUZZERS:-"fuzz_case_file fuzz_tir_file fuzz_coefficient_csv fuzz_cgns_mesh"}

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
  -DCMAKE_CXX_COMPILER=clang++-14 -DVEHAERO_FUZZ=ON -DVEHAERO_BUILD_TESTS=OFF -DVEHAERO_BUILD_APPS=OFF \
  -DVEHAERO_BUILD_BENCHMARKS=OFF >/dev/null
# shellcheck disable=SC2086  # the list of harnesses is split on purpose
cmake --build "$build" --target $fuzzers fuzz_make_cgns_seeds -j"$(nproc)"
build=$(cd "$build" && pwd)

# Seeds: the examples' files of each kind (and, for CGNS, generated box meshes).
seed() {
  local name=$1
  shift
  mkdir -p "$build/corpus/$name"
  for f in "$@"; do cp "$f" "$build/corpus/$name/seed_$(basename "$f")"; done
}
for name in fuzz_case_file fuzz_app_cases; do
  seed $name "$src"/examples/*/*.toml "$src"/tests/flow_app/*.toml "$src"/tests/crosswind_app/*.toml
done
seed fuzz_tir_file "$src"/examples/tyres/*.tir
seed fuzz_coefficient_csv "$src"/examples/crosswind_truck/*.csv
mkdir -p "$build/corpus/fuzz_cgns_mesh"
"$build/fuzz/fuzz_make_cgns_seeds" "$build/corpus/fuzz_cgns_mesh"

export ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for name in $fuzzers; do
  findings="$build/findings/$name"
  mkdir -p "$findings"
  log="$build/findings/$name.log"
  echo "run-fuzz: $name, $runs inputs"
  # -timeout: an input that takes more than 10 s is a hang; -rss_limit_mb: more than 2 GB is a finding.
  if ! "$build/fuzz/$name" -runs="$runs" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -artifact_prefix="$findings/" -print_final_stats=1 "$build/corpus/$name" >"$log" 2>&1; then
    status=1
  fi
  grep -E "^(Done|stat::number_of_executed_units|==[0-9]+==ERROR|SUMMARY)" "$log" || true
  if ls "$findings"/crash-* "$findings"/timeout-* "$findings"/oom-* "$findings"/leak-* >/dev/null 2>&1; then
    echo "run-fuzz: $name: findings in $findings (log $log)" >&2
    status=1
  fi
done
exit $status
