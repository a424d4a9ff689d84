#!/usr/bin/env python3
"""Strong-scaling model of libvehaero's flow step from 1 to 1024 ranks (the seed paper's Fig. 6).

Reads measured inputs (written by benchmarks/scaling_model/measure.sh into inputs/):
  partitions_size3.33_tetra.csv   per-part loads and halos of the 3.3 M-node truck mesh in
                                  16 ... 1024 parts (bench_partition_parts)
  pingpong.csv                    MPI ping-pong and allreduce times of this machine (bench_mpi_pingpong)
  flow_step_1rank_<N>.txt         one-rank bench_flow_step logs at ~100 k, 400 k, 1 M nodes: the
                                  phase split, the solvers' iterations and times, GAMG's levels
  flow_step_1rank_1000000_logview.txt
                                  the same at 1 M nodes with -log_view and no solver comparison: the
                                  pressure solve inside the steps (the per-node step and ICCG costs)
  les_step_1rank_400000.txt       bench_les_step: the LES closure's added cost per node-step
  flow_step_pair<k>_<r>rank_400000.txt, partitions_400k_tetra.csv, partitions_1M_tetra.csv
                                  1- and 2-rank runs at 400 k nodes and 2-part partitions (the check)

Model of the time of one step on P ranks (max over parts where a part's own numbers enter):
  compute   = (c_step + c_closure + c_it * iterations) * N * w_max / W
              c_step: measured non-solve seconds per node-step on one rank (step - in-step solve);
              c_closure: the LES closure's added seconds per node-step;
              c_it: measured pressure-solve seconds per node per CG iteration on one rank;
              w_max / W: the busiest part's share of the work weights (1 + edges per node: the
              pressure matrix's non-zeros and the edge loops' work, mesh::node_work_weights)
  halo      = per exchange: nb * alpha + 8 B * values / beta of the part with the most of it
              (its neighbours nb and ghost values); per step 4 FieldHalo updates of 18 values per
              ghost in all (grad u, grad p, u, u) and one scalar per CG iteration (K p)
  reductions= allreduce(P) = a1 * ceil(log2 P) (recursive doubling; a1 = measured 2-rank
              allreduce); 6 per step outside the solve, 2 per iteration in the fixed-iteration mode
              (KSP_NORM_NONE: two inner products), 3 in the tolerance mode (+ the residual norm)
  AMG levels= per V-cycle and level l >= 1: m = 2 k + 3 neighbour exchanges (k Chebyshev sweeps
              before and after, residual, restriction, prolongation) of the level's halo
              (nb_l = min(nb, P_l - 1) neighbours, ghost values scaled by the level's part size to
              the 2/3 power); a level with fewer active ranks P_l than the finer one (PETSc GAMG's
              process reduction, 50 equations per rank) costs 2 allreduce(P) more (gather on the
              way down, scatter on the way up); the coarsest level 2 allreduce(P) (its direct
              solve on one rank is in c_it).
Assumptions stated in docs/performance.md ("Strong-scaling model to 1024 ranks"): the per-node
costs of the largest measured mesh hold for every part size (no cache gain for small parts), the
iteration counts do not depend on P, communication does not overlap computation, every rank has
the memory bandwidth one rank had here.

  python3 scaling_model.py [--inputs DIR] [--plot scaling.png] [--network machine|cluster|both]
  python3 scaling_model.py --self-test
"""

import argparse
import csv
import math
import os
import re
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DOUBLE = 8.0  # bytes per halo value

# Per-step communication counts of IncompressibleFlow::advance (see the module docstring).
STEP_EXCHANGES = 4  # FieldHalo updates: grad u, grad p, u, u
STEP_VALUES_PER_GHOST = 18  # 9 + 3 + 3 + 3 doubles per ghost node
STEP_REDUCTIONS = 6  # Courant number, diffusion rate, divergence, net outflow, inflow, ...
REDUCTIONS_FIXED = 2  # CG with KSP_NORM_NONE: (p, K p) and (r, z)
REDUCTIONS_TOLERANCE = 3  # + the unpreconditioned residual norm
GAMG_EQ_PER_RANK = 50  # PETSc GAMG's -pc_gamg_process_eq_limit default

# The paper's case (Nakashima et al. 2013): 10 s of 5e-5 s steps on 3.3 M vertices, 256 cores,
# 25 600 CPU-hours.
PAPER_STEPS = 200000
PAPER_CORE_HOURS = 25600.0
PAPER_CORES = 256

CLUSTER = {"name": "cluster (assumed InfiniBand: 1.5 us, 12.5 GB/s)", "alpha": 1.5e-6, "beta": 12.5e9,
           "a1": 1.5e-6}


def fail(msg):
    raise SystemExit(f"scaling_model.py: error: {msg}")


# ---------------------------------------------------------------- inputs


def read_partitions(path):
    """{nparts: dict of numpy arrays} from bench_partition_parts' CSV, plus the node count."""
    if not os.path.exists(path):
        fail(f"{path}: no such file (run measure.sh partitions)")
    nodes = None
    rows = []
    with open(path) as f:
        lines = [ln for ln in f]
    for ln in lines:
        if ln.startswith("#"):
            m = re.search(r"(\d+) nodes", ln)
            if m:
                nodes = int(m.group(1))
    body = [ln for ln in lines if not ln.startswith("#")]
    reader = csv.DictReader(body)
    need = ["nparts", "part", "owned", "weight", "local_edges", "ghosts", "neighbours", "sent", "largest_message"]
    if reader.fieldnames is None or any(k not in reader.fieldnames for k in need):
        fail(f"{path}: expected the columns {','.join(need)}")
    first = 2 + sum(1 for ln in lines if ln.startswith("#"))  # file line of the first row (comments on top)
    for line, r in enumerate(reader, start=first):
        try:
            rows.append([int(r[k]) for k in need])
        except (TypeError, ValueError):
            fail(f"{path}: line {line}: not an integer row")
    if not rows:
        fail(f"{path}: no parts")
    a = np.array(rows, dtype=np.int64)
    out = {}
    for n in np.unique(a[:, 0]):
        sel = a[a[:, 0] == n]
        if len(sel) != n:
            fail(f"{path}: {len(sel)} rows for {n} parts")
        out[int(n)] = {k: sel[:, i] for i, k in enumerate(need)}
    total = {int(n): int(p["owned"].sum()) for n, p in out.items()}
    if len(set(total.values())) != 1:
        fail(f"{path}: the part counts own different node totals {total}")
    n_total = next(iter(total.values()))
    if nodes is not None and nodes != n_total:
        fail(f"{path}: header says {nodes} nodes, the parts own {n_total}")
    return out, n_total


def read_pingpong(path):
    if not os.path.exists(path):
        fail(f"{path}: no such file (run measure.sh pingpong)")
    d = {"pingpong": {}, "pingpong_best": {}}
    with open(path) as f:
        for line, r in enumerate(csv.DictReader(f), start=2):
            try:
                kind, nbytes, sec = r["kind"], int(r["bytes"]), float(r["seconds"])
                best = float(r["best_seconds"]) if r.get("best_seconds") else None
            except (KeyError, TypeError, ValueError):
                fail(f"{path}: line {line}: expected kind,bytes,seconds,best_seconds")
            if kind == "pingpong":
                d["pingpong"][nbytes] = sec
                d["pingpong_best"][nbytes] = best
            else:
                d[f"{kind}_{nbytes}"] = sec
                if best is not None:
                    d[f"{kind}_{nbytes}_best"] = best
    if "allreduce_8" not in d:
        fail(f"{path}: no 'allreduce,8' row")
    if not any(k.startswith("fit_inverse_beta") for k in d):
        fail(f"{path}: no 'fit_inverse_beta' row")
    if not d["pingpong"]:
        fail(f"{path}: no ping-pong rows")
    return d


def machine_network(pp):
    """alpha: the median over the messages of at most 1 KiB of their best one-way times (single
    sizes scatter by 10x on a shared machine); beta: the fit over the large messages (medians);
    a1: the best 2-rank allreduce of one double."""
    small = [pp["pingpong_best"][m] or pp["pingpong"][m] for m in pp["pingpong"] if m <= 1024]
    if not small:
        fail("pingpong.csv: no message of at most 1024 bytes")
    alpha = float(np.median(small))
    inv_beta = [v for k, v in pp.items() if k.startswith("fit_inverse_beta")]
    if not inv_beta or inv_beta[0] <= 0:
        fail("pingpong.csv: no usable bandwidth fit")
    a1 = pp.get("allreduce_8_best", pp["allreduce_8"])
    return {"name": "this machine (shared memory)", "alpha": alpha, "beta": 1.0 / inv_beta[0], "a1": a1}


NUM = r"(-?[\d.]+(?:[eE][-+]?\d+)?)"


def read_flow_log(path):
    """The numbers of one bench_flow_step log."""
    if not os.path.exists(path):
        fail(f"{path}: no such file (run measure.sh)")
    r = {"path": path, "solvers": {}, "gamg_levels": []}
    levels = {}
    current_level = None
    with open(path) as f:
        text = f.read()
    for ln in text.splitlines():
        m = re.search(r"truck in duct, size [\d.]+, (\w+) elements: (\d+) nodes, (\d+) edges, (\d+) rank", ln)
        if m:
            r.update(elements=m.group(1), nodes=int(m.group(2)), edges=int(m.group(3)), ranks=int(m.group(4)))
        m = re.search(r"owned nodes per rank: max (\d+), min (\d+)", ln)
        if m:
            r["owned_max"] = int(m.group(1))
        m = re.search(r"time steps: (\d+) timed \(after (\d+) untimed\), (\d+) fixed CG iterations", ln)
        if m:
            r.update(steps=int(m.group(1)), warmup=int(m.group(2)), fixed_iterations=int(m.group(3)))
        m = re.match(r"KSPSolve\s+(\d+)\s+[\d.]+\s+" + NUM, ln)  # -log_view: count, ratio, max time
        if m:
            r["ksp_solve_count"], r["ksp_solve_seconds"] = int(m.group(1)), float(m.group(2))
        m = re.match(r"\s+time per step\s+" + NUM + " s", ln)
        if m:
            r["step"] = float(m.group(1))
        for key, label in (("operators", "operators (fv:: kernels)"), ("loops", "solver loops (flow:: kernels)"),
                           ("rhs", "pressure rhs assembly"), ("solve", "pressure solve (KSPSolve)"),
                           ("halo", "halo exchange"), ("other", "other")):
            m = re.match(r"\s+" + re.escape(label) + r"\s+" + NUM + r" s", ln)
            if m:
                r[key] = float(m.group(1))
        m = re.match(r"\s+(ICCG \(CG \+ ICC\(0\)\)|CG \+ GAMG|CG \+ hypre BoomerAMG)\s+(\d+)\s+" + NUM + r"\s+" + NUM, ln)
        if m:
            name = {"ICCG (CG + ICC(0))": "iccg", "CG + GAMG": "gamg", "CG + hypre BoomerAMG": "hypre"}[m.group(1)]
            r["solvers"][name] = {"iterations": int(m.group(2)), "setup": float(m.group(3)),
                                  "solve": float(m.group(4))}
        # GAMG's levels from -cmp_gamg_ksp_view: "Coarse grid solver -- level 0" and
        # "Down solver (pre-smoother) on level l"; the first matrix after the header has the
        # level's rows; the smoother's iteration count is its "maximum iterations=".
        m = re.search(r"Coarse grid solver -- level (\d+)|Down solver \(pre-smoother\) on level (\d+)", ln)
        if m:
            current_level = int(m.group(1) or m.group(2))
            levels.setdefault(current_level, {})
            continue
        if current_level is not None:
            lv = levels[current_level]
            m = re.search(r"maximum iterations=(\d+)", ln)
            if m and "sweeps" not in lv:
                lv["sweeps"] = int(m.group(1))
            m = re.search(r"rows=(\d+)", ln)
            if m and "rows" not in lv:
                lv["rows"] = int(m.group(1))
    for k in ("nodes", "step", "solve"):
        if k not in r:
            fail(f"{path}: no '{k}' found (is it a bench_flow_step log?)")
    if levels:
        top = max(levels)
        # fine = index 0
        r["gamg_levels"] = [levels[top - i] for i in range(top + 1) if "rows" in levels[top - i]]
    return r


LES_PHASES = ["closure", "momentum", "predictor", "p rhs", "p solve", "correction", "halo", "total", "SGS replay"]


def read_les_log(path):
    """bench_les_step's per-phase split: {variant: {phase: median s per step}} and the node count."""
    if not os.path.exists(path):
        fail(f"{path}: no such file (run measure.sh les)")
    nodes, rows, in_table, paired = None, {}, False, {}
    with open(path) as f:
        for ln in f:
            # The summary's "added w/o solve": the median of the paired per-step differences.
            m = re.match(r"(\w+)\s+[\d.]+\s+[\d.e+-]+\s+[+-][\d.]+ \([\d.]+\)\s+[+-][\d.]+\s+[\d.]+\s+"
                         r"([+-][\d.]+) \([\d.]+\)", ln)
            if m:
                paired[m.group(1)] = float(m.group(2))
            m = re.search(r"bench_les_step: truck in duct, size [\d.]+, hexahedra: (\d+) nodes", ln)
            if m:
                nodes = int(m.group(1))
            if ln.startswith("per-phase split"):
                in_table = True
                continue
            if in_table:
                if not ln.strip():
                    if rows:
                        break
                    continue
                w = ln.split()
                if w[0] == "variant":
                    continue
                try:
                    rows[w[0]] = dict(zip(LES_PHASES, map(float, w[1:])))
                except ValueError:
                    break
    if nodes is None or "laminar" not in rows:
        fail(f"{path}: no node count or no laminar row in the per-phase split (a bench_les_step log?)")
    return nodes, rows, paired


def closure_cost(path, variant):
    """Added non-solve seconds per node-step of `variant` over laminar (bench_les_step: the median of
    the paired per-step differences of the step without its pressure solve)."""
    nodes, rows, paired = read_les_log(path)
    if variant not in rows or variant not in paired:
        fail(f"{path}: no variant '{variant}' (has {', '.join(rows)})")
    return paired[variant] / nodes, nodes, rows


# ---------------------------------------------------------------- the model


def allreduce(P, a1):
    return a1 * math.ceil(math.log2(P)) if P > 1 else 0.0


def exchange(nb, values, net):
    return nb * net["alpha"] + DOUBLE * values / net["beta"] if nb > 0 else 0.0


class Costs:
    """Per-node costs measured on one rank (seconds)."""

    def __init__(self, nodes, c_step, c_it_fixed, fixed_iterations, c_it_gamg=None, gamg_iterations=None,
                 gamg_levels=(), source=""):
        self.nodes = nodes
        self.c_step = c_step  # non-solve seconds per node-step
        self.c_it_fixed = c_it_fixed  # ICCG seconds per node per iteration
        self.fixed_iterations = fixed_iterations
        self.c_it_gamg = c_it_gamg
        self.gamg_iterations = gamg_iterations
        self.gamg_levels = list(gamg_levels)  # fine first: dicts with rows, sweeps
        self.source = source
        self.gamg_source = source
        self.c_closure = 0.0  # LES closure (+ limited region) seconds per node-step, bench_les_step

    @staticmethod
    def from_log(r):
        if r.get("ranks", 1) != 1:
            fail(f"{r['path']}: a one-rank log is needed for the per-node costs")
        n = r["nodes"]
        its = r.get("fixed_iterations", 200)
        solve = in_step_solve(r)
        if solve is not None:  # the step's own solve time from -log_view: the rest is non-solve work
            non_solve = r["step"] - solve
        else:  # kernels measured in the step; "other" (host work and the replay's difference) if > 0
            solve = r["solve"]
            non_solve = r.get("operators", 0) + r.get("loops", 0) + r.get("rhs", 0) + max(r.get("other", 0), 0)
        g = r["solvers"].get("gamg")
        return Costs(n, non_solve / n, solve / its / n, its,
                     g["solve"] / g["iterations"] / n if g else None, g["iterations"] if g else None,
                     r["gamg_levels"], r["path"])


def in_step_solve(r):
    """Seconds per step of the pressure solve inside the steps, from -log_view's KSPSolve: all solves
    minus the benchmark's 6 replays, over the warm-up and timed steps (only without the solver
    comparison, whose solves the event would also count); None when the log cannot tell."""
    if "ksp_solve_seconds" not in r or r["solvers"] or "steps" not in r:
        return None
    n_steps = r["steps"] + r["warmup"]
    if r["ksp_solve_count"] != n_steps + 6:
        return None
    return (r["ksp_solve_seconds"] - 6 * r["solve"]) / n_steps


def part_view(parts, P, nodes):
    """Busiest-part numbers for P parts: work share, halo of the part with the most exchange cost."""
    if P == 1:
        return {"share": 1.0, "nb": 0, "ghosts": 0, "owned": nodes}
    p = parts[P]
    w = p["weight"].astype(float)
    return {"share": w.max() / w.sum(), "nb": int(p["neighbours"].max()), "ghosts": int(p["ghosts"].max()),
            "owned": int(p["owned"].max()), "parts": p}


def halo_time(view, net, exchanges, values_per_ghost):
    """Time of `exchanges` halo updates carrying `values_per_ghost` doubles per ghost node in all:
    exchanges * nb * alpha + 8 B * values_per_ghost * ghosts / beta, the largest over the parts."""
    if view["nb"] == 0:
        return 0.0
    if "parts" in view:
        p = view["parts"]
        t = exchanges * p["neighbours"] * net["alpha"] + DOUBLE * values_per_ghost * p["ghosts"] / net["beta"]
        return float(t.max())
    return exchanges * view["nb"] * net["alpha"] + DOUBLE * values_per_ghost * view["ghosts"] / net["beta"]


def gamg_coarse_time(costs, view, P, nodes, net):
    """Communication of GAMG's levels below the finest, per V-cycle (see the docstring)."""
    if P == 1 or not costs.gamg_levels:
        return 0.0
    fine_rows = costs.gamg_levels[0]["rows"]
    t = 0.0
    prev_active = P
    for l, lv in enumerate(costs.gamg_levels):
        rows = lv["rows"] * nodes / fine_rows  # the level's size scaled to this mesh
        active = P if l == 0 else max(1, min(prev_active, int(rows // GAMG_EQ_PER_RANK)))
        coarsest = l == len(costs.gamg_levels) - 1
        if l > 0:
            if coarsest:
                t += 2 * allreduce(P, net["a1"])
            else:
                k = lv.get("sweeps", 2)
                m = 2 * k + 3
                nb = min(view["nb"], active - 1)
                ghosts = view["ghosts"] * ((rows / active) / (nodes / P)) ** (2.0 / 3.0)
                t += m * exchange(nb, ghosts, net)
                if active < prev_active:
                    t += 2 * allreduce(P, net["a1"])
        prev_active = active
    # The finest level's own smoother and residual exchanges.
    k0 = costs.gamg_levels[0].get("sweeps", 2)
    t += (2 * k0 + 1) * halo_time(view, net, 1, 1)
    return t


def cache_resident_costs(costs, small_log):
    """The costs with the pressure solve's per-node-iteration costs scaled by their ratio between a
    small mesh's one-rank run and the large one's (the solver comparison of both logs: the same
    measurement at two sizes). For parts no larger than the small mesh (a sensitivity, not the model)."""
    big = read_flow_log(costs.source) if os.path.exists(costs.source) else None
    r = read_flow_log(small_log)
    if big is None or not big["solvers"]:
        big = read_flow_log(costs.gamg_source)
    s, b = r["solvers"], big["solvers"]
    if "iccg" not in s or "gamg" not in s or "iccg" not in b or "gamg" not in b:
        fail(f"{small_log}: the ICCG and GAMG rows are needed for the cache-resident variant")
    per = lambda x, n, k: x[k]["solve"] / x[k]["iterations"] / n
    small = Costs(r["nodes"], costs.c_step, costs.c_it_fixed * per(s, r["nodes"], "iccg") / per(b, big["nodes"], "iccg"),
                  costs.fixed_iterations, costs.c_it_gamg * per(s, r["nodes"], "gamg") / per(b, big["nodes"], "gamg"),
                  costs.gamg_iterations, costs.gamg_levels, small_log)
    small.c_closure = costs.c_closure
    return small


def step_time(costs, parts, P, nodes, net, solver="fixed", iterations=None, small=None):
    """(total, dict of components) for one step on P ranks; `small`: the costs for parts of at most
    small.nodes nodes (cache_resident_costs)."""
    v = part_view(parts, P, nodes)
    if small is not None and v["owned"] <= small.nodes:
        costs = small
    if solver == "fixed":
        its, c_it, red = costs.fixed_iterations, costs.c_it_fixed, REDUCTIONS_FIXED
    elif solver == "gamg":
        its = iterations if iterations is not None else costs.gamg_iterations
        c_it, red = costs.c_it_gamg, REDUCTIONS_TOLERANCE
    else:
        raise ValueError(solver)
    compute = (costs.c_step + costs.c_closure + c_it * its) * nodes * v["share"]
    halo = halo_time(v, net, STEP_EXCHANGES, STEP_VALUES_PER_GHOST) + its * halo_time(v, net, 1, 1)
    reductions = (STEP_REDUCTIONS + red * its) * allreduce(P, net["a1"])
    coarse = its * gamg_coarse_time(costs, v, P, nodes, net) if solver == "gamg" else 0.0
    parts_ = {"compute": compute, "halo": halo, "reductions": reductions, "amg levels": coarse}
    return sum(parts_.values()), parts_


def fit_power(ns, ys):
    """y = a n^b by least squares in logs; returns (a, b)."""
    b, loga = np.polyfit(np.log(ns), np.log(ys), 1)
    return math.exp(loga), b


# ---------------------------------------------------------------- self-test


def self_test():
    ok = True

    def check(cond, what):
        nonlocal ok
        print(("  ok   " if cond else "  FAIL ") + what)
        ok = ok and cond

    nodes = 1 << 16
    costs = Costs(nodes, c_step=2e-7, c_it_fixed=2.5e-8, fixed_iterations=200, c_it_gamg=3e-7,
                  gamg_iterations=12, gamg_levels=[{"rows": nodes, "sweeps": 2}, {"rows": 4096, "sweeps": 2},
                                                   {"rows": 256, "sweeps": 2}, {"rows": 30}])
    quiet = {"alpha": 0.0, "beta": float("inf"), "a1": 0.0}
    net = {"alpha": 1e-6, "beta": 1e9, "a1": 2e-6}
    # Perfect partitions: equal weights, a given halo.
    parts = {}
    for P in (2, 4, 16, 64, 1024):
        parts[P] = {"owned": np.full(P, nodes // P), "weight": np.full(P, 7 * nodes // P),
                    "neighbours": np.full(P, min(P - 1, 6)), "ghosts": np.full(P, 100), "local_edges": np.zeros(P),
                    "sent": np.full(P, 100), "largest_message": np.full(P, 50)}
    t1, c1 = step_time(costs, parts, 1, nodes, net)
    expect = (2e-7 + 2.5e-8 * 200) * nodes
    check(abs(t1 - expect) <= 1e-12 * expect and c1["halo"] == 0 and c1["reductions"] == 0,
          f"P = 1 is the measured per-node sum: {t1:.6e} s = (c_step + 200 c_it) N = {expect:.6e} s")
    costs.c_closure = 5e-8
    t1c, _ = step_time(costs, parts, 1, nodes, net)
    check(abs(t1c - t1 - 5e-8 * nodes) <= 1e-12 * t1, "the closure's cost per node-step adds c_closure N at P = 1")
    costs.c_closure = 0.0
    g1, _ = step_time(costs, parts, 1, nodes, net, "gamg")
    check(abs(g1 - (2e-7 + 3e-7 * 12) * nodes) <= 1e-12 * g1, "P = 1 with GAMG: (c_step + its c_it) N, no levels")
    for solver in ("fixed", "gamg"):
        lin = all(abs(t1s / step_time(costs, parts, P, nodes, quiet, solver)[0] - P) < 1e-9 * P
                  for P, t1s in [(P, step_time(costs, parts, 1, nodes, quiet, solver)[0]) for P in parts])
        check(lin, f"perfect partitions and free communication scale linearly ({solver})")
    # One exchange: nb alpha + 8 values / beta.
    check(abs(exchange(3, 1000, net) - (3e-6 + 8e-6)) < 1e-18, "exchange(3 neighbours, 1000 values) = 3 us + 8 us")
    check(allreduce(1, 2e-6) == 0 and allreduce(2, 2e-6) == 2e-6 and abs(allreduce(1024, 2e-6) - 2e-5) < 1e-18
          and abs(allreduce(1000, 2e-6) - 2e-5) < 1e-18, "allreduce(P) = a1 ceil(log2 P)")
    # An imbalanced part sets the compute time.
    imb = dict(parts[4])
    imb["weight"] = np.array([4, 1, 1, 2]) * nodes
    t4, c4 = step_time(costs, {4: imb}, 4, nodes, quiet)
    check(abs(c4["compute"] - 0.5 * t1) < 1e-12 * t1, "compute follows the busiest part's work share (4/8)")
    # Communication terms of one step, fixed iterations, P = 16: by hand.
    _, c16 = step_time(costs, parts, 16, nodes, net)
    halo = (4 * 6 * 1e-6 + 8 * 18 * 100 / 1e9) + 200 * (6 * 1e-6 + 8 * 100 / 1e9)
    red = (6 + 2 * 200) * 4 * 2e-6
    check(abs(c16["halo"] - halo) < 1e-15 and abs(c16["reductions"] - red) < 1e-15,
          f"P = 16 halo {c16['halo']:.4e} s and reductions {c16['reductions']:.4e} s by hand")
    # The GAMG level term by hand for P = 16 (levels: 65536, 4096 (active 16), 256 (active 5), 30).
    v = part_view(parts, 16, nodes)
    lvl1 = 7 * exchange(6, 100 * ((4096 / 16) / (nodes / 16)) ** (2 / 3), net)
    lvl2 = 7 * exchange(4, 100 * ((256 / 5) / (nodes / 16)) ** (2 / 3), net) + 2 * allreduce(16, 2e-6)
    lvl3 = 2 * allreduce(16, 2e-6)
    fine = 5 * exchange(6, 100, net)
    got = gamg_coarse_time(costs, v, 16, nodes, net)
    check(abs(got - (lvl1 + lvl2 + lvl3 + fine)) < 1e-15, f"GAMG level communication by hand: {got:.4e} s")
    # The log parser on a made-up bench_flow_step excerpt.
    import tempfile
    log = """bench_flow_step: truck in duct, size 1.0000, tetra elements: 1000 nodes, 6000 edges, 1 rank(s), numbering rcm; mesh
time steps: 5 timed (after 2 untimed), 200 fixed CG iterations per pressure solve, dt 1e-3 .. 1e-3 s, Courant max 0.5
  time per step                    0.1000 s
    operators (fv:: kernels)        0.0100 s  10.0 %  measured
    solver loops (flow:: kernels)   0.0050 s   5.0 %  measured
    pressure rhs assembly           0.0001 s   0.1 %  x
    pressure solve (KSPSolve)       0.0800 s  80.0 %  replayed
    halo exchange                   0.0000 s   0.0 %  replayed
    other                          -0.0010 s  -1.0 %  step
  ICCG (CG + ICC(0))            100       0.0100       0.0400     9.00e-07
  CG + GAMG                      12       0.0500       0.0120     8.00e-07
      Coarse grid solver -- level 0 -------------------------------
          type=seqaij, rows=20, cols=20
      Down solver (pre-smoother) on level 1 -------------------------------
        maximum iterations=2, nonzero initial guess
          type=seqaij, rows=1000, cols=1000
"""
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        f.write(log)
    r = read_flow_log(f.name)
    os.unlink(f.name)
    c = Costs.from_log(r)
    check(r["nodes"] == 1000 and abs(c.c_step - 0.0151 / 1000) < 1e-15 and abs(c.c_it_fixed - 0.08 / 200 / 1000) < 1e-15
          and c.gamg_iterations == 12 and abs(c.c_it_gamg - 0.012 / 12 / 1000) < 1e-15
          and [lv["rows"] for lv in c.gamg_levels] == [1000, 20] and c.gamg_levels[0]["sweeps"] == 2,
          "bench_flow_step log parsed (negative 'other' counted as 0; GAMG levels fine first)")
    # With -log_view and no solver comparison: the in-step solve = (KSPSolve - 6 replays) / 7 steps.
    lines = [ln for ln in log.splitlines() if "CG + GAMG" not in ln and "ICCG (" not in ln]
    lines.append("KSPSolve              13 1.0 1.1100e+00 1.0 2.46e+09 1.0 0.0e+00 0.0e+00 0.0e+00 90  0  0  0  0")
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        f.write("\n".join(lines) + "\n")
    r = read_flow_log(f.name)
    os.unlink(f.name)
    c = Costs.from_log(r)
    check(abs(in_step_solve(r) - 0.09) < 1e-12 and abs(c.c_step - 0.01 / 1000) < 1e-12
          and abs(c.c_it_fixed - 0.09 / 200 / 1000) < 1e-15,
          "-log_view: in-step solve (1.11 - 6 x 0.08) / 7 = 0.09 s, the rest of the 0.1 s step non-solve")
    r["ksp_solve_count"] = 12
    check(in_step_solve(r) is None, "-log_view with an unexpected KSPSolve count is not used")
    # Bad partition files are refused with the file and line named.
    head = "# test, 8 nodes\nnparts,part,owned,weight,local_edges,ghosts,neighbours,sent,largest_message\n"
    for body, expect in (("2,0,4,10,5,1,1,1,1\n", "1 rows for 2 parts"),
                         ("2,0,4,10,5,1,1,1,1\n2,1,x,10,5,1,1,1,1\n", "line 4: not an integer row"),
                         ("2,0,4,10,5,1,1,1,1\n2,1,3,10,5,1,1,1,1\n", "header says 8 nodes, the parts own 7")):
        with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
            f.write(head + body)
        try:
            read_partitions(f.name)
            msg = ""
        except SystemExit as e:
            msg = str(e)
        os.unlink(f.name)
        check(f.name in msg and expect in msg, f"bad partition file refused: '{expect}'")
    print("self-test passed" if ok else "self-test FAILED")
    return 0 if ok else 1


# ---------------------------------------------------------------- main


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--inputs", default=os.path.join(HERE, "inputs"))
    ap.add_argument("--partitions", default="partitions_size3.33_tetra.csv")
    ap.add_argument("--phases", default="flow_step_1rank_1000000_logview.txt",
                    help="the one-rank log whose per-node step and ICCG costs the model uses")
    ap.add_argument("--solvers-log", default="flow_step_1rank_1000000.txt",
                    help="the one-rank log whose GAMG iterations, cost and levels the model uses")
    ap.add_argument("--les", default="les_step_1rank_400000.txt",
                    help="bench_les_step log for the closure's added cost per node-step ('none': laminar)")
    ap.add_argument("--closure-variant", default="paper", help="its variant (default: the paper's set-up)")
    ap.add_argument("--small-part-log", default="flow_step_1rank_100000.txt",
                    help="one-rank log of a small mesh for the cache-resident sensitivity ('none': skip)")
    ap.add_argument("--plot", help="write the speed-up and efficiency plot here (PNG)")
    ap.add_argument("--self-test", action="store_true")
    args = ap.parse_args()
    if args.self_test:
        return self_test()

    inp = args.inputs
    parts, nodes = read_partitions(os.path.join(inp, args.partitions))
    pp = read_pingpong(os.path.join(inp, "pingpong.csv"))
    nets = [machine_network(pp), CLUSTER]
    costs = Costs.from_log(read_flow_log(os.path.join(inp, args.phases)))
    gamg_from = Costs.from_log(read_flow_log(os.path.join(inp, args.solvers_log)))
    if gamg_from.c_it_gamg is None:
        fail(f"{args.solvers_log}: no CG + GAMG row (run bench_flow_step without --no-solvers)")
    costs.c_it_gamg, costs.gamg_iterations = gamg_from.c_it_gamg, gamg_from.gamg_iterations
    costs.gamg_levels = gamg_from.gamg_levels
    costs.gamg_source = os.path.join(inp, args.solvers_log)
    les_note = "laminar (no closure cost)"
    if args.les != "none":
        costs.c_closure, les_nodes, _ = closure_cost(os.path.join(inp, args.les), args.closure_variant)
        les_note = f"{args.closure_variant} - laminar in {args.les} ({les_nodes} hexa nodes)"

    # Iterations against mesh size (one rank) and their extrapolation to this mesh.
    sizes = []
    for fn in sorted(os.listdir(inp)):
        if re.fullmatch(r"flow_step_1rank_\d+\.txt", fn):
            sizes.append(read_flow_log(os.path.join(inp, fn)))
    sizes.sort(key=lambda r: r["nodes"])
    print(f"scaling_model: {nodes} nodes ({args.partitions}); per-node costs from {os.path.basename(costs.source)} "
          f"({costs.nodes} nodes, 1 rank), GAMG from {args.solvers_log}")
    print("\ninputs")
    print(f"  non-solve work per node-step           {1e9 * costs.c_step:8.1f} ns")
    print(f"  LES closure, per node-step             {1e9 * costs.c_closure:8.1f} ns  ({les_note})")
    print(f"  ICCG, per node and iteration           {1e9 * costs.c_it_fixed:8.2f} ns  ({costs.fixed_iterations} fixed)")
    if costs.c_it_gamg:
        print(f"  CG + GAMG, per node and iteration      {1e9 * costs.c_it_gamg:8.2f} ns")
    print("  one-rank runs: nodes, ICCG its, GAMG its to 1e-6; s per node-iteration ICCG, GAMG; step s")
    for r in sizes:
        s = r["solvers"]
        if "iccg" in s and "gamg" in s:
            print(f"    {r['nodes']:>9} {s['iccg']['iterations']:>5} {s['gamg']['iterations']:>4}   "
                  f"{s['iccg']['solve'] / s['iccg']['iterations'] / r['nodes']:.3e} "
                  f"{s['gamg']['solve'] / s['gamg']['iterations'] / r['nodes']:.3e}   {r['step']:.3f}")
    gamg_its = costs.gamg_iterations
    have = [r for r in sizes if "gamg" in r["solvers"]]
    if len(have) >= 2:
        a, b = fit_power([r["nodes"] for r in have], [r["solvers"]["gamg"]["iterations"] for r in have])
        gamg_its = max(costs.gamg_iterations, int(math.ceil(a * nodes ** b)))
        print(f"  GAMG iterations ~ {a:.3g} N^{b:.3f}: {gamg_its} at {nodes} nodes (at least the measured "
              f"{costs.gamg_iterations})")
    if len([r for r in sizes if "iccg" in r["solvers"]]) >= 2:
        have_i = [r for r in sizes if "iccg" in r["solvers"]]
        a, b = fit_power([r["nodes"] for r in have_i], [r["solvers"]["iccg"]["iterations"] for r in have_i])
        print(f"  ICCG iterations to 1e-6 ~ {a:.3g} N^{b:.3f}: {a * nodes ** b:.0f} at {nodes} nodes "
              f"(the paper's fixed 200 then leave a residual well above 1e-6)")
    if costs.gamg_levels:
        print("  GAMG levels (rows, fine first, from -ksp_view): "
              + ", ".join(str(lv["rows"]) for lv in costs.gamg_levels)
              + f"; smoother sweeps {costs.gamg_levels[0].get('sweeps', '?')}")
    for net in nets:
        print(f"  network {net['name']}: alpha {1e6 * net['alpha']:.2f} us, beta {net['beta'] / 1e9:.2f} GB/s, "
              f"allreduce round {1e6 * net['a1']:.2f} us")

    Ps = [1] + sorted(parts)
    results = {}
    for solver, its in (("fixed", None), ("gamg", gamg_its)):
        if solver == "gamg" and not costs.c_it_gamg:
            continue
        for net in nets:
            key = (solver, net["name"])
            results[key] = []
            for P in Ps:
                t, c = step_time(costs, parts, P, nodes, net, solver, its)
                results[key].append((P, t, c))
    label = {"fixed": f"{costs.fixed_iterations} fixed ICCG iterations (the paper's method)",
             "gamg": f"CG + GAMG to 1e-6 ({gamg_its} iterations)"}
    for (solver, netname), rows in results.items():
        print(f"\n{label[solver]}; network: {netname}")
        print(f"  {'ranks':>5} {'imbal':>6} {'nb':>3} {'ghosts':>7} {'s/step':>10} {'compute':>9} {'halo':>9} "
              f"{'reduct':>9} {'amg lv':>9} {'speed-up':>9} {'eff':>6} {'eff16':>6} {'10-s case h':>12} {'core-h':>9}")
        t1 = rows[0][1]
        t16 = dict((P, t) for P, t, _ in rows).get(16)
        for P, t, c in rows:
            v = part_view(parts, P, nodes)
            imb = v["share"] * P
            wall_h = PAPER_STEPS * t / 3600
            print(f"  {P:>5} {imb:6.3f} {v['nb']:>3} {v['ghosts']:>7} {t:10.4f} {c['compute']:9.4f} {c['halo']:9.4f} "
                  f"{c['reductions']:9.4f} {c['amg levels']:9.4f} {t1 / t:9.1f} {t1 / t / P:6.1%} "
                  f"{(t16 / t / (P / 16) if t16 and P >= 16 else float('nan')):6.1%} {wall_h:12.1f} "
                  f"{P * wall_h:9.0f}")
    print(f"\nthe paper: {PAPER_CORES} cores, {PAPER_CORE_HOURS:.0f} core-hours ({PAPER_CORE_HOURS / PAPER_CORES:.0f} h) "
          f"for {PAPER_STEPS} steps on 3.3 M vertices")

    if args.small_part_log != "none":
        small = cache_resident_costs(costs, os.path.join(inp, args.small_part_log))
        print(f"\nsensitivity: parts of at most {small.nodes} nodes with the solve's per-node-iteration costs of "
              f"{args.small_part_log} (ICCG x{small.c_it_fixed / costs.c_it_fixed:.2f}, "
              f"GAMG x{small.c_it_gamg / costs.c_it_gamg:.2f}; cache-resident parts), network: {CLUSTER['name']}")
        print(f"  {'ranks':>5} {'ICCG s/step':>12} {'speed-up':>9} {'core-h':>8}   {'GAMG s/step':>12} {'speed-up':>9} "
              f"{'core-h':>8}")
        t1f = step_time(costs, parts, 1, nodes, CLUSTER, "fixed")[0]
        t1g = step_time(costs, parts, 1, nodes, CLUSTER, "gamg", gamg_its)[0]
        for P in Ps:
            tf = step_time(costs, parts, P, nodes, CLUSTER, "fixed", small=small)[0]
            tg = step_time(costs, parts, P, nodes, CLUSTER, "gamg", gamg_its, small=small)[0]
            print(f"  {P:>5} {tf:12.4f} {t1f / tf:9.1f} {P * PAPER_STEPS * tf / 3600:8.0f}   {tg:12.4f} {t1g / tg:9.1f} "
                  f"{P * PAPER_STEPS * tg / 3600:8.0f}")

    check_pairs(inp, nets[0])
    modelled_two_rank(inp, nets[0])
    if args.plot:
        plot(results, label, args.plot)
    return 0


def check_pairs(inp, net):
    """Measured against modelled 1 -> 2 rank speed-up at 400 k nodes."""
    pfile = os.path.join(inp, "partitions_400k_tetra.csv")
    pairs = []
    for k in range(1, 10):
        f1 = os.path.join(inp, f"flow_step_pair{k}_1rank_400000.txt")
        f2 = os.path.join(inp, f"flow_step_pair{k}_2rank_400000.txt")
        if os.path.exists(f1) and os.path.exists(f2):
            pairs.append((read_flow_log(f1), read_flow_log(f2)))
    if not pairs or not os.path.exists(pfile):
        print("\n1 -> 2 ranks: no pair logs (run measure.sh partitions pairs)")
        return
    parts, nodes = read_partitions(pfile)
    print(f"\n1 -> 2 ranks at {nodes} nodes (network: {net['name']}); model from each pair's own 1-rank run")
    print(f"  {'pair':>4} {'1 rank s':>9} {'2 ranks s':>10} {'model s':>9} {'measured':>9} {'modelled':>9}   "
          f"{'GAMG 1r':>8} {'2r':>7} {'model':>7} {'meas.':>6} {'model':>6}")
    for k, (r1, r2) in enumerate(pairs, start=1):
        if r1["nodes"] != nodes or r2["nodes"] != nodes:
            fail(f"pair {k}: {r1['nodes']} / {r2['nodes']} nodes, the partition has {nodes}")
        c = Costs.from_log(r1)
        t2, _ = step_time(c, parts, 2, nodes, net)
        t1 = r1["step"]
        g = ""
        if "gamg" in r1["solvers"] and "gamg" in r2["solvers"]:
            g1 = r1["solvers"]["gamg"]["solve"]
            g2 = r2["solvers"]["gamg"]["solve"]
            gi = r2["solvers"]["gamg"]["iterations"]
            v = part_view(parts, 2, nodes)
            gm = (c.c_it_gamg * nodes * v["share"] + halo_time(v, net, 1, 1) + REDUCTIONS_TOLERANCE
                  * allreduce(2, net["a1"]) + gamg_coarse_time(c, v, 2, nodes, net)) * gi
            g = f"   {g1:8.4f} {g2:7.4f} {gm:7.4f} {g1 / g2:6.2f} {g1 / gm:6.2f}"
        print(f"  {k:>4} {t1:9.4f} {r2['step']:10.4f} {t2:9.4f} {t1 / r2['step']:9.2f} {t1 / t2:9.2f}{g}")


def modelled_two_rank(inp, net):
    """The modelled 1 -> 2 rank speed-up for every 2-part partition with a one-rank log of the same
    mesh (flow_step_1rank_<N>.txt with N nodes as in the partition)."""
    logs = {}
    for fn in sorted(os.listdir(inp)):
        if re.fullmatch(r"flow_step_1rank_\d+\.txt", fn):
            r = read_flow_log(os.path.join(inp, fn))
            logs[r["nodes"]] = r
    lines = []
    for fn in sorted(os.listdir(inp)):
        if not re.fullmatch(r"partitions_\w+\.csv", fn):
            continue
        parts, nodes = read_partitions(os.path.join(inp, fn))
        if 2 not in parts or nodes not in logs:
            continue
        c = Costs.from_log(logs[nodes])
        t1 = step_time(c, parts, 1, nodes, net)[0]
        t2 = step_time(c, parts, 2, nodes, net)[0]
        lines.append(f"  {nodes:>9} nodes ({fn}, {os.path.basename(c.source)}): modelled speed-up {t1 / t2:.3f} "
                     f"(200 fixed ICCG iterations)")
    if lines:
        print(f"\nmodelled 1 -> 2 ranks from the one-rank logs (network: {net['name']})")
        print("\n".join(lines))


def plot(results, label, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.8), dpi=80)
    styles = {"fixed": "-", "gamg": "--"}
    for (solver, netname), rows in results.items():
        P = np.array([r[0] for r in rows], float)
        t = np.array([r[1] for r in rows])
        s = t[0] / t
        marker = "o" if netname.startswith("this") else "s"
        lab = f"{'ICCG x200' if solver == 'fixed' else 'GAMG'}, {'this machine' if marker == 'o' else 'cluster'}"
        ax1.loglog(P, s, styles[solver], marker=marker, ms=4, label=lab)
        ax2.semilogx(P, s / P, styles[solver], marker=marker, ms=4, label=lab)
    P = np.array([1, 1024.0])
    ax1.loglog(P, P, "k:", label="linear (the paper's Fig. 6)")
    ax2.semilogx(P, [1, 1], "k:")
    ax1.set_xlabel("ranks")
    ax1.set_ylabel("speed-up over 1 rank")
    ax2.set_xlabel("ranks")
    ax2.set_ylabel("parallel efficiency")
    ax2.set_ylim(0, 1.1)
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=7)
    fig.suptitle("Modelled strong scaling, truck in duct, 3.3 M nodes", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    print(f"\nplot: {path}")


if __name__ == "__main__":
    sys.exit(main())
