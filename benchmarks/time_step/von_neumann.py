#!/usr/bin/env python3
"""Von Neumann stability of the momentum update of vehaero's SMAC step: Adams-Bashforth 2 in time,
convection central + a share beta of first-order upwind, diffusion by the two-point Laplacian.

On a uniform periodic lattice of spacing h, a Fourier mode exp(i k x) with theta = k h and the nodal
Courant number C = dt sum_j |mdot_ij| / (2 rho V_i) (the number the solver's Courant control holds;
C = |u| dt / h in 1-D, sum_d |u_d| dt / h in 3-D) has the semi-discrete eigenvalue times dt
    z = -C (i sin(theta) + beta (1 - cos(theta))) - 2 D (1 - cos(theta)),   D = nu dt / h^2,
(in 3-D the worst mode has the same theta in every direction and gives the same z with the summed
C). AB2, u^{n+1} = u^n + dt (3/2 f^n - 1/2 f^{n-1}), amplifies it by the roots g of
    g^2 - (1 + 3/2 z) g + 1/2 z = 0.
The pressure projection removes the divergent part of the update and cannot amplify (it is an
orthogonal projection in the discrete energy norm), so the momentum update's limit is the step's.

    python3 benchmarks/time_step/von_neumann.py               # the table of limits
    python3 benchmarks/time_step/von_neumann.py --self-test   # checks against known limits
"""
import argparse
import sys

import numpy as np

THETA = np.linspace(1e-6, np.pi, 20001)


def amplification(courant, beta, diffusion=0.0, theta=THETA):
    """Largest |g| over the modes theta."""
    z = -courant * (1j * np.sin(theta) + beta * (1 - np.cos(theta))) - 2 * diffusion * (1 - np.cos(theta))
    b = 1 + 1.5 * z
    d = np.sqrt(b * b - 2 * z)
    return float(np.max(np.maximum(np.abs((b + d) / 2), np.abs((b - d) / 2))))


def courant_limit(beta, diffusion=0.0, hi=4.0, tol=1e-6):
    """Largest C with max |g| <= 1 (bisection; the stable set is an interval [0, C_max])."""
    if amplification(hi, beta, diffusion) <= 1 + 1e-12:
        return hi
    lo = 0.0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if amplification(mid, beta, diffusion) <= 1 + 1e-12:
            lo = mid
        else:
            hi = mid
    return lo


def courant_limit_cell_reynolds(beta, cell_reynolds, hi=4.0, tol=1e-6):
    """Largest C when the diffusion number follows the time step: D = C / Re_h, Re_h = |u| h / nu."""
    lo = 0.0
    if amplification(hi, beta, hi / cell_reynolds) <= 1 + 1e-12:
        return hi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if amplification(mid, beta, mid / cell_reynolds) <= 1 + 1e-12:
            lo = mid
        else:
            hi = mid
    return lo


def growth_per_step(courant, beta, diffusion=0.0):
    return amplification(courant, beta, diffusion) - 1


def self_test():
    failures = []

    def check(what, ok):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    # Pure diffusion: AB2 is stable on the real axis down to z = -1, the worst mode (theta = pi)
    # has z = -4 D: D_max = 1/4.
    check("pure diffusion: stable at D = 0.2499", amplification(0, 0, 0.2499) <= 1 + 1e-12)
    check("pure diffusion: unstable at D = 0.2501", amplification(0, 0, 0.2501) > 1 + 1e-12)
    # Central convection alone: AB2 amplifies every imaginary z != 0 (|g|^2 = 1 + y^4/2 + ...).
    check("central only: unstable at C = 0.01", growth_per_step(0.01, 0.0) > 0)
    # Small beta: |g|^2 = 1 - 2 C beta (1 - cos) + C^4 sin^4 / 2 + ..., so C_max^3 = 4 beta min
    # (1 - cos)/sin^4 = 27 beta / 8 (at cos theta = 1/3): C_max -> 1.5 beta^(1/3).
    for beta in (1e-5, 1e-4):
        c = courant_limit(beta)
        check(f"beta = {beta:g}: C_max {c:.5f} within 2 % of 1.5 beta^(1/3) = {1.5 * beta ** (1 / 3):.5f}",
              abs(c / (1.5 * beta ** (1 / 3)) - 1) < 0.02)
    # Full first-order upwind (beta = 1): z = -C (1 - exp(-i theta)) reaches -2 C at theta = pi and
    # AB2's real-axis limit z = -1 gives C = 1/2.
    check("full upwind: C_max = 0.5", abs(courant_limit(1.0) - 0.5) < 1e-4)
    # Diffusion only helps convection's limit.
    check("diffusion raises the limit", courant_limit(0.05, 0.05) > courant_limit(0.05))
    return 1 if failures else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    if a.self_test:
        return self_test()
    print("Courant limit of AB2 + central + beta upwind (uniform lattice, no diffusion):")
    print(f"{'beta':>6} {'C_max':>8} {'1.5 beta^(1/3)':>15}")
    for beta in (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0):
        print(f"{beta:>6g} {courant_limit(beta):>8.4f} {1.5 * beta ** (1 / 3):>15.4f}")
    print("\nbeta = 0.05: growth of the worst mode per step, and the steps to grow by 10^3:")
    print(f"{'C':>5} {'max|g| - 1':>11} {'steps x1e3':>11}")
    for c in (0.4, 0.5, 0.55, 0.6, 0.7, 0.8, 0.9, 1.0):
        gr = growth_per_step(c, 0.05)
        steps = f"{np.log(1e3) / np.log1p(gr):.0f}" if gr > 1e-12 else "stable"
        print(f"{c:>5.2f} {gr:>11.2e} {steps:>11}")
    print("\nWith diffusion: the cell Reynolds number Re_h = |u| h / nu (nu incl. nu_SGS) sets D = C / Re_h:")
    print(f"{'Re_h':>8} {'C_max beta=0.05':>16} {'C_max beta=0':>13}")
    for re in (2, 5, 10, 20, 50, 100, 1000, 1e6):
        print(f"{re:>8g} {courant_limit_cell_reynolds(0.05, re):>16.4f} {courant_limit_cell_reynolds(0.0, re):>13.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
