#!/usr/bin/env python3
"""Maps of the crosswind response over vehicle speed and crosswind speed with a reduced-order
model of a coupled case (vehaero-crosswind --aero strip | quasi-steady, --vehicle-speed,
--crosswind-speed): peak lateral deviation, peak yaw rate and steering-wheel amplitude (largest |A|).

    strip_speed_maps.py CASE.toml --build build --output-dir D [--aero strip] [--end-time 10]
        [--vehicle-speeds 15:35:2.5] [--crosswind-speeds 10:30:2.5] [--replot]

Runs the app once per pair (in D/runs/), writes D/speed_map_<aero>.csv (one row per pair: speeds,
the three peaks, the largest |beta_w| at the CG, status) and D/speed_map_<aero>.png. A pair the
model refuses (an aerodynamic yaw angle beyond its table and the allowed extrapolation) is a blank
cell. Cells with |beta_w| beyond the sweep's 45 deg (extrapolated) are marked x; the calibration
point of the lags is marked. --replot draws the figure again from D/speed_map_<aero>.csv.
"""
import argparse
import os
import subprocess
import sys

import numpy as np


def grid(text):
    a, b, h = (float(v) for v in text.split(":"))
    return np.round(np.arange(a, b + 0.5 * h, h), 6)


def read_summary(path):
    r = {}
    with open(path) as f:
        for line in f:
            line = line.split("#")[0].strip()
            if "=" in line and not line.startswith("["):
                k, v = (s.strip() for s in line.split("=", 1))
                try:
                    r[k] = float(v)
                except ValueError:
                    pass
    return r


def main():
    p = argparse.ArgumentParser()
    p.add_argument("case")
    p.add_argument("--build", default="build")
    p.add_argument("--output-dir", default="out/speed_maps")
    p.add_argument("--aero", default="strip", choices=["strip", "quasi-steady"])
    p.add_argument("--end-time", type=float, default=10.0)
    p.add_argument("--vehicle-speeds", default="15:35:2.5")
    p.add_argument("--crosswind-speeds", default="10:30:2.5")
    p.add_argument("--sweep-limit-deg", type=float, default=45.0, help="largest yaw angle of the sweep")
    p.add_argument("--calibrated", default="25.1,25.1", help="vehicle, crosswind speed of the calibration")
    p.add_argument("--replot", action="store_true", help="only redraw the figure from the CSV")
    a = p.parse_args()
    app = os.path.join(a.build, "apps", "vehaero-crosswind")
    stem = a.aero.replace("-", "_")
    U, W = grid(a.vehicle_speeds), grid(a.crosswind_speeds)
    rows = []
    out = os.path.join(a.output_dir, f"speed_map_{stem}.csv")
    for u in ([] if a.replot else U):
        for w in W:
            d = os.path.join(a.output_dir, "runs", f"U{u:g}_W{w:g}")
            cmd = [app, a.case, "--aero", a.aero, "--vehicle-speed", f"{u:g}", "--crosswind-speed", f"{w:g}",
                   "--end-time", f"{a.end_time:g}", "--output-dir", d]
            res = subprocess.run(cmd, capture_output=True, text=True)
            if res.returncode != 0:
                rows.append([u, w, np.nan, np.nan, np.nan, np.nan, 1])
                print(f"U {u:g} W {w:g}: refused: {res.stderr.strip().splitlines()[-1] if res.stderr else ''}")
                continue
            s = read_summary(os.path.join(d, f"coupled_{stem}_summary.toml"))
            rows.append([u, w, abs(s["peak_deviation_Y"]), abs(s["peak_yaw_rate_deg_s"]),
                         abs(s["peak_steering_wheel_deg"]), abs(s["peak_beta_w_deg"]), 0])
            print(f"U {u:g} W {w:g}: |Y| {rows[-1][2]:.2f} m, |r| {rows[-1][3]:.2f} deg/s, |A| {rows[-1][4]:.1f} deg")
    if a.replot:
        rows = np.loadtxt(out, delimiter=",", comments="#", skiprows=2)
        U, W = np.unique(rows[:, 0]), np.unique(rows[:, 1])
    rows = np.array(rows)
    os.makedirs(a.output_dir, exist_ok=True)
    with open(out if not a.replot else os.devnull, "w") as f:
        f.write(f"# {a.aero} model of {a.case}, {a.end_time:g} s runs (scripts/strip_speed_maps.py); "
                "status 1: refused (yaw angle beyond the table)\n")
        f.write("vehicle_speed,crosswind_speed,peak_deviation_m,peak_yaw_rate_deg_s,steering_amplitude_deg,"
                "peak_beta_w_deg,status\n")
        for r in rows:
            f.write(",".join(f"{v:.6g}" for v in r) + "\n")
    print(f"wrote {out}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("strip_speed_maps.py: matplotlib not found, no figure")
        return 0
    cal = [float(v) for v in a.calibrated.split(",")]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for ax, (col, label) in zip(axes, [(2, "peak lateral deviation |Y| (m)"), (3, "peak yaw rate (deg/s)"),
                                       (4, "steering-wheel amplitude max |A| (deg)")]):
        z = rows[:, col].reshape(len(U), len(W)).T
        beta = rows[:, 5].reshape(len(U), len(W)).T
        im = ax.pcolormesh(U, W, z, shading="nearest", cmap="viridis")
        fig.colorbar(im, ax=ax)
        uu, ww = np.meshgrid(U, W)
        beyond = beta > a.sweep_limit_deg
        ax.plot(uu[beyond], ww[beyond], "wx", ms=6, label=f"|beta_w| > {a.sweep_limit_deg:g} deg")
        ax.plot(*cal, "r*", ms=12, label="calibration (LES)")
        ax.set_xlabel("vehicle speed U (m/s)")
        ax.set_ylabel("crosswind speed V_cw,max (m/s)")
        ax.set_title(label, fontsize=10)
    axes[0].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"{a.aero} model, {a.end_time:g} s runs; x: |beta_w| at the CG > {a.sweep_limit_deg:g} deg "
                 "(beyond the sweep, extrapolated); blank: refused", fontsize=10)
    fig.tight_layout()
    png = os.path.join(a.output_dir, f"speed_map_{stem}.png")
    fig.savefig(png, dpi=110)
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
