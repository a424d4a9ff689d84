#!/usr/bin/env bash
# Measures the inputs of the strong-scaling model (scaling_model.py) into benchmarks/scaling_model/inputs/.
#
#   bash benchmarks/scaling_model/measure.sh [BUILD_DIR] [STEP...]
#
# BUILD_DIR (default: the repository's build/) is a Release build with the benchmarks. STEP is any
# of partitions, pingpong, phases, instep, les, pairs (default: all, in that order). Everything runs
# one after the other under nice -n 10 (the partitions of the 3.3 M-node mesh take minutes and several GB; a 1 M-node step
# with the solver comparison a few minutes).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../../build}  # relative paths are relative to the current directory
shift || true
steps=("$@")
[ ${#steps[@]} -eq 0 ] && steps=(partitions pingpong phases instep les pairs)
bench=$build/benchmarks
for b in bench_partition_parts bench_mpi_pingpong bench_flow_step bench_les_step; do
  [ -x "$bench/$b" ] || { echo "measure.sh: no $bench/$b (build the benchmarks first)" >&2; exit 1; }
done
out=$here/inputs
mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
run() { echo "+ $*" >&2; nice -n 10 "$@"; }
stamp() { echo "# $(date -u +%FT%TZ), load average $(cut -d' ' -f1-3 /proc/loadavg)"; }

for step in "${steps[@]}"; do
  case $step in
    partitions)
      # The paper's mesh size (3.3 M vertices) in 16 ... 1024 parts, and the 2-rank partitions of the
      # 400 k- and 1 M-node meshes of the 1 -> 2 rank check.
      { stamp; run "$bench/bench_partition_parts" --size 3.33 --parts 16,32,64,128,256,512,1024 \
          --csv "$out/partitions_size3.33_tetra.csv"; } > "$out/partitions_size3.33_tetra.txt"
      { stamp; run "$bench/bench_partition_parts" --target-nodes 400000 --parts 2 \
          --csv "$out/partitions_400k_tetra.csv"; } > "$out/partitions_400k_tetra.txt"
      { stamp; run "$bench/bench_partition_parts" --target-nodes 1000000 --parts 2 \
          --csv "$out/partitions_1M_tetra.csv"; } > "$out/partitions_1M_tetra.txt"
      ;;
    pingpong)
      { stamp; run mpiexec -np 2 "$bench/bench_mpi_pingpong" --csv "$out/pingpong.csv"; } > "$out/pingpong.txt"
      ;;
    phases)
      # 1 rank: the phase split (paper's mode: 200 fixed ICCG iterations) and the solvers to 1e-6,
      # with GAMG's levels (-cmp_gamg_ksp_view) at three mesh sizes.
      for n in 100000 400000 1000000; do
        { stamp; PETSC_OPTIONS="-cmp_gamg_ksp_view" run "$bench/bench_flow_step" --target-nodes $n \
            --steps 5 --warmup 2 --kernel-repeats 3; } > "$out/flow_step_1rank_${n}.txt"
      done
      ;;
    instep)
      # 1 rank, 1 M nodes, -log_view without the solver comparison: the pressure solve inside the
      # steps (KSPSolve minus the 6 replays), so the rest of the step is the non-solve work.
      { stamp; PETSC_OPTIONS="-log_view" run "$bench/bench_flow_step" --target-nodes 1000000 --steps 5 \
          --warmup 2 --kernel-repeats 3 --no-solvers; } > "$out/flow_step_1rank_1000000_logview.txt"
      ;;
    les)
      # The LES closure's cost per step (the solver's own phase clock), laminar against the
      # paper's set-up (Smagorinsky + Van Driest, limited upwind region ahead of the truck).
      { stamp; run "$bench/bench_les_step" --target-nodes 400000 --variants laminar,smagorinsky,paper \
          --steps 8 --warmup 2; } > "$out/les_step_1rank_400000.txt"
      ;;
    pairs)
      # 1 and 2 ranks at 400 k nodes, alternating, three pairs (the machine is shared: repeats show
      # the spread). -log_view on 2 ranks counts the reductions.
      for k in 1 2 3; do
        { stamp; run "$bench/bench_flow_step" --target-nodes 400000 --steps 5 --warmup 2 --kernel-repeats 3; } \
          > "$out/flow_step_pair${k}_1rank_400000.txt"
        { stamp; PETSC_OPTIONS="-log_view" run mpiexec -np 2 "$bench/bench_flow_step" --target-nodes 400000 \
            --steps 5 --warmup 2 --kernel-repeats 3; } > "$out/flow_step_pair${k}_2rank_400000.txt"
      done
      ;;
    *) echo "measure.sh: unknown step '$step' (partitions, pingpong, phases, instep, les, pairs)" >&2; exit 2 ;;
  esac
done
