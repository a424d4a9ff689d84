#!/usr/bin/env python3
"""Taylor-Green vortex at Re 1600: -dE/dt of vehaero-flow runs against the 512^3 spectral DNS.

    /usr/bin/python3 compare_tgv.py LABEL=DIR/energy.csv [LABEL=DIR/energy.csv ...]
                     [--reference tests/data/reference/tgv_re1600_spectral512.csv] [--plot out.png]
                     [--end-time 20]

Each energy.csv is the [output.statistics] energy file of a run (columns step, time,
kinetic_energy, dissipation, subgrid_dissipation, ...). The dissipation rate -dE/dt is the
centred difference of the kinetic energy between neighbouring rows (at the midpoint time), so it
is the total rate the run loses energy at: the molecular and subgrid parts plus the scheme's own
dissipation. Printed per run, in units V0^3 / L: the peak of -dE/dt, its time, the errors of both
against the reference's peak (0.012858 at t = 8.97), and the largest and root-mean-square
differences from the reference curve over t in [0, end time], relative to the reference peak;
also -dE/dt at t = 1 over the reference's (the laminar phase, where a smooth field makes any
excess the scheme's or the model's own dissipation), and the share of -dE/dt that
2 nu <S:S> + 2 <nu_SGS S:S> accounts for at the reference's peak time (the rest is the scheme's).
Exits 1 when a run has NaN/Inf.
"""
import argparse
import math
import os
import sys

import numpy as np


def read_csv(path):
    with open(path) as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    header = lines[0].strip().split(",")
    data = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    return {name: data[:, k] for k, name in enumerate(header)}


def dissipation_rate(run):
    t, e = run["time"], run["kinetic_energy"]
    keep = np.concatenate(([True], np.diff(t) > 0))  # a restart may repeat a row
    t, e = t[keep], e[keep]
    return 0.5 * (t[1:] + t[:-1]), -np.diff(e) / np.diff(t)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default_ref = os.path.join(here, "..", "..", "tests", "data", "reference", "tgv_re1600_spectral512.csv")
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="LABEL=path/to/energy.csv")
    p.add_argument("--reference", default=default_ref)
    p.add_argument("--plot", default="")
    p.add_argument("--end-time", type=float, default=20.0)
    a = p.parse_args()

    ref = read_csv(a.reference)
    tr, er = ref["time"], ref["dissipation_rate"]
    k = int(np.argmax(er))
    ref_peak, ref_time = er[k], tr[k]
    print(f"reference: peak -dE/dt = {ref_peak:.6f} at t = {ref_time:.2f} ({os.path.basename(a.reference)})")
    print("| run | peak -dE/dt | error | t of peak | error | max diff / peak | rms diff / peak | "
          "at t = 1 / DNS | model share at t_ref |")
    print("|---|---|---|---|---|---|---|---|---|")
    curves = []
    bad = False
    for spec in a.runs:
        label, _, path = spec.partition("=")
        if not path:
            label, path = os.path.basename(os.path.dirname(spec)) or spec, spec
        run = read_csv(path)
        if not np.all(np.isfinite(run["kinetic_energy"])):
            print(f"{label}: NaN/Inf in {path}")
            bad = True
            continue
        t, eps = dissipation_rate(run)
        inside = t <= a.end_time
        t, eps = t[inside], eps[inside]
        j = int(np.argmax(eps))
        peak, when = eps[j], t[j]
        ref_at = np.interp(t, tr, er)
        window = t <= min(a.end_time, tr[-1])
        diff = (eps - ref_at)[window]
        resolved = run["dissipation"] + run["subgrid_dissipation"]
        resolved_at = float(np.interp(ref_time, run["time"], resolved))
        total_at = float(np.interp(ref_time, t, eps))
        early = float(np.interp(1.0, t, eps)) / float(np.interp(1.0, tr, er))
        print(f"| {label} | {peak:.5f} | {100 * (peak / ref_peak - 1):+.1f} % | {when:.2f} | "
              f"{when - ref_time:+.2f} | {np.max(np.abs(diff)) / ref_peak:.3f} | "
              f"{math.sqrt(np.mean(diff ** 2)) / ref_peak:.3f} | {early:.2f} | {resolved_at / total_at:.2f} |")
        curves.append((label, t, eps))
    if a.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot(tr, er, "k-", lw=2.5, label="512$^3$ spectral DNS (HiOCFD C3.5)")
        for label, t, eps in curves:
            ax.plot(t, eps, lw=1.3, label=label)
        ax.set_xlim(0, a.end_time)
        ax.set_xlabel("t V0 / L")
        ax.set_ylabel("-dE/dt  (V0$^3$ / L)")
        ax.set_title("Taylor-Green vortex, Re = 1600")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=110)
        print(f"plot: {a.plot}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
