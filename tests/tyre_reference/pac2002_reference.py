#!/usr/bin/env python3
"""An implementation of the PAC2002 (MF 5.2) steady-state Magic Formula written apart from
libvehaero's MagicFormulaTyre, from the published equations (Pacejka, Tire and Vehicle Dynamics,
Section 4.3.2; the MF 5.2 forms as in MFeval's solver), to check the library against.

    pac2002_reference.py TYRE.tir OUT.csv

Writes, for a grid of loads, slip angles, slip ratios and cambers (all in the file's TYDEX W-axis
convention, SI), the forces Fx, Fy and the aligning torque Mz with the equivalent slip angles in
both forms: Mz_atan (alpha_eq = atan(sqrt(tan^2 alpha + (Kxk/Kya)^2 kappa^2)) sgn(alpha), Besselink,
Schmeitz & Pacejka 2010, MFeval and TNO's solver) and Mz_sqrt (alpha_eq = sqrt(alpha^2 +
(Kxk/Kya)^2 kappa^2) sgn(alpha), the book's 4.E77-4.E78).
Only SI property files are read ([UNITS] meter, newton, radian); all scaling factors are honoured.
"""
import re
import sys

import numpy as np


def read_tir(path):
    """{SECTION: {KEY: float or str}} of a .tir file."""
    sections, current = {}, None
    with open(path, encoding="latin-1") as f:
        for line in f:
            line = line.split("$", 1)[0].strip()
            if not line or line.startswith("!"):
                continue
            m = re.match(r"^\[(\w+)\]", line)
            if m:
                current = sections.setdefault(m.group(1).upper(), {})
                continue
            if "=" in line and current is not None:
                key, value = (s.strip() for s in line.split("=", 1))
                value = value.strip("'\"").strip()
                try:
                    current[key.upper()] = float(value)
                except ValueError:
                    current[key.upper()] = value
    return sections


class Pac2002:
    def __init__(self, tir):
        units = tir["UNITS"]
        for key, si in (("LENGTH", "meter"), ("FORCE", "newton"), ("ANGLE", "radian")):
            if str(units.get(key, si)).lower() != si:
                sys.exit(f"pac2002_reference.py: only SI files are read ([UNITS] {key} = {units[key]})")
        p = {}
        for section in ("LONGITUDINAL_COEFFICIENTS", "LATERAL_COEFFICIENTS", "ALIGNING_COEFFICIENTS"):
            p.update({k: v for k, v in tir.get(section, {}).items() if isinstance(v, float)})
        self.p = p
        self.s = {k: v for k, v in tir.get("SCALING_COEFFICIENTS", {}).items() if isinstance(v, float)}
        self.Fz0 = tir["VERTICAL"]["FNOMIN"] * self.L("LFZO")
        self.R0 = tir["DIMENSION"]["UNLOADED_RADIUS"]
        cond = tir.get("TIRE_CONDITIONS", {})
        self.dpi = (cond["IP"] - cond["IP_NOM"]) / cond["IP_NOM"] if "IP" in cond and "IP_NOM" in cond else 0.0

    def q(self, name):  # a coefficient; absent ones are 0 (the MF standard)
        return self.p.get(name, 0.0)

    def L(self, name):  # a scaling factor; absent ones are 1
        return self.s.get(name, 1.0)

    @staticmethod
    def magic(B, C, D, E, x):
        return D * np.sin(C * np.arctan(B * x - E * (B * x - np.arctan(B * x))))

    @staticmethod
    def weight(B, C, E, x):  # the cosine weighting functions of combined slip
        return np.cos(C * np.arctan(B * x - E * (B * x - np.arctan(B * x))))

    def forces(self, Fz, alpha, kappa, gamma):
        q, L, dpi, Fz0, R0 = self.q, self.L, self.dpi, self.Fz0, self.R0
        dfz = (Fz - Fz0) / Fz0

        # Longitudinal, pure slip.
        gx = gamma * L("LGAX")
        SHx = (q("PHX1") + q("PHX2") * dfz) * L("LHX")
        kx = kappa + SHx
        Cx = q("PCX1") * L("LCX")
        mux = (q("PDX1") + q("PDX2") * dfz) * (1 + q("PPX3") * dpi + q("PPX4") * dpi**2) * (1 - q("PDX3") * gx**2) * L("LMUX")
        Dx = mux * Fz
        Ex = np.minimum((q("PEX1") + q("PEX2") * dfz + q("PEX3") * dfz**2) * (1 - q("PEX4") * np.sign(kx)) * L("LEX"), 1.0)
        Kxk = Fz * (q("PKX1") + q("PKX2") * dfz) * np.exp(q("PKX3") * dfz) * (1 + q("PPX1") * dpi + q("PPX2") * dpi**2) * L("LKX")
        Bx = Kxk / (Cx * Dx)
        SVx = Fz * (q("PVX1") + q("PVX2") * dfz) * L("LVX") * L("LMUX")
        Fx0 = self.magic(Bx, Cx, Dx, Ex, kx) + SVx

        # Lateral, pure slip.
        gy = gamma * L("LGAY")
        SHy = (q("PHY1") + q("PHY2") * dfz) * L("LHY") + q("PHY3") * gy
        SVy = Fz * ((q("PVY1") + q("PVY2") * dfz) * L("LVY") + (q("PVY3") + q("PVY4") * dfz) * gy) * L("LMUY")
        ay = alpha + SHy
        Cy = q("PCY1") * L("LCY")
        muy = (q("PDY1") + q("PDY2") * dfz) * (1 + q("PPY3") * dpi + q("PPY4") * dpi**2) * (1 - q("PDY3") * gy**2) * L("LMUY")
        Dy = muy * Fz
        Ey = np.minimum((q("PEY1") + q("PEY2") * dfz) * (1 - (q("PEY3") + q("PEY4") * gy) * np.sign(ay)) * L("LEY"), 1.0)
        Kya = (q("PKY1") * Fz0 * (1 + q("PPY1") * dpi)
               * np.sin(2 * np.arctan(Fz / (q("PKY2") * Fz0 * (1 + q("PPY2") * dpi))))
               * (1 - q("PKY3") * np.abs(gy)) * L("LKY"))
        By = Kya / (Cy * Dy)
        Fy0 = self.magic(By, Cy, Dy, Ey, ay) + SVy

        # Combined slip: Fx weighted by alpha, Fy by kappa plus the kappa-induced side force.
        Bxa = q("RBX1") * np.cos(np.arctan(q("RBX2") * kappa)) * L("LXAL")
        Cxa, Exa, SHxa = q("RCX1"), np.minimum(q("REX1") + q("REX2") * dfz, 1.0), q("RHX1")
        Fx = Fx0 * self.weight(Bxa, Cxa, Exa, alpha + SHxa) / self.weight(Bxa, Cxa, Exa, SHxa)
        Byk = q("RBY1") * np.cos(np.arctan(q("RBY2") * (alpha - q("RBY3")))) * L("LYKA")
        Cyk, Eyk, SHyk = q("RCY1"), np.minimum(q("REY1") + q("REY2") * dfz, 1.0), q("RHY1") + q("RHY2") * dfz
        DVyk = muy * Fz * (q("RVY1") + q("RVY2") * dfz + q("RVY3") * gy) * np.cos(np.arctan(q("RVY4") * alpha))
        SVyk = DVyk * np.sin(q("RVY5") * np.arctan(q("RVY6") * kappa)) * L("LVYKA")
        Fy = Fy0 * self.weight(Byk, Cyk, Eyk, kappa + SHyk) / self.weight(Byk, Cyk, Eyk, SHyk) + SVyk

        # Aligning torque: pneumatic trail and residual torque at the equivalent slip angles.
        gz = gamma * L("LGAZ")
        SHt = q("QHZ1") + q("QHZ2") * dfz + (q("QHZ3") + q("QHZ4") * dfz) * gz
        at = alpha + SHt
        ar = alpha + SHy + SVy / Kya
        Bt = (q("QBZ1") + q("QBZ2") * dfz + q("QBZ3") * dfz**2) * (1 + q("QBZ4") * gz + q("QBZ5") * np.abs(gz)) * L("LKY") / L("LMUY")
        Ct = q("QCZ1")
        Dt = Fz * (q("QDZ1") + q("QDZ2") * dfz) * (1 - q("QPZ1") * dpi) * (1 + q("QDZ3") * gz + q("QDZ4") * gz**2) * (R0 / Fz0) * L("LTR")
        Et = np.minimum((q("QEZ1") + q("QEZ2") * dfz + q("QEZ3") * dfz**2)
                        * (1 + (q("QEZ4") + q("QEZ5") * gz) * (2 / np.pi) * np.arctan(Bt * Ct * at)), 1.0)
        Br = q("QBZ9") * L("LKY") / L("LMUY") + q("QBZ10") * By * Cy
        Dr = Fz * ((q("QDZ6") + q("QDZ7") * dfz) * L("LRES") + (q("QDZ8") + q("QDZ9") * dfz) * (1 + q("QPZ2") * dpi) * gz) * R0 * L("LMUY")
        s = R0 * (q("SSZ1") + q("SSZ2") * (Fy / Fz0) + (q("SSZ3") + q("SSZ4") * dfz) * gz) * L("LS")
        ratio2 = (Kxk / Kya) ** 2 * kappa**2

        def mz(at_eq, ar_eq):
            trail = Dt * np.cos(Ct * np.arctan(Bt * at_eq - Et * (Bt * at_eq - np.arctan(Bt * at_eq)))) * np.cos(alpha)
            residual = Dr * np.cos(np.arctan(Br * ar_eq)) * np.cos(alpha)
            return -trail * (Fy - SVyk) + residual + s * Fx

        # t and Mzr are even in their slip angle, so the sign of alpha_eq at alpha = 0 is immaterial.
        mz_atan = mz(np.arctan(np.sqrt(np.tan(at)**2 + ratio2)) * np.sign(at),
                     np.arctan(np.sqrt(np.tan(ar)**2 + ratio2)) * np.sign(ar))
        mz_sqrt = mz(np.sqrt(at**2 + ratio2) * np.sign(at), np.sqrt(ar**2 + ratio2) * np.sign(ar))
        return Fx0, Fy0, Fx, Fy, mz_atan, mz_sqrt


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    tyre = Pac2002(read_tir(sys.argv[1]))
    # Generic grid values (no exact zeros of the shifted slips), beyond the peaks on both sides.
    loads = tyre.Fz0 * np.array([0.37, 0.81, 1.0, 1.43])
    alphas = np.concatenate([np.linspace(-0.31, 0.29, 25), [0.0]])
    kappas = np.concatenate([np.linspace(-0.33, 0.27, 19), [0.0]])
    cambers = np.array([0.0, 0.035, -0.052])
    Fz, a, k, g = (x.ravel() for x in np.meshgrid(loads, alphas, kappas, cambers, indexing="ij"))
    cols = (Fz, a, k, g) + tyre.forces(Fz, a, k, g)
    with open(sys.argv[2], "w") as out:
        out.write("# pac2002_reference.py " + sys.argv[1] + " (W-axis convention, SI)\n")
        out.write("Fz,alpha_w,kappa,gamma_w,Fx0,Fy0,Fx,Fy,Mz_atan,Mz_sqrt\n")
        for row in zip(*cols):
            out.write(",".join(repr(float(v)) for v in row) + "\n")


if __name__ == "__main__":
    main()
