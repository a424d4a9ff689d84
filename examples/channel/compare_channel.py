#!/usr/bin/env python3
"""Turbulent plane channels: the plane-averaged profiles of vehaero-flow runs against the DNS.

    /usr/bin/python3 compare_channel.py LABEL=DIR/profiles.csv [LABEL=DIR/profiles.csv ...]
                     --nu NU [--half-height 1] [--reference mkm180 | lm2000] [--plot out.png]

Each profiles.csv is the [output.statistics] profiles file of a channel run with walls at the
smallest and largest y (columns coordinate, u, v, w, uu, vv, ww, uv, ...; its notes give the mean
driving acceleration over the averaging window). The two halves are folded onto the distance y
from the nearer wall (the profile's values averaged at equal y; uv changes sign with the wall).

Friction velocity, two ways:
  - from the force: in a channel at a constant bulk velocity the mean driving force per unit mass
    balances the wall stress, a h = tau_w / rho, so u_tau = sqrt(a h) (for a wall-modelled run,
    this is the modelled wall stress); with no-slip walls the force does not act on the wall nodes,
    whose dual cells are y1 / 2 thick (y1 the first node's distance), so a (h - y1 / 2) there;
  - from the wall gradient (wall-resolved runs only): nu du/dy at the wall, from the parabola
    through the wall (u = 0) and the first two nodes, averaged over both walls.
Re_tau = u_tau h / nu (from the force). Profiles in wall units use u_tau from the force.

--reference mkm180 (Moser, Kim & Mansour 1999, Re_tau 178; tests/data/reference/mkm1999_chan180_*):
  the errors of u+ against the DNS interpolated (linearly in y/h) at the run's nodes: largest and
  rms |u+ - u+_DNS| over y+ in [5, Re_tau] and the centreline u+; the peak of u_rms+ and its y+,
  and the centreline values of v_rms+, w_rms+ and the peak of -uv+, against the DNS's.
--reference lm2000 (Lee & Moser 2015, Re_tau 1995; tests/data/reference/lm2015_chan2000_means_sampled.csv):
  u_tau against the DNS's, u_tau_DNS = Re_tau_DNS nu / h (1 for the cases here, set up with the
  DNS's bulk velocity and nu = 1 / Re_tau_DNS), and u+ at the first
  nodes off the wall against the log law u+ = ln(y+) / 0.41 + 5.2 and the DNS (y+ of the DNS
  profile from the DNS u_tau).
With energy.csv beside profiles.csv (the [output.statistics] energy file) and no-slip walls, also the mean
kinetic-energy budget of the averaging window: the force's work a U_b, the resolved molecular and
subgrid dissipation (least-squares gradients), and the rest: the scheme's own dissipation plus the
error of those gradients at the steep wall profile (the rest is 11 % of the input with and without
the upwind share on the Re_tau 180 mesh, so there it is mostly the gradients' error).
Exits 1 when a profile has NaN/Inf.
"""
import argparse
import math
import os
import sys

import numpy as np

KAPPA, B = 0.41, 5.2


def read_profiles(path):
    notes, lines = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                notes.append(line)
            elif line.strip():
                lines.append(line)
    header = lines[0].strip().split(",")
    data = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    accel = float("nan")
    for n in notes:
        if "mean driving acceleration" in n:
            accel = float(n.split("(")[1].split(",")[0])
    return {name: data[:, k] for k, name in enumerate(header)}, accel


def read_reference(path):
    rows, meta = [], {}
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                if "U_b_plus" in line:
                    for part in line.lstrip("# ").split(","):
                        k, v = part.split("=")
                        meta[k.strip()] = float(v)
                continue
            if line.strip():
                rows.append(line.strip().split(","))
    header = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return {name: data[:, k] for k, name in enumerate(header)}, meta


def fold(p, h):
    """Distance from the nearer wall and the half-averaged profiles (wall node included)."""
    y = p["coordinate"]
    lo, hi = y.min(), y.max()
    n = len(y)
    order = np.argsort(y)
    out = {}
    half = (n + 1) // 2
    for name in ("u", "uu", "vv", "ww", "uv", "nu_sgs"):
        v = p[name][order]
        sign = -1.0 if name == "uv" else 1.0
        out[name] = 0.5 * (v[:half] + sign * v[::-1][:half])
    out["y"] = 0.5 * ((y[order] - lo)[:half] + (hi - y[order][::-1])[:half])
    out["walls"] = (lo, hi)
    # the near-wall values of the two walls separately, for the wall gradient
    out["lower"] = (y[order][:3] - lo, p["u"][order][:3])
    out["upper"] = ((hi - y[order][::-1])[:3], p["u"][order][::-1][:3])
    return out


def energy_budget(profiles_path, prof):
    """Mean kinetic-energy budget of the averaging window from energy.csv beside profiles.csv:
    the driving force's work a U_b per unit mass (a . <u>), dE/dt, the resolved molecular dissipation
    2 nu <S:S> and the subgrid one 2 <nu_SGS S:S> (least-squares gradients); what they leave is the
    scheme's own dissipation (its upwind share) and the gradients' error."""
    path = os.path.join(os.path.dirname(profiles_path), "energy.csv")
    if not os.path.exists(path):
        return None
    start = None
    with open(profiles_path) as f:
        for line in f:
            if line.startswith("#") and "samples (every" in line:
                start = float(line.split("from t = ")[1].split()[0])
    with open(path) as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    header = lines[0].strip().split(",")
    e = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    col = {n: k for k, n in enumerate(header)}
    w = e[:, col["time"]] >= (start if start is not None else 0.0)
    if w.sum() < 3:
        return None
    e = e[w]
    t = e[:, col["time"]]
    T = t[-1] - t[0]
    mean = lambda name: np.trapz(e[:, col[name]], t) / T
    P = np.trapz(e[:, col["body_acceleration_x"]] * e[:, col["mean_u"]], t) / T
    dEdt = (e[-1, col["kinetic_energy"]] - e[0, col["kinetic_energy"]]) / T
    return P, dEdt, mean("dissipation"), mean("subgrid_dissipation")


def wall_gradient(y, u):
    # parabola u = a y + b y^2 through (0, 0), (y1, u1), (y2, u2): du/dy(0) = a
    y1, y2, u1, u2 = y[1], y[2], u[1], u[2]
    return (u1 * y2 * y2 - u2 * y1 * y1) / (y1 * y2 * (y2 - y1))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    refdir = os.path.join(here, "..", "..", "tests", "data", "reference")
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="LABEL=path/to/profiles.csv")
    p.add_argument("--nu", type=float, required=True)
    p.add_argument("--half-height", type=float, default=1.0)
    p.add_argument("--reference", choices=["mkm180", "lm2000"], default="mkm180")
    p.add_argument("--plot", default="")
    a = p.parse_args()
    h, nu = a.half_height, a.nu

    if a.reference == "mkm180":
        means, _ = read_reference(os.path.join(refdir, "mkm1999_chan180_means.csv"))
        stress, _ = read_reference(os.path.join(refdir, "mkm1999_chan180_reystress.csv"))
        ref_re = means["y_plus"][-1] / means["y_over_delta"][-1]
        ref = {"eta": means["y_over_delta"], "u": means["U_plus"], "urms": np.sqrt(stress["R_uu"]),
               "vrms": np.sqrt(stress["R_vv"]), "wrms": np.sqrt(stress["R_ww"]), "uv": -stress["R_uv"]}
        print(f"reference: Moser, Kim & Mansour (1999), Re_tau = {ref_re:.2f}: centreline u+ = {ref['u'][-1]:.3f}, "
              f"peak u_rms+ = {ref['urms'].max():.3f} at y+ = {means['y_plus'][np.argmax(ref['urms'])]:.1f}")
    else:
        lm, meta = read_reference(os.path.join(refdir, "lm2015_chan2000_means_sampled.csv"))
        ref_re = meta["Re_tau"]
        ref = {"eta": lm["y_over_delta"], "u": lm["U_plus"], "ub": meta["U_b_plus"]}
        print(f"reference: Lee & Moser (2015), Re_tau = {ref_re:.3f}, U_b+ = {ref['ub']:.4f}; "
              f"log law kappa = {KAPPA}, B = {B}")
    ref_utau = ref_re * nu / h  # the DNS's u_tau for this nu and h

    bad = False
    runs = []
    for spec in a.runs:
        label, path = spec.split("=", 1)
        prof, accel = read_profiles(path)
        if not all(np.all(np.isfinite(v)) for v in prof.values()) or not math.isfinite(accel):
            print(f"{label}: NaN/Inf in {path}")
            bad = True
            continue
        f = fold(prof, h)
        # The force acts on the nodes whose velocity is free: with no-slip walls not on the wall
        # nodes, whose dual cells are y1 / 2 thick, so a (h - y1 / 2) = tau_w / rho; on wall-modelled
        # walls every node is free and a h = tau_w / rho.
        free_h = h if a.reference == "lm2000" else h - 0.5 * f["y"][1]
        ut = math.sqrt(max(accel, 0.0) * free_h)
        grad = 0.5 * (wall_gradient(*f["lower"]) + wall_gradient(*f["upper"]))
        ut_wall = math.sqrt(max(nu * grad, 0.0))
        yp = f["y"] * ut / nu
        up = f["u"] / ut
        runs.append((label, f, ut, yp, up))
        print(f"\n{label} ({path}):")
        print(f"  mean force {accel:.6g} m/s^2 -> u_tau = {ut:.4f} ({100 * (ut / ref_utau - 1):+.1f} % of the "
              f"DNS's {ref_utau:.4f}), Re_tau = {ut * h / nu:.1f}; bulk velocity U_b+ = "
              f"{np.trapz(f['u'], f['y']) / f['y'][-1] / ut:.3f}")
        # (not for wall-modelled walls: their nodes slip, and the modelled stress's work on them is
        # a sink the budget does not list)
        budget = energy_budget(path, prof) if a.reference == "mkm180" else None
        if budget:
            P, dEdt, eps, sgs = budget
            rest = P - dEdt - eps - sgs
            print(f"  energy over the window (per unit mass, m^2/s^3): input a U_b = {P:.4g}, dE/dt = {dEdt:.3g}, "
                  f"2 nu <S:S> = {eps:.4g} ({100 * eps / P:.0f} %), 2 <nu_SGS S:S> = {sgs:.4g} ({100 * sgs / P:.0f} %), "
                  f"rest (the scheme's dissipation and the gradients' error) = {rest:.4g} ({100 * rest / P:.0f} %)")
        if a.reference == "mkm180":
            print(f"  u_tau from the wall gradient nu du/dy = {ut_wall:.4f} (first node at y+ = {yp[1]:.2f})")
            eta = f["y"] / h
            uref = np.interp(eta, ref["eta"], ref["u"])
            sel = (yp >= 5) & (yp <= ut * h / nu + 1e-9)
            d = up - uref
            print(f"  u+ - u+_DNS over y+ in [5, Re_tau]: largest {np.max(np.abs(d[sel])):.3f}, rms "
                  f"{math.sqrt(np.mean(d[sel] ** 2)):.3f}; centreline u+ {up[-1]:.3f} (DNS {ref['u'][-1]:.3f}, "
                  f"{100 * (up[-1] / ref['u'][-1] - 1):+.1f} %)")
            urms = np.sqrt(np.maximum(f["uu"], 0)) / ut
            vrms = np.sqrt(np.maximum(f["vv"], 0)) / ut
            wrms = np.sqrt(np.maximum(f["ww"], 0)) / ut
            k = int(np.argmax(urms))
            kr = int(np.argmax(ref["urms"]))
            print(f"  peak u_rms+ {urms[k]:.3f} at y+ = {yp[k]:.1f} (DNS {ref['urms'][kr]:.3f} at y+ = "
                  f"{ref['eta'][kr] * ref_re:.1f}, {100 * (urms[k] / ref['urms'][kr] - 1):+.1f} %); peak v_rms+ "
                  f"{vrms.max():.3f} (DNS {ref['vrms'].max():.3f}); peak w_rms+ {wrms.max():.3f} (DNS "
                  f"{ref['wrms'].max():.3f}); peak -uv+ {np.max(-f['uv']) / ut ** 2:.3f} (DNS {ref['uv'].max():.3f})")
        else:
            print("  first nodes off the wall: y+ (from the run's u_tau), u+, log law, DNS (at the same y/h):")
            for j in range(1, min(5, len(yp))):
                log = math.log(yp[j]) / KAPPA + B
                dns = np.interp(f["y"][j] / h, ref["eta"], ref["u"])
                print(f"    y/h = {f['y'][j]:.4f}  y+ = {yp[j]:7.1f}  u+ = {up[j]:6.3f}  log law {log:6.3f} "
                      f"({up[j] - log:+.3f})  DNS {dns:6.3f} ({up[j] - dns:+.3f})")
            dns_c = ref["u"][-1]
            print(f"  centreline u+ {up[-1]:.3f} (DNS {dns_c:.3f}); U_b / u_tau_DNS = "
                  f"{np.trapz(f['u'], f['y']) / f['y'][-1] / ref_utau:.4f} (DNS {ref['ub']:.4f})")

    if a.plot and runs:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        ncol = 2 if a.reference == "mkm180" else 1
        fig, axes = plt.subplots(1, ncol, figsize=(6 * ncol, 4.5), squeeze=False)
        ax = axes[0][0]
        yr = ref["eta"] * ref_re
        pos = yr > 0
        ax.semilogx(yr[pos], ref["u"][pos], "k-" if ncol == 2 else "ks-", lw=2, ms=4, label="DNS")
        ys = np.logspace(0, math.log10(ref_re), 50)
        ax.semilogx(ys, np.log(ys) / KAPPA + B, "k:", lw=1, label="log law (0.41, 5.2)")
        for label, f, ut, yp, up in runs:
            ax.semilogx(yp[1:], up[1:], "o-", ms=3, label=label)
        ax.set_xlabel("y+")
        ax.set_ylabel("u+")
        ax.legend(fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        if ncol == 2:
            ax = axes[0][1]
            for key, style in (("urms", "-"), ("vrms", "--"), ("wrms", "-."), ("uv", ":")):
                ax.plot(yr, ref[key], "k" + style, lw=2, label=f"DNS {key}")
            for i, (label, f, ut, yp, up) in enumerate(runs):
                c = f"C{i}"
                ax.plot(yp, np.sqrt(np.maximum(f["uu"], 0)) / ut, c + "-", label=f"{label} urms")
                ax.plot(yp, np.sqrt(np.maximum(f["vv"], 0)) / ut, c + "--")
                ax.plot(yp, np.sqrt(np.maximum(f["ww"], 0)) / ut, c + "-.")
                ax.plot(yp, -f["uv"] / ut ** 2, c + ":")
            ax.set_xlabel("y+")
            ax.set_ylabel("rms+ (u -, v --, w -.), -uv+ (:)")
            ax.set_xlim(0, max([ref_re] + [r[3][-1] for r in runs]))
            ax.legend(fontsize=7)
            ax.grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=110)
        print(f"\nfigure: {a.plot}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
