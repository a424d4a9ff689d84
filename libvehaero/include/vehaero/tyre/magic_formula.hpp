#pragma once
// Steady-state Magic Formula tyre, PAC2002 / MF 5.2 (Pacejka, Tire and Vehicle Dynamics, 2nd ed.
// 2006 / 3rd ed. 2012, Section 4.3.2, Eqs. 4.E1-4.E78, with the MF 5.2 forms of the ADAMS PAC2002
// property file): pure and combined slip Fx, Fy and self-aligning torque Mz, load, camber and
// inflation-pressure dependence, and the scaling factors L*. The equation labels in
// magic_formula.cpp follow the numbering of Section 4.3.2 (3rd ed.) as far as we could check it;
// the formula written beside each label is the one implemented. Differences from the book's MF 6
// extensions: no turn slip (zeta_i = 1), no speed-dependent friction (LMUV), alpha and gamma used
// directly (PAC2002) instead of alpha* = tan(alpha), gamma* = sin(gamma). Project Chrono's
// ChPac02Tire, which reads the same files, differs from the book in a few places (mu_y with
// (1 + PDY3 gamma^2), Kya scaled by LMUY instead of LKY, sgn(kappa) in alpha_t,eq, 0.1 N added to
// C*D); we follow the book, so results match Chrono's only where those terms vanish.
//
// COMBINED-SLIP ALIGNING TORQUE: one place where the code does NOT follow the book
//   The pneumatic trail and the residual torque of combined slip are evaluated at the equivalent
//   slip angles in the arctan form of Besselink, Schmeitz & Pacejka (2010), which MFeval and TNO's
//   MF-Tyre solver use for PAC2002 / MF 5.2:
//       alpha_t,eq = atan(sqrt(tan^2(alpha_t) + (Kxk/Kya)^2 kappa^2)) sgn(alpha_t),
//       alpha_r,eq = atan(sqrt(tan^2(alpha_r) + (Kxk/Kya)^2 kappa^2)) sgn(alpha_r),
//   not the book's square-root form 4.E77-4.E78, alpha_eq = sqrt(alpha^2 + (Kxk/Kya)^2 kappa^2)
//   sgn(alpha). Why: property files are fitted with TNO's solver, so its form is the one that
//   reproduces the measured Mz; and the arctan form keeps |alpha_eq| < pi/2 however large the slip.
//   The two agree at small slip (tan a ~ a, atan x ~ x) and differ at large combined slip: on the
//   truck tyre (examples/tyres) by up to 5.8 % of the pure-slip peak |Mz| at the same load (5.5 % at
//   FNOMIN) over |alpha| <= 0.31 rad, |kappa| <= 0.33 (tests/tyre_reference, which checks the code
//   against an implementation written apart from it: Fx, Fy in pure and combined slip and this Mz
//   to 1e-14 of Fz and Fz R0; docs/validation.md).
//
// SIGN CONVENTION OF THIS API (the vehicle code relies on it)
//   Axes: ISO 8855 vehicle/wheel axes, x forward (wheel heading), y left, z up.
//   slip_angle alpha: alpha = -atan(v_y / |v_x|), v_y the lateral velocity of the wheel centre in
//     wheel axes. POSITIVE alpha gives POSITIVE Fy (towards +y, left) in the linear range:
//     Fy ~ cornering_stiffness(Fz) * alpha, cornering_stiffness > 0.
//   Mz: moment about +z (up). For positive alpha in the linear range Mz < 0: the aligning torque
//     turns the wheel towards its velocity, Mz = -t Fy + Mzr with pneumatic trail t > 0.
//   slip_ratio kappa: kappa = (Omega R_e - v_x) / |v_x|; positive (driving) gives Fx > 0 (forward).
//   camber gamma: inclination angle of the wheel plane, right-hand rotation about +x: positive
//     when the top of the wheel leans to the right (-y). Camber thrust is towards the lean.
//
// FILE CONVENTION AND ITS MAPPING
//   PAC2002 property files are written in the TYDEX W-axis / ISO system: the same axes as ours
//   (x forward, y left, z up), but the slip angle alpha_W = atan(v_y / |v_x|), so that a positive
//   alpha_W gives a NEGATIVE Fy: PKY1 < 0 (Kya < 0) and PDY1 > 0 (from_tir checks both signs).
//   This class evaluates the PAC2002 equations in the file's convention with
//       alpha_W = -m * alpha,   gamma_W = m * gamma,   kappa_W = kappa,
//   and returns (Fx, m * Fy_W, m * Mz_W); m = +1 when the tyre is mounted on the side it was
//   measured on (TYRESIDE), m = -1 when mounted on the other side (see below). Fx and kappa
//   need no mapping; Mz_W is about the same +z axis as ours.
//
// TYRESIDE (mirroring)
//   A property file describes a tyre measured on one side (TYRESIDE = 'LEFT' or 'RIGHT'; absent
//   means LEFT, the ADAMS default; 'SYMMETRIC' is taken as LEFT). Its asymmetric terms (ply-steer
//   and conicity shifts PHY1, PVY1, QHZ1, RVY1, QDZ6, ...) belong to that side. A tyre of the same
//   construction mounted on the other side is the mirror image in the x-z plane: y, alpha, gamma,
//   Fy and Mz change sign, Fx does not. `mounted_on(side)` gives that tyre.
//
// USE_MODE (from the file): 1 Fx only; 2 Fy and Mz only; 3 Fx, Fy, Mz from pure slip (uncombined);
//   4 combined slip (4.E50-4.E78). 11..14 are 1..4 with relaxation-length transients in ADAMS;
//   this model is steady state, so 11..14 evaluate as 1..4 (a warning says so).
//
// Entries of the file that this steady-state model reads (SI after [UNITS] conversion): FNOMIN,
// UNLOADED_RADIUS, IP, IP_NOM, USE_MODE, TYRESIDE, FE_METHOD, PROPERTY_FILE_FORMAT, the scaling
// factors LFZO LCX LMUX LEX LKX LHX LVX LGAX LCY LMUY LEY LKY LHY LVY LGAY LTR LRES LGAZ LXAL
// LYKA LVYKA LS, and the coefficients P?X*, P?Y*, R?X*, R?Y*, Q?Z*, SSZ* listed in magic_formula.cpp.
// Known entries it does not use (relaxation PTX*/PTY*/LSGKP/LSGAL, overturning and rolling
// QSX*/QSY*/LMX/LVMX/LMY, vertical stiffness and effective rolling radius, gyroscopic
// QTZ1/MBELT/LGYR, LKG/LCZ/LIP, the validity ranges) stay available through parameters().
//
// REQUIRED entries (a missing one is a vehaero::Error naming file, section and line):
//   [MODEL] PROPERTY_FILE_FORMAT ('PAC2002' or 'MF_05'/'MF5.2' variants); [UNITS] LENGTH, FORCE,
//   ANGLE, MASS, TIME; [VERTICAL] FNOMIN; [DIMENSION] UNLOADED_RADIUS; the shape/peak/stiffness
//   coefficients without which a curve is undefined: PCX1 PDX1 PKX1, PCY1 PDY1 PKY1 PKY2,
//   QBZ1 QCZ1 QDZ1, and for combined slip RBX1 RCX1 RBY1 RCY1.
//   All other coefficients default to 0 and scaling factors to 1, as the MF standard specifies.
#include <string>

#include "vehaero/tyre/tir_file.hpp"

namespace vehaero::tyre {

/// Input of one steady-state evaluation (sign convention at the top of this header).
struct TyreInput {
  double Fz;          ///< vertical load, N (> 0 in contact; <= 0 gives zero forces)
  double slip_angle;  ///< alpha, rad
  double slip_ratio;  ///< kappa, -
  double camber;      ///< gamma, rad
  double Vx;          ///< forward speed of the wheel centre, m/s (see evaluate())
};

/// Forces at the contact point in wheel axes (x forward, y left, z up).
struct TyreForces {
  double Fx;  ///< N
  double Fy;  ///< N
  double Mz;  ///< N m
};

enum class TyreSide { left, right };

/// Coefficients of one pure-slip Magic Formula curve y = D sin(C atan(B x - E (B x - atan(B x)))) + SV,
/// x = slip + SH, in the FILE's (W-axis) convention, at one load and camber.
struct SlipCurve {
  double B = 0, C = 0, D = 0, E = 0;
  double SH = 0, SV = 0;
  double K = 0;  ///< slip stiffness B*C*D (Kxk or Kya)
};

class MagicFormulaTyre {
 public:
  /// Reads a PAC2002 (MF 5.2) .tir file. Throws vehaero::Error (file, section, line) on bad input,
  /// a missing required entry, an unsupported PROPERTY_FILE_FORMAT or USE_MODE.
  static MagicFormulaTyre from_tir(const std::string& path);
  /// Same, from an already parsed file.
  static MagicFormulaTyre from_parameters(TirFile file);

  /// Steady-state forces. Fz <= 0 (wheel off the ground) gives zero forces. Inputs are not clipped
  /// to the validity ranges of the file ([VERTICAL_FORCE_RANGE], [SLIP_ANGLE_RANGE], ...; see
  /// parameters()): the formulas are smooth beyond them, checking is the caller's choice. The PAC2002 steady
  /// state equations do not depend on speed; Vx must be finite and is otherwise not used (standstill
  /// and low-speed handling below low_speed_limit() belong to the caller). Non-finite input throws.
  TyreForces evaluate(const TyreInput& input) const;

  /// dFy/dalpha at alpha = 0, kappa = 0, gamma = 0 (N/rad, > 0 in our convention), exact
  /// derivative of evaluate(). Equals B*C*D = |Kya| when the file has no lateral shift SHy.
  double cornering_stiffness(double Fz) const;
  /// |Kya| = B*C*D of the lateral curve at camber 0 (4.E25), N/rad: the slope at alpha_y = 0.
  double lateral_slip_stiffness(double Fz) const;
  /// Kxk = B*C*D of the longitudinal curve at camber 0 (4.E15), N.
  double longitudinal_slip_stiffness(double Fz) const;

  /// Pure-slip curve coefficients of the tyre as measured (file convention), for inspection/tests.
  SlipCurve lateral_curve(double Fz, double camber_w = 0.0) const;
  SlipCurve longitudinal_curve(double Fz, double camber_w = 0.0) const;

  /// Fz0' = LFZO * FNOMIN, N.
  double nominal_load() const { return c_.Fz0p; }
  /// R0, m.
  double unloaded_radius() const { return c_.R0; }
  /// VXLOW of the file (m/s, 0 when absent).
  double low_speed_limit() const { return c_.VXLOW; }
  int use_mode() const { return use_mode_; }
  TyreSide measured_side() const { return measured_side_; }
  TyreSide mounted_side() const { return mirrored_ ? other(measured_side_) : measured_side_; }
  /// The same tyre mounted on `side` (mirrored when that is not the measured side).
  MagicFormulaTyre mounted_on(TyreSide side) const;

  /// Parsed values of the property file (SI).
  const TirFile& parameters() const { return file_; }

  /// All coefficients the model uses, SI, scaling factors applied where the equations apply them.
  struct Coefficients {
    double Fz0p = 0, R0 = 0, dpi = 0, VXLOW = 0;
    // scaling
    double LFZO = 1, LCX = 1, LMUX = 1, LEX = 1, LKX = 1, LHX = 1, LVX = 1, LGAX = 1, LCY = 1, LMUY = 1,
           LEY = 1, LKY = 1, LHY = 1, LVY = 1, LGAY = 1, LTR = 1, LRES = 1, LGAZ = 1, LXAL = 1, LYKA = 1,
           LVYKA = 1, LS = 1;
    // longitudinal
    double PCX1 = 0, PDX1 = 0, PDX2 = 0, PDX3 = 0, PEX1 = 0, PEX2 = 0, PEX3 = 0, PEX4 = 0, PKX1 = 0, PKX2 = 0,
           PKX3 = 0, PHX1 = 0, PHX2 = 0, PVX1 = 0, PVX2 = 0, PPX1 = 0, PPX2 = 0, PPX3 = 0, PPX4 = 0, RBX1 = 0,
           RBX2 = 0, RCX1 = 0, REX1 = 0, REX2 = 0, RHX1 = 0;
    // lateral
    double PCY1 = 0, PDY1 = 0, PDY2 = 0, PDY3 = 0, PEY1 = 0, PEY2 = 0, PEY3 = 0, PEY4 = 0, PKY1 = 0, PKY2 = 0,
           PKY3 = 0, PHY1 = 0, PHY2 = 0, PHY3 = 0, PVY1 = 0, PVY2 = 0, PVY3 = 0, PVY4 = 0, PPY1 = 0, PPY2 = 0,
           PPY3 = 0, PPY4 = 0, RBY1 = 0, RBY2 = 0, RBY3 = 0, RCY1 = 0, REY1 = 0, REY2 = 0, RHY1 = 0, RHY2 = 0,
           RVY1 = 0, RVY2 = 0, RVY3 = 0, RVY4 = 0, RVY5 = 0, RVY6 = 0;
    // aligning
    double QBZ1 = 0, QBZ2 = 0, QBZ3 = 0, QBZ4 = 0, QBZ5 = 0, QBZ9 = 0, QBZ10 = 0, QCZ1 = 0, QDZ1 = 0,
           QDZ2 = 0, QDZ3 = 0, QDZ4 = 0, QDZ6 = 0, QDZ7 = 0, QDZ8 = 0, QDZ9 = 0, QEZ1 = 0, QEZ2 = 0, QEZ3 = 0,
           QEZ4 = 0, QEZ5 = 0, QHZ1 = 0, QHZ2 = 0, QHZ3 = 0, QHZ4 = 0, QPZ1 = 0, QPZ2 = 0, SSZ1 = 0, SSZ2 = 0,
           SSZ3 = 0, SSZ4 = 0;
  };
  const Coefficients& coefficients() const { return c_; }

  /// Forces of the tyre as measured, in the file's W-axis convention (alpha_w = -alpha).
  TyreForces evaluate_file_convention(double Fz, double alpha_w, double kappa, double gamma_w) const;

 private:
  MagicFormulaTyre() = default;
  static TyreSide other(TyreSide s) { return s == TyreSide::left ? TyreSide::right : TyreSide::left; }

  TirFile file_;
  Coefficients c_;
  int use_mode_ = 4;
  TyreSide measured_side_ = TyreSide::left;
  bool mirrored_ = false;
};

}  // namespace vehaero::tyre
