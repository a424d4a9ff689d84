#!/usr/bin/env python3
"""Compares a coupled (LES) crosswind run with the quasi-steady one, as the seed paper does
(Nakashima et al., Computers & Fluids 80 (2013), Section 3.3, Figs. 8, 11, 12).

    compare_crosswind.py COUPLED.csv QUASI_STEADY.csv --output-dir D [--start-X 20 --length 50 --speed 25.1]

Both files have the columns of vehaero-quasi-steady / vehaero-crosswind. Writes D/comparison.toml,
D/comparison.md and the figures D/compare_fig08_loads.png, compare_fig11_deviation_yaw.png,
compare_fig12_yaw_rate_steering.png (each with both curves). Exit 2 on unreadable input.
"""
import argparse
import math
import os
import sys

import numpy as np

# The paper's reported findings (Section 3.3), for the table.
PAPER = {
    "yaw_moment_entry_peak_t": 0.88,
    "yaw_moment_exit_peak_t": 2.87,
    "max_deviation_difference_m": 0.83,
    "max_deviation_difference_t": 3.2,
    "deviation_at_maximum_difference_m": 0.53,  # quasi-steady larger, near t = 5.8 s
    "yaw_plateau_deg": 4.0,  # "around 4 deg until t = 4 s" (coupled)
    "max_steering_difference_deg": 35.0,  # at t = 2.2 s and 4.0 s
    "positive_steering_extremum_ratio": 2.5,  # quasi-steady / coupled
}


def read(path):
    try:
        with open(path) as f:
            lines = [l for l in f if not l.startswith("#")]
        names = lines[0].strip().split(",")
        data = np.array([[float(v) for v in l.split(",")] for l in lines[1:] if l.strip()])
    except (OSError, ValueError, IndexError) as e:
        sys.exit(f"compare_crosswind.py: cannot read {path}: {e}")
    if data.ndim != 2 or data.shape[0] < 3:
        sys.exit(f"compare_crosswind.py: {path} has too few rows")
    return {n: data[:, i] for i, n in enumerate(names)}


def extremum(t, y, t0, t1, sign):
    """The largest sign*y on [t0, t1]: (value, time)."""
    m = (t >= t0) & (t <= t1)
    if not m.any():
        return float("nan"), float("nan")
    i = np.argmax(sign * y[m])
    return float(y[m][i]), float(t[m][i])


def plot_curves(output_dir, t, curves, figs, program):
    """One figure per (file name, panels) of `figs`, a panel per (column, axis label), each with every
    (series, line style, legend label) of `curves` against t; no figures without matplotlib."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print(f"{program}: matplotlib not found, no figures")
        return
    for name, panels in figs:
        fig, axes = plt.subplots(len(panels), 1, figsize=(7, 6), sharex=True)
        for ax, (k, label) in zip(axes, panels):
            for series, style, legend in curves:
                ax.plot(t, series[k], style, label=legend)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes[0].legend()
        axes[-1].set_xlabel("t (s)")
        fig.tight_layout()
        fig.savefig(os.path.join(output_dir, name), dpi=110)
        plt.close(fig)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("coupled")
    p.add_argument("quasi_steady")
    p.add_argument("--output-dir", default=".")
    p.add_argument("--start-X", type=float, default=20.0, help="X of the crosswind's upstream edge (m)")
    p.add_argument("--length", type=float, default=50.0, help="length of the crosswind region (m)")
    p.add_argument("--speed", type=float, default=25.1, help="vehicle speed (m/s), for the region's times")
    a = p.parse_args()
    c, q = read(a.coupled), read(a.quasi_steady)
    t = c["t"]
    t_end = min(t[-1], q["t"][-1])
    m = t <= t_end
    t = t[m]
    qi = {k: np.interp(t, q["t"], q[k]) for k in ("Y", "psi_deg", "A_deg", "Mz", "Fy", "psi_dot_deg_s")}
    ci = {k: c[k][m] for k in ("Y", "psi_deg", "A_deg", "Mz", "Fy", "psi_dot_deg_s")}
    t_mid = (a.start_X + 0.5 * a.length) / a.speed  # the CG in the middle of the region
    t_exit = (a.start_X + a.length) / a.speed
    r = {}
    for name, s in (("coupled", ci), ("quasi_steady", qi)):
        r[f"{name}_yaw_moment_entry_peak_Nm"], r[f"{name}_yaw_moment_entry_peak_t"] = extremum(t, s["Mz"], 0, t_mid, +1)
        r[f"{name}_yaw_moment_exit_peak_Nm"], r[f"{name}_yaw_moment_exit_peak_t"] = extremum(t, s["Mz"], t_mid, t_exit + 1.5, -1)
        r[f"{name}_max_deviation_m"], r[f"{name}_max_deviation_t"] = extremum(t, s["Y"], 0, t_end, +1)
        plateau = (t >= 2.0) & (t <= 4.0)
        r[f"{name}_yaw_plateau_deg"] = float(np.mean(s["psi_deg"][plateau])) if plateau.any() else float("nan")
        r[f"{name}_positive_steering_extremum_deg"], r[f"{name}_positive_steering_extremum_t"] = extremum(
            t, s["A_deg"], 0, t_end, +1)
    dY = ci["Y"] - qi["Y"]
    i = int(np.argmax(np.abs(dY)))
    r["max_deviation_difference_m"], r["max_deviation_difference_t"] = float(abs(dY[i])), float(t[i])
    r["deviation_at_maximum_difference_m"] = r["quasi_steady_max_deviation_m"] - r["coupled_max_deviation_m"]
    dA = ci["A_deg"] - qi["A_deg"]
    i = int(np.argmax(np.abs(dA)))
    r["max_steering_difference_deg"], r["max_steering_difference_t"] = float(abs(dA[i])), float(t[i])
    pc = r["coupled_positive_steering_extremum_deg"]
    r["positive_steering_extremum_ratio"] = r["quasi_steady_positive_steering_extremum_deg"] / pc if pc > 0 else float("nan")
    r["end_time"] = float(t_end)

    os.makedirs(a.output_dir, exist_ok=True)
    with open(os.path.join(a.output_dir, "comparison.toml.partial"), "w") as f:
        f.write(f"# Coupled ({a.coupled}) against quasi-steady ({a.quasi_steady}); SI units, angles in degrees.\n")
        for k, v in r.items():
            f.write(f"{k} = {v:.6g}\n")
        f.write("\n[paper]  # Nakashima et al. (2013), Section 3.3\n")
        for k, v in PAPER.items():
            f.write(f"{k} = {v}\n")
    os.replace(os.path.join(a.output_dir, "comparison.toml.partial"), os.path.join(a.output_dir, "comparison.toml"))

    rows = [
        ("yaw-moment peak at gust entry (N m, t)", "yaw_moment_entry_peak_Nm", "yaw_moment_entry_peak_t", "t = 0.88 s"),
        ("yaw-moment peak at gust exit (N m, t)", "yaw_moment_exit_peak_Nm", "yaw_moment_exit_peak_t", "t = 2.87 s"),
        ("largest lateral deviation (m, t)", "max_deviation_m", "max_deviation_t", "near t = 5.8 s, quasi-steady 0.53 m larger"),
        ("mean yaw angle over 2-4 s (deg)", "yaw_plateau_deg", None, "about 4 deg until 4 s (coupled)"),
        ("positive steering extremum (deg, t)", "positive_steering_extremum_deg", "positive_steering_extremum_t", "coupled 2.5x smaller"),
    ]
    md = ["# Coupled LES against quasi-steady analysis", "",
          f"`{a.coupled}` against `{a.quasi_steady}`, up to t = {t_end:.2f} s (scripts/compare_crosswind.py).", "",
          "| quantity | coupled | quasi-steady | paper |", "|---|---|---|---|"]
    for label, kv, kt, paper in rows:
        def cell(name):
            v = r[f"{name}_{kv}"]
            return f"{v:.4g}" + (f" at {r[f'{name}_{kt}']:.2f} s" if kt else "")
        md.append(f"| {label} | {cell('coupled')} | {cell('quasi_steady')} | {paper} |")
    md += ["", "| difference | this run | paper |", "|---|---|---|",
           f"| largest \\|Y_coupled − Y_quasi-steady\\| | {r['max_deviation_difference_m']:.3f} m at {r['max_deviation_difference_t']:.2f} s | 0.83 m at 3.2 s |",
           f"| quasi-steady minus coupled largest deviation | {r['deviation_at_maximum_difference_m']:.3f} m | 0.53 m |",
           f"| largest \\|A_coupled − A_quasi-steady\\| | {r['max_steering_difference_deg']:.1f} deg at {r['max_steering_difference_t']:.2f} s | 35 deg at 2.2 s and 4.0 s |",
           f"| positive steering extremum, quasi-steady / coupled | {r['positive_steering_extremum_ratio']:.2f} | 2.5 |", ""]
    with open(os.path.join(a.output_dir, "comparison.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))

    figs = [("compare_fig08_loads.png", [("Mz", "yaw moment M_z (N m)"), ("Fy", "side force F_y (N)")]),
            ("compare_fig11_deviation_yaw.png", [("Y", "lateral deviation Y (m)"), ("psi_deg", "yaw angle ψ (deg)")]),
            ("compare_fig12_yaw_rate_steering.png", [("psi_dot_deg_s", "yaw rate (deg/s)"), ("A_deg", "steering-wheel angle A (deg)")])]
    plot_curves(a.output_dir, t, [(ci, "-", "coupled (LES)"), (qi, "--", "quasi-steady")], figs, "compare_crosswind.py")
    return 0


if __name__ == "__main__":
    sys.exit(main())
