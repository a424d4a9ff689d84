#!/usr/bin/env python3
"""Strouhal number, mean drag and rms lift from a vehaero-flow force history (forces.csv).

The statistics are taken over whole shedding periods: the window runs from the first to the last
upward zero crossing of the lift coefficient (about its mean) after --skip, so a half period at
either end does not bias the mean drag or the rms lift. The period is the mean spacing of those
crossings (interpolated linearly between samples), St = D / (U T).

    analyse_forces.py forces.csv [--skip 60] [--D 1] [--U 1] [--plot history.png]
                      [--reference square_cylinder_benchmarks.csv --case NAME --tolerance 0.05]
                      [--quantities St,Cd,Cl_rms] [--check Cd:mean_drag_coefficient_from_wake_momentum:0.15]
                      [--summary summary.txt]
    analyse_forces.py --self-test

With --reference, each quantity is compared with the row (case, quantity) of the reference CSV
(value, or the middle of lower..upper with the interval's half width added to the tolerance), and
the exit status is 1 when any differs by more than the tolerance (relative), 2 on bad input.
--check QUANTITY:REFERENCE_QUANTITY:TOLERANCE (repeatable) replaces the default comparison of that
quantity: with another row of the reference file and its own tolerance.
--self-test checks the statistics on synthetic histories of known St, mean Cd and rms Cl.
"""
import argparse
import csv
import math
import os
import sys

QUANTITY_COLUMNS = {
    "St": "Strouhal_number",
    "Cd": "mean_drag_coefficient",
    "Cl_rms": "rms_lift_coefficient",
}


def fail(message):
    print(f"analyse_forces.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_history(path):
    try:
        with open(path, newline="") as f:
            rows = [line for line in f if line.strip() and not line.startswith("#")]
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    reader = csv.DictReader(rows)
    for column in ("time", "Cx", "Cy"):
        if reader.fieldnames is None or column not in reader.fieldnames:
            fail(f"{path}: no column '{column}' (is it an [output.forces] file of vehaero-flow?)")
    t, cd, cl = [], [], []
    for n, row in enumerate(reader, start=2):
        try:
            t.append(float(row["time"]))
            cd.append(float(row["Cx"]))
            cl.append(float(row["Cy"]))
        except (TypeError, ValueError):
            fail(f"{path}: data row {n}: not a number")
        if not all(math.isfinite(x) for x in (t[-1], cd[-1], cl[-1])):
            fail(f"{path}: data row {n}: NaN or Inf (the run diverged?)")
    return t, cd, cl


def up_crossings(t, y, level):
    """Times where y - level changes from negative to non-negative, linearly interpolated."""
    out = []
    for i in range(1, len(t)):
        a, b = y[i - 1] - level, y[i] - level
        if a < 0 <= b:
            out.append(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a))
    return out


def window_mean(t, y, t0, t1):
    """Time average of the piecewise-linear y over [t0, t1] (trapezoidal rule, clipped)."""
    total = 0.0
    for i in range(1, len(t)):
        a, b = max(t[i - 1], t0), min(t[i], t1)
        if b <= a:
            continue
        def at(x):
            return y[i - 1] + (y[i] - y[i - 1]) * (x - t[i - 1]) / (t[i] - t[i - 1])
        total += 0.5 * (at(a) + at(b)) * (b - a)
    return total / (t1 - t0)


def statistics(t, cd, cl, skip, D, U):
    idx = [i for i, x in enumerate(t) if x >= skip]
    if len(idx) < 10:
        fail(f"fewer than 10 samples after t = {skip} (the run ends at t = {t[-1] if t else 0})")
    tt = [t[i] for i in idx]
    cdd = [cd[i] for i in idx]
    cll = [cl[i] for i in idx]
    level = sum(cll) / len(cll)
    ups = up_crossings(tt, cll, level)
    if len(ups) < 3:
        fail(f"fewer than two whole lift periods after t = {skip}: no steady shedding to analyse")
    t0, t1 = ups[0], ups[-1]
    periods = len(ups) - 1
    T = (t1 - t0) / periods
    cl_mean = window_mean(tt, cll, t0, t1)
    cl_sq = window_mean(tt, [(c - cl_mean) ** 2 for c in cll], t0, t1)
    cd_mean = window_mean(tt, cdd, t0, t1)
    # Spread of the period between crossings: a measure of how periodic the signal is.
    spacings = [b - a for a, b in zip(ups, ups[1:])]
    spread = (max(spacings) - min(spacings)) / T
    return {
        "St": D / (U * T),
        "Cd": cd_mean,
        "Cl_rms": math.sqrt(cl_sq),
        "Cl_mean": cl_mean,
        "Cd_rms": math.sqrt(window_mean(tt, [(c - cd_mean) ** 2 for c in cdd], t0, t1)),
        "period": T,
        "periods": periods,
        "window": (t0, t1),
        "period_spread": spread,
    }


def reference_value(path, case, quantity):
    try:
        with open(path, newline="") as f:
            rows = [line for line in f if line.strip() and not line.startswith("#")]
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    for row in csv.DictReader(rows):
        if row.get("case") == case and row.get("quantity") == quantity:
            if row.get("value"):
                return float(row["value"]), 0.0
            lo, hi = float(row["lower"]), float(row["upper"])
            return 0.5 * (lo + hi), 0.5 * (hi - lo)
    fail(f"{path}: no row for case '{case}' and quantity '{quantity}'")


def plot(path, t, cd, cl, stats, title):
    try:
        import matplotlib
    except ImportError:
        fail(f"--plot {path}: this python ({sys.executable}) has no matplotlib (Debian: python3-matplotlib)")

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 5.5))
    ax[0].plot(t, cd, lw=0.8)
    ax[0].set_ylabel("C_d")
    ax[1].plot(t, cl, lw=0.8)
    ax[1].set_ylabel("C_l")
    ax[1].set_xlabel("t U / D")
    for a in ax:
        a.axvspan(*stats["window"], color="0.9", zorder=0)
        a.grid(alpha=0.3)
    ax[0].set_title(
        f"{title}\nSt = {stats['St']:.4f}, mean C_d = {stats['Cd']:.3f}, rms C_l = {stats['Cl_rms']:.3f}"
        f" over {stats['periods']} periods (shaded)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path + ".partial.png", dpi=120)

    os.replace(path + ".partial.png", path)


def synthetic(times, period, cl_mean, cl_amplitude, cd_mean):
    """Lift at the shedding frequency, drag at twice it (as behind a bluff body), both with a phase."""
    cl = [cl_mean + cl_amplitude * math.sin(2 * math.pi * x / period + 0.4) for x in times]
    cd = [cd_mean + 0.1 * math.sin(4 * math.pi * x / period + 1.1) for x in times]
    return cd, cl


def self_test():
    """Known St, mean Cd, rms Cl recovered from uniform and from irregular samples; bad input refused."""
    import random
    import tempfile

    period, cl_mean, cl_amplitude, cd_mean = 6.25, 0.2, 1.5, 1.4  # St = 0.16 for D = U = 1
    exact = {"St": 1 / period, "Cd": cd_mean, "Cl_rms": cl_amplitude / math.sqrt(2), "Cl_mean": cl_mean}

    def worst_error(times):
        cd, cl = synthetic(times, period, cl_mean, cl_amplitude, cd_mean)
        s = statistics(times, cd, cl, 20.0, 1.0, 1.0)
        return max(abs(s[q] - v) / abs(v) for q, v in exact.items()), s

    # 200 samples a period: every period is sampled alike, so the interpolated crossings are exactly one
    # period apart and the trapezoid rule over whole periods of a trigonometric signal is exact: round-off
    # (measured 2.9e-15).
    error, s = worst_error([k * period / 200 for k in range(0, 16001) if k * period / 200 <= 100])
    assert error < 1e-13, (error, s)
    assert s["periods"] == 12 and s["period_spread"] < 1e-13, s
    # Irregular steps (the adaptive time step of a run), 50 to 400 a period: the O(dt^2) errors of the
    # linear interpolation at the crossings and in the trapezoid rule; worst the mean lift (1.2e-4 of
    # its 0.2), St 2e-7.
    rng = random.Random(7)
    times = [0.0]
    while times[-1] < 100:
        times.append(times[-1] + period * rng.uniform(1 / 400, 1 / 50))
    error, s = worst_error(times)
    assert error < 5e-4, (error, s)
    # A 5 % longer period gives St 1/1.05 of the above (measured to 5e-8).
    cd, cl = synthetic(times, 1.05 * period, cl_mean, cl_amplitude, cd_mean)
    assert abs(statistics(times, cd, cl, 20.0, 1.0, 1.0)["St"] * period - 1 / 1.05) < 1e-6
    # A NaN in the history, and too short a run, are refused (exit status 2), not averaged.
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "forces.csv")
        with open(path, "w") as f:
            f.write("time,Cx,Cy\n0,1.4,0\n0.1,nan,0.1\n")
        for call in (lambda: read_history(path), lambda: statistics([0.1 * k for k in range(50)], [1.0] * 50,
                                                                    [0.0] * 50, 1.0, 1.0, 1.0)):
            try:
                call()
            except SystemExit as e:
                assert e.code == 2
            else:
                raise AssertionError("bad input was accepted")
    print("analyse_forces.py: self-test passed")
    return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("forces")
    p.add_argument("--skip", type=float, default=None, help="start-up to leave out (default: half the run)")
    p.add_argument("--D", type=float, default=1.0)
    p.add_argument("--U", type=float, default=1.0)
    p.add_argument("--plot")
    p.add_argument("--title", default="square cylinder")
    p.add_argument("--reference")
    p.add_argument("--case")
    p.add_argument("--tolerance", type=float, default=0.05)
    p.add_argument("--quantities", default="St,Cd,Cl_rms")
    p.add_argument("--check", action="append", default=[])
    p.add_argument("--summary")
    a = p.parse_args()

    t, cd, cl = read_history(a.forces)
    if not t:
        fail(f"{a.forces}: no data rows")
    skip = a.skip if a.skip is not None else 0.5 * t[-1]
    s = statistics(t, cd, cl, skip, a.D, a.U)
    lines = [
        f"window t = {s['window'][0]:.3f} .. {s['window'][1]:.3f} ({s['periods']} periods, spread of the period "
        f"{100 * s['period_spread']:.2f} %)",
        f"St = {s['St']:.5f}",
        f"mean Cd = {s['Cd']:.5f}",
        f"rms Cl = {s['Cl_rms']:.5f}",
        f"mean Cl = {s['Cl_mean']:.5f}",
        f"rms Cd = {s['Cd_rms']:.5f}",
    ]
    status = 0
    if a.reference:
        if not a.case:
            fail("--reference needs --case")
        checks = {q: (QUANTITY_COLUMNS.get(q), a.tolerance) for q in a.quantities.split(",")}
        for c in a.check:
            parts = c.split(":")
            if len(parts) != 3:
                fail(f"--check '{c}': expected QUANTITY:REFERENCE_QUANTITY:TOLERANCE")
            try:
                checks[parts[0]] = (parts[1], float(parts[2]))
            except ValueError:
                fail(f"--check '{c}': the tolerance is not a number")
        for q, (column, tolerance) in checks.items():
            if q not in QUANTITY_COLUMNS:
                fail(f"unknown quantity '{q}' (known: {', '.join(QUANTITY_COLUMNS)})")
            ref, half_width = reference_value(a.reference, a.case, column)
            rel = abs(s[q] - ref) / abs(ref)
            allowed = tolerance + half_width / abs(ref)
            ok = rel <= allowed
            status = status or (0 if ok else 1)
            lines.append(
                f"{q}: {s[q]:.5f} vs {ref:.5f} ({a.case} {column}): {100 * rel:.2f} % "
                f"{'<=' if ok else '>'} {100 * allowed:.2f} % {'ok' if ok else 'FAILED'}"
            )
    print("\n".join(lines))
    if a.summary:
        with open(a.summary + ".partial", "w") as f:
            f.write("\n".join(lines) + "\n")

        os.replace(a.summary + ".partial", a.summary)
    if a.plot:
        plot(a.plot, t, cd, cl, s, a.title)
    return status


if __name__ == "__main__":
    sys.exit(main())
