#!/usr/bin/env python3
"""Compares the plane-averaged profile of a periodic channel run with the Poiseuille profile.

    python3 compare_poiseuille.py channel_laminar/profiles.csv [--half-height 1] [--bound 1e-3]

The exact profile u = 1.5 U_b (1 - y^2 / h^2) for walls at y = -h and h, with U_b fitted to the
profile by least squares. Prints U_b, the largest |u - u_exact| / U_b and the mean driving
acceleration of the averaging window (from the file's notes; for Poiseuille flow it is
3 nu U_b / h^2); exits 1 when the difference exceeds the bound or is NaN.
"""
import argparse
import sys


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("profiles")
    p.add_argument("--half-height", type=float, default=1.0)
    p.add_argument("--bound", type=float, default=1e-3)
    a = p.parse_args()
    notes, rows = [], []
    with open(a.profiles) as f:
        for line in f:
            if line.startswith("#"):
                notes.append(line.strip())
            elif line.strip():
                rows.append(line.strip().split(","))
    header, data = rows[0], [[float(v) for v in r] for r in rows[1:]]
    y, u = header.index("coordinate"), header.index("u")
    # u = c (1 - y^2 / h^2) fitted by least squares; U_b = c / 1.5.
    shape = [1 - (r[y] / a.half_height) ** 2 for r in data]
    c = sum(s * r[u] for s, r in zip(shape, data)) / sum(s * s for s in shape)
    ub = c / 1.5
    err = max(abs(r[u] - c * s) for s, r in zip(shape, data)) / ub
    print(f"fitted bulk velocity {ub:.6f}; largest |u - 1.5 U_b (1 - y^2/h^2)| / U_b = {err:.2e}")
    for n in notes:
        if "driving acceleration" in n:
            print(n.lstrip("# "))
    return 0 if err <= a.bound and err == err else 1


if __name__ == "__main__":
    sys.exit(main())
