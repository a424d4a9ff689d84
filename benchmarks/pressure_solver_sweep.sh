#!/usr/bin/env bash
# The pressure solver of the LES step, swept: the truck-in-duct LES case of vehaero-flow
# (benchmarks/support/truck_les_case.sh: Smagorinsky, pressure to a 1e-6 relative residual, the
# default time step) on tetra, hexa and mixed meshes, run for a few steps with each preconditioner
# (and option set) in turn, on 1 and 2 ranks; prints per run the wall time per step, the CG
# iterations per step and the set-up (matrix + preconditioner, from vehaero-flow's log), and writes
# them to sweep.csv.
#
#   benchmarks/pressure_solver_sweep.sh [--elements "hexa tetra mixed"] [--sizes "1"] [--ranks "1 2"]
#        [--solvers "icc gamg gamg_petsc gamg_sor boomeramg boomeramg_hypre boomeramg_s05 boomeramg_pmis"] [--steps 25] [--skip 5] [--repeats 1]
#        [--build build] [--work out/pressure_solver_sweep]
#
# --sizes: the truck mesh's size factor (1: 96 k nodes; 2.2553: 1.0 M nodes, tetra). Runs of one mesh
# alternate between the solvers (repeat r of every solver, then repeat r + 1), so that a change of the
# machine's load shows as spread between repeats rather than as a difference between solvers.
# The solvers (the case file's [flow.pressure] preconditioner, and variants of its options):
#   icc              ICC(0) (block Jacobi + ICC(0) per rank on several ranks)
#   gamg             GAMG as vehaero sets it up (drop threshold 0.01, PETSc's smoother)
#   gamg_petsc       GAMG with drop threshold 0 (PETSc's default)
#   gamg_sor         GAMG, drop threshold 0.05, one SOR sweep as smoother
#   boomeramg        hypre BoomerAMG as vehaero sets it up (HMIS, ext+i, P_max 4, one aggressive
#                    level, strong threshold 0.25)
#   boomeramg_hypre  BoomerAMG with hypre's own defaults (Falgout, classical interpolation)
#   boomeramg_s05    vehaero's BoomerAMG with strong threshold 0.5
#   boomeramg_pmis   vehaero's BoomerAMG with PMIS coarsening
#   default          what vehaero-flow chooses with no preconditioner key (automatic)
set -euo pipefail
cd "$(dirname "$0")/.."
elements="hexa tetra mixed" sizes=1 ranks_list="1 2" steps=25 skip=5 repeats=1
solvers="icc gamg gamg_petsc gamg_sor boomeramg boomeramg_hypre boomeramg_s05 boomeramg_pmis" build=build work=out/pressure_solver_sweep
while [ $# -gt 0 ]; do
  case "$1" in
    --elements) elements=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --ranks) ranks_list=$2; shift 2 ;;
    --solvers) solvers=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --skip) skip=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    *) echo "pressure_solver_sweep.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
for app in vehaero-mesh vehaero-flow; do
  [ -x "$build/apps/$app" ] || { echo "pressure_solver_sweep.sh: $build/apps/$app not built" >&2; exit 2; }
done
[ "$steps" -gt $((skip + 1)) ] || { echo "pressure_solver_sweep.sh: --steps must exceed --skip + 1" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
source benchmarks/support/truck_les_case.sh
mkdir -p "$work"
work=$(cd "$work" && pwd)

solver_lines() {  # the [flow.pressure] lines of a solver name
  local p='-pressure_' h='-pressure_pc_hypre_boomeramg_'
  case "$1" in
    icc | gamg | boomeramg) echo "preconditioner = \"$1\"" ;;
    gamg_petsc) printf 'preconditioner = "gamg"\noptions = "%s"\n' "${p}pc_gamg_threshold 0" ;;
    gamg_sor) printf 'preconditioner = "gamg"\noptions = "%s"\n' \
      "${p}pc_gamg_threshold 0.05 ${p}mg_levels_ksp_type richardson ${p}mg_levels_pc_type sor ${p}mg_levels_ksp_max_it 1" ;;
    boomeramg_hypre) printf 'preconditioner = "boomeramg"\noptions = "%s"\n' \
      "${h}coarsen_type Falgout ${h}interp_type classical ${h}P_max 0 ${h}agg_nl 0 ${h}strong_threshold 0.25" ;;
    boomeramg_s05) printf 'preconditioner = "boomeramg"\noptions = "%s"\n' "${h}strong_threshold 0.5" ;;
    boomeramg_pmis) printf 'preconditioner = "boomeramg"\noptions = "%s"\n' "${h}coarsen_type PMIS" ;;
    default) echo '' ;;
    *) echo "pressure_solver_sweep.sh: unknown solver '$1'" >&2; exit 2 ;;
  esac
}

csv=$work/sweep.csv
echo "elements,size,nodes,ranks,solver,repeat,steps,wall_per_step,iterations_per_step,setup_seconds,max_residual" > "$csv"
printf '%-6s %5s %9s %5s %-15s %3s %14s %12s %13s\n' elements size nodes ranks solver rep "wall/step [s]" "CG its/step" "set-up [s]"
for el in $elements; do
  for size in $sizes; do
    mesh=$work/truck_${el}_${size}.cgns
    [ -f "$mesh" ] || "$build/apps/vehaero-mesh" --size "$size" --elements "$el" --output "$mesh" > "$work/mesh_${el}_${size}.log"
    for ranks in $ranks_list; do
      launcher=()
      [ "$ranks" -gt 1 ] && launcher=(mpiexec -np "$ranks")
      for rep in $(seq 1 "$repeats"); do
        for solver in $solvers; do
          run=$work/${el}_${size}_np${ranks}_${solver}_${rep}
          mkdir -p "$run"
          write_truck_les_case "$run/case.toml" "$mesh" 1e3 "$(solver_lines "$solver")"
          "${launcher[@]}" "$build/apps/vehaero-flow" "$run/case.toml" --steps "$steps" --output-dir "$run" \
            > "$run/log" 2>&1 || { echo "run $run failed:" >&2; tail -5 "$run/log" >&2; continue; }
          python3 - "$run" "$skip" "$el" "$size" "$ranks" "$solver" "$rep" >> "$csv" <<'PY'
import csv, os, re, sys
run, skip = sys.argv[1], int(sys.argv[2])
log = open(os.path.join(run, "log")).read()
nodes = re.search(r": (\d+) nodes", log).group(1)
setup = re.search(r"matrix \+ preconditioner ([0-9.]+) s", log).group(1)
path = os.path.join(run, "history.csv")
rows = list(csv.DictReader(l for l in open(path) if not l.startswith("#")))
timed = rows[skip:]
wall = [float(r["wall_seconds"]) for r in timed]
its = [float(r["pressure_iterations"]) for r in timed]
mean = sum(wall) / len(wall)
res = max(float(r["pressure_residual"]) for r in timed)
el, size, ranks, solver, rep = sys.argv[3:8]
print(",".join([el, size, nodes, ranks, solver, rep, str(len(timed)), f"{mean:.5f}", f"{sum(its) / len(its):.2f}", setup, f"{res:.2e}"]))
PY
          tail -1 "$csv" | awk -F, '{printf "%-6s %5s %9s %5s %-15s %3s %14s %12s %13s\n", $1, $2, $3, $4, $5, $6, $8, $9, $10}'
        done
      done
    done
  done
done
echo "written: $csv"
