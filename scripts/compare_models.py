#!/usr/bin/env python3
"""Compares reduced-order aerodynamic models of a coupled crosswind run with the coupled LES:
the quasi-steady model (wind at the CG) and the strip model (aero/strip_model.hpp), each coupled
with the truck and its driver (vehaero-crosswind --aero quasi-steady | strip).

    compare_models.py LES.csv QUASI_STEADY.csv STRIP.csv --output-dir D [--start-X 20 --length 50 --speed 25.1]

The files have the columns of vehaero-crosswind's coupled.csv. Errors against the LES of: the
yaw-moment peaks at gust entry (largest M_z while the CG is in the first half of the region) and
exit (most negative M_z after it), their times, the peak lateral deviation (largest |Y|), and the
steering-wheel extrema (largest and smallest A). Writes D/model_comparison.toml,
D/model_comparison.md and D/models_loads.png, D/models_deviation_yaw.png,
D/models_yaw_rate_steering.png (three curves each). Exit 2 on unreadable input.
"""
import argparse
import os
import sys

import numpy as np

from compare_crosswind import plot_curves  # the same figures layout, beside this script

KEYS = ("Y", "psi_deg", "A_deg", "Mz", "Fy", "psi_dot_deg_s")


def read(path):
    try:
        with open(path) as f:
            lines = [l for l in f if not l.startswith("#")]
        names = lines[0].strip().split(",")
        data = np.array([[float(v) for v in l.split(",")] for l in lines[1:] if l.strip()])
    except (OSError, ValueError, IndexError) as e:
        print(f"compare_models.py: cannot read {path}: {e}", file=sys.stderr)
        sys.exit(2)
    if data.ndim != 2 or data.shape[0] < 3:
        print(f"compare_models.py: {path} has too few rows", file=sys.stderr)
        sys.exit(2)
    return {n: data[:, i] for i, n in enumerate(names)}


def extremum(t, y, t0, t1, sign):
    """The largest sign*y on [t0, t1]: (value, time)."""
    m = (t >= t0) & (t <= t1)
    i = np.argmax(sign * y[m])
    return float(y[m][i]), float(t[m][i])


def metrics(t, s, t_mid, t_exit, t_end):
    r = {}
    r["yaw_moment_entry_peak_Nm"], r["yaw_moment_entry_peak_t"] = extremum(t, s["Mz"], 0, t_mid, +1)
    r["yaw_moment_exit_peak_Nm"], r["yaw_moment_exit_peak_t"] = extremum(t, s["Mz"], t_mid, t_exit + 1.5, -1)
    i = int(np.argmax(np.abs(s["Y"])))
    r["peak_deviation_m"], r["peak_deviation_t"] = float(s["Y"][i]), float(t[i])
    r["steering_max_deg"], r["steering_max_t"] = extremum(t, s["A_deg"], 0, t_end, +1)
    r["steering_min_deg"], r["steering_min_t"] = extremum(t, s["A_deg"], 0, t_end, -1)
    i = int(np.argmax(np.abs(s["psi_dot_deg_s"])))
    r["peak_yaw_rate_deg_s"] = float(s["psi_dot_deg_s"][i])
    return r


def main():
    p = argparse.ArgumentParser()
    p.add_argument("les")
    p.add_argument("quasi_steady")
    p.add_argument("strip")
    p.add_argument("--output-dir", default=".")
    p.add_argument("--start-X", type=float, default=20.0, help="X of the crosswind's upstream edge (m)")
    p.add_argument("--length", type=float, default=50.0, help="length of the crosswind region (m)")
    p.add_argument("--speed", type=float, default=25.1, help="vehicle speed (m/s), for the region's times")
    a = p.parse_args()
    runs = {"les": read(a.les), "quasi_steady": read(a.quasi_steady), "strip": read(a.strip)}
    t = runs["les"]["t"]
    t_end = min(r["t"][-1] for r in runs.values())
    t = t[t <= t_end]
    series = {n: {k: np.interp(t, r["t"], r[k]) for k in KEYS} for n, r in runs.items()}
    t_mid = (a.start_X + 0.5 * a.length) / a.speed
    t_exit = (a.start_X + a.length) / a.speed
    m = {n: metrics(t, s, t_mid, t_exit, t_end) for n, s in series.items()}
    errors = {}
    for n in ("quasi_steady", "strip"):
        for k, v in m[n].items():
            errors[f"{n}_error_{k}"] = abs(v - m["les"][k])
        # rms over the run of the yaw moment and of the deviation
        errors[f"{n}_rms_error_Mz_Nm"] = float(np.sqrt(np.mean((series[n]["Mz"] - series["les"]["Mz"]) ** 2)))
        errors[f"{n}_rms_error_Y_m"] = float(np.sqrt(np.mean((series[n]["Y"] - series["les"]["Y"]) ** 2)))
    goal = {}
    for k in ("yaw_moment_entry_peak_Nm", "yaw_moment_exit_peak_Nm", "peak_deviation_m"):
        q = errors[f"quasi_steady_error_{k}"]
        goal[f"ratio_{k}"] = errors[f"strip_error_{k}"] / q if q > 0 else float("inf")
    goal["goal_met"] = all(v <= 1.0 / 3.0 for v in goal.values())

    os.makedirs(a.output_dir, exist_ok=True)
    out = os.path.join(a.output_dir, "model_comparison.toml")
    with open(out + ".partial", "w") as f:
        f.write(f"# Reduced-order models against the coupled LES ({a.les}), up to t = {t_end:.2f} s;\n"
                f"# quasi-steady: {a.quasi_steady}; strip: {a.strip}. SI units, angles in degrees.\n")
        for n in ("les", "quasi_steady", "strip"):
            f.write(f"\n[{n}]\n")
            for k, v in m[n].items():
                f.write(f"{k} = {v:.6g}\n")
        f.write("\n[errors]  # |model - LES|\n")
        for k, v in errors.items():
            f.write(f"{k} = {v:.6g}\n")
        f.write("\n[goal]  # strip error / quasi-steady error; the goal is <= 1/3 for all three\n")
        for k, v in goal.items():
            f.write(f"{k} = {str(v).lower() if isinstance(v, bool) else f'{v:.4g}'}\n")
    os.replace(out + ".partial", out)

    rows = [("yaw-moment peak at gust entry", "yaw_moment_entry_peak_Nm", "yaw_moment_entry_peak_t", 1e-3, "kN m"),
            ("yaw-moment peak at gust exit", "yaw_moment_exit_peak_Nm", "yaw_moment_exit_peak_t", 1e-3, "kN m"),
            ("peak lateral deviation", "peak_deviation_m", "peak_deviation_t", 1, "m"),
            ("largest steering-wheel angle", "steering_max_deg", "steering_max_t", 1, "deg"),
            ("smallest steering-wheel angle", "steering_min_deg", "steering_min_t", 1, "deg")]
    md = ["| quantity | LES | quasi-steady (error) | strip (error) | strip / quasi-steady error |",
          "|---|---|---|---|---|"]
    for label, kv, kt, scale, unit in rows:
        def cell(n):
            s = f"{m[n][kv] * scale:.3g} {unit} at {m[n][kt]:.2f} s"
            if n != "les":
                s += f" ({errors[f'{n}_error_{kv}'] * scale:.3g}; {errors[f'{n}_error_{kt}']:.2f} s)"
            return s
        q = errors[f"quasi_steady_error_{kv}"]
        ratio = errors[f"strip_error_{kv}"] / q if q > 0 else float("inf")
        md.append(f"| {label} | {cell('les')} | {cell('quasi_steady')} | {cell('strip')} | {ratio:.2f} |")
    md += ["", f"rms error of M_z over 0-{t_end:.1f} s: quasi-steady {errors['quasi_steady_rms_error_Mz_Nm'] / 1e3:.2f} kN m, "
           f"strip {errors['strip_rms_error_Mz_Nm'] / 1e3:.2f} kN m; of Y: quasi-steady {errors['quasi_steady_rms_error_Y_m']:.3f} m, "
           f"strip {errors['strip_rms_error_Y_m']:.3f} m. Goal (strip error <= 1/3 of the quasi-steady one in the two "
           f"yaw-moment peaks and the peak deviation): {'met' if goal['goal_met'] else 'not met'}.", ""]
    with open(os.path.join(a.output_dir, "model_comparison.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))

    figs = [("models_loads.png", [("Fy", "side force F_y (N)"), ("Mz", "yaw moment M_z (N m)")]),
            ("models_deviation_yaw.png", [("Y", "lateral deviation Y (m)"), ("psi_deg", "yaw angle ψ (deg)")]),
            ("models_yaw_rate_steering.png", [("psi_dot_deg_s", "yaw rate (deg/s)"), ("A_deg", "steering-wheel angle A (deg)")])]
    curves = [(series["les"], "-", "coupled LES"), (series["quasi_steady"], "--", "quasi-steady"),
              (series["strip"], "-.", "strip model")]
    plot_curves(a.output_dir, t, curves, figs, "compare_models.py")
    return 0


if __name__ == "__main__":
    sys.exit(main())
