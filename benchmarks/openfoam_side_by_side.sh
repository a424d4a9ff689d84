#!/usr/bin/env bash
# The truck in the paper's duct on one all-hexahedral mesh, run by vehaero-flow and by OpenFOAM's
# pimpleFoam one after the other on the same machine, with the same boundary conditions, the same
# LES model and the pressure to the same relative tolerance; prints wall seconds per simulated
# second of each and their ratio.
#
#   benchmarks/openfoam_side_by_side.sh [--size 1] [--sim-time 0.3] [--skip 5] [--openfoam-courant 0.9]
#                                       [--ranks 1] [--build build] [--work out/openfoam_side_by_side]
#
# The mesh: vehaero-mesh --elements hexa --size S writes it as CGNS (read by vehaero-flow) and as an
# OpenFOAM polyMesh (io/openfoam.hpp): size 1 is 96 k nodes / 90 k cells. vehaero-flow is vertex
# centred (a node is an unknown), pimpleFoam cell centred (a cell is one): the same cells, nearly the
# same number of unknowns.
# The case: 25.1 m/s head wind from the inlet, outlet at p = 0, slip on the duct's sides, top and
# bottom, no slip on the truck; Smagorinsky C_s = 0.15 with Van Driest damping (OpenFOAM: Ck 0.0810 and
# Ce 1.048 give C_s = (Ck^3/Ce)^(1/4) = 0.150; delta vanDriest on cubeRootVol); air, nu 1.5e-5.
# vehaero-flow: its defaults (time step from its default Courant number, pressure solver and
# preconditioner), pressure rtol 1e-6. pimpleFoam: PISO with 2 correctors, no outer iterations,
# GAMG (Gauss-Seidel smoother) to relTol 1e-6 in each correction, backward time scheme, central
# (linear) convection, maxCo from --openfoam-courant. The PETSc and OpenFOAM relative residuals are
# normalised differently (PETSc: the right-hand side's norm; OpenFOAM: its own normalisation factor),
# so "1e-6" is comparable only in order of magnitude.
# The first --skip steps of each run (start-up, time-step adaptation) are left out of the timing.
# Needs OpenFOAM (bash scripts/setup.sh --with-openfoam); without it only vehaero-flow runs.
set -euo pipefail
cd "$(dirname "$0")/.."
size=1 sim_time=0.3 skip=5 of_courant=0.9 ranks=1 build=build work=out/openfoam_side_by_side
while [ $# -gt 0 ]; do
  case "$1" in
    --size) size=$2; shift 2 ;;
    --sim-time) sim_time=$2; shift 2 ;;
    --skip) skip=$2; shift 2 ;;
    --openfoam-courant) of_courant=$2; shift 2 ;;
    --ranks) ranks=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    *) echo "openfoam_side_by_side.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
for app in vehaero-mesh vehaero-flow; do
  [ -x "$build/apps/$app" ] || { echo "openfoam_side_by_side.sh: $build/apps/$app not built" >&2; exit 2; }
done
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
rm -rf "$work"
mkdir -p "$work/vehaero" "$work/openfoam/system" "$work/openfoam/constant" "$work/openfoam/0"
work=$(cd "$work" && pwd)

"$build/apps/vehaero-mesh" --size "$size" --elements hexa --output "$work/truck.cgns" \
  --openfoam "$work/openfoam" > "$work/mesh.log"
grep -E "^ *nodes|^ *elements" "$work/mesh.log" | head -2 || true

# ---- vehaero-flow ---------------------------------------------------------------------------
source benchmarks/support/truck_les_case.sh
write_truck_les_case "$work/vehaero/case.toml" "$work/truck.cgns" "$sim_time"
launcher=()
[ "$ranks" -gt 1 ] && launcher=(mpiexec -np "$ranks")
"${launcher[@]}" "$build/apps/vehaero-flow" "$work/vehaero/case.toml" --output-dir "$work/vehaero" \
  > "$work/vehaero/log" 2>&1 || { tail -20 "$work/vehaero/log" >&2; exit 1; }

# ---- OpenFOAM -------------------------------------------------------------------------------
if ! command -v pimpleFoam > /dev/null; then
  echo "OpenFOAM is not installed (bash scripts/setup.sh --with-openfoam): vehaero-flow only"
else
  export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
  of=$work/openfoam
  # OpenFOAM grows its time step by at most 20 % per step: started from a small one, it would spend
  # its first ~20 steps far below its Courant limit. Start it where the limit is, from vehaero-flow's
  # first step (Courant 0.5 on the same uniform inflow), scaled to --openfoam-courant.
  of_dt0=$(python3 -c "
import csv, sys
rows = [l for l in open('$work/vehaero/history.csv') if not l.startswith('#')]
first = next(csv.DictReader(rows))
print(float(first['dt']) * float('$of_courant') / float(first['courant']))")
  header() { printf 'FoamFile { version 2.0; format ascii; class %s; object %s; }\n' "$1" "$2"; }
  {
    header dictionary controlDict
    cat <<EOF
application pimpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime $sim_time;
deltaT $of_dt0; adjustTimeStep yes; maxCo $of_courant; maxDeltaT 1;
writeControl runTime; writeInterval 1e6; purgeWrite 0; writeFormat ascii; writePrecision 8;
runTimeModifiable false;
EOF
  } > "$of/system/controlDict"
  {
    header dictionary fvSchemes
    cat <<'EOF'
ddtSchemes { default backward; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; div((nuEff*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
wallDist { method meshWave; }
EOF
  } > "$of/system/fvSchemes"
  {
    header dictionary fvSolution
    cat <<'EOF'
solvers
{
    p { solver GAMG; smoother GaussSeidel; tolerance 0; relTol 1e-6; }
    pFinal { $p; }
    "(U|UFinal)" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-8; relTol 0; }
}
PIMPLE { nOuterCorrectors 1; nCorrectors 2; nNonOrthogonalCorrectors 0; momentumPredictor yes;
         pRefCell 0; pRefValue 0; }
EOF
  } > "$of/system/fvSolution"
  {
    header dictionary transportProperties
    echo 'transportModel Newtonian; nu 1.5e-05;'
  } > "$of/constant/transportProperties"
  {
    header dictionary turbulenceProperties
    cat <<'EOF'
simulationType LES;
LES
{
    LESModel Smagorinsky; turbulence on; printCoeffs on;
    SmagorinskyCoeffs { Ck 0.0810; Ce 1.048; }
    delta vanDriest;
    vanDriestCoeffs { delta cubeRootVol; cubeRootVolCoeffs { deltaCoeff 1; } kappa 0.41; Aplus 26;
                      Cdelta 0.158; calcInterval 1000000; }
    cubeRootVolCoeffs { deltaCoeff 1; }
}
EOF
  } > "$of/constant/turbulenceProperties"
  field() {  # name class internal inlet outlet slip wall
    {
      header "$2" "$1"
      echo "dimensions $3; internalField uniform $4;"
      echo "boundaryField {"
      echo "  inlet { $5 } outlet { $6 }"
      for p in side_windward side_leeward top bottom; do echo "  $p { $7 }"; done
      echo "  vehicle { $8 } }"
    } > "$of/0/$1"
  }
  field U volVectorField "[0 1 -1 0 0 0 0]" "(-25.1 0 0)" "type fixedValue; value uniform (-25.1 0 0);" \
    "type zeroGradient;" "type slip;" "type noSlip;"
  field p volScalarField "[0 2 -2 0 0 0 0]" 0 "type zeroGradient;" "type fixedValue; value uniform 0;" \
    "type slip;" "type zeroGradient;"
  field nut volScalarField "[0 2 -1 0 0 0 0]" 0 "type zeroGradient;" "type zeroGradient;" "type slip;" \
    "type fixedValue; value uniform 0;"
  if [ "$ranks" -gt 1 ]; then
    { header dictionary decomposeParDict; echo "numberOfSubdomains $ranks; method scotch;"; } \
      > "$of/system/decomposeParDict"
    decomposePar -case "$of" > "$of/decompose.log" 2>&1
    mpiexec -np "$ranks" pimpleFoam -parallel -case "$of" > "$of/log" 2>&1 || { tail -30 "$of/log" >&2; exit 1; }
  else
    pimpleFoam -case "$of" > "$of/log" 2>&1 || { tail -30 "$of/log" >&2; exit 1; }
  fi
fi

# ---- comparison -----------------------------------------------------------------------------
python3 - "$work" "$skip" "$ranks" <<'EOF'
import csv, os, re, sys
work, skip, ranks = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])

def vehaero():
    with open(os.path.join(work, "vehaero", "history.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    rows = rows[skip:]
    wall = sum(float(r["wall_seconds"]) for r in rows)
    t0 = float(rows[0]["time"]) - float(rows[0]["dt"])
    sim = float(rows[-1]["time"]) - t0
    iters = sum(float(r["pressure_iterations"]) for r in rows) / len(rows)
    return len(rows), sim, wall, f"pressure iterations per step {iters:.1f}"

def openfoam():
    path = os.path.join(work, "openfoam", "log")
    if not os.path.exists(path):
        return None
    times, cpu, gamg = [], [], 0
    for line in open(path):
        m = re.match(r"^Time = ([0-9.eE+-]+)$", line.strip())
        if m:
            times.append(float(m.group(1)))
        m = re.search(r"ExecutionTime = ([0-9.]+) s\s+ClockTime = ([0-9.]+) s", line)
        if m:
            cpu.append(float(m.group(1)))
        if "GAMG:  Solving for p" in line:
            gamg += int(line.rsplit("No Iterations", 1)[1])
    n = min(len(times), len(cpu))
    if n <= skip + 1:
        sys.exit(f"openfoam_side_by_side.sh: OpenFOAM ran {n} steps, fewer than --skip + 2")
    # ExecutionTime after step k is the process CPU time (OpenFOAM prints wall time in whole
    # seconds only); on one rank of a quiet machine it is the wall time.
    steps = n - skip
    sim = times[n - 1] - times[skip - 1] if skip > 0 else times[n - 1]
    wall = cpu[n - 1] - (cpu[skip - 1] if skip > 0 else 0.0)
    return steps, sim, wall, f"GAMG iterations per step {gamg / n:.1f} (2 corrections)"

print(f"{'code':<22}{'steps':>7}{'mean dt [s]':>13}{'wall/step [s]':>15}{'wall per sim. s':>17}  notes")
results = {}
for name, fn in (("vehaero-flow", vehaero), ("OpenFOAM pimpleFoam", openfoam)):
    r = fn()
    if r is None:
        continue
    steps, sim, wall, note = r
    results[name] = wall / sim
    print(f"{name:<22}{steps:>7}{sim / steps:>13.3e}{wall / steps:>15.4f}{wall / sim:>17.2f}  {note}")
if len(results) == 2:
    ratio = results["OpenFOAM pimpleFoam"] / results["vehaero-flow"]
    print(f"OpenFOAM / vehaero-flow, wall time per simulated second on {ranks} rank(s): {ratio:.2f}")
EOF
