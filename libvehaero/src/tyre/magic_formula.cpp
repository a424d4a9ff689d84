#include "vehaero/tyre/magic_formula.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "vehaero/core/log.hpp"

namespace vehaero::tyre {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// sgn with sgn(0) = +1. Where PAC2002 writes sgn(x) the terms it multiplies either vanish at x = 0
/// (E factors: the curve is 0 there whatever E is) or are even in x (alpha_eq in t and Mzr), so the
/// value at 0 only avoids a spurious one-point jump.
double sgn(double x) {
  return x < 0.0 ? -1.0 : 1.0;
}

/// Curvature factors satisfy E <= 1 (the book marks E_x, E_y, E_t, E_xa, E_yk "(<= 1)"); above 1 the
/// curve folds back; MF-Tyre limits them to 1, and so do we.
double limit_curvature(double E) {
  return std::min(E, 1.0);
}

/// The Magic Formula sine/cosine argument C atan(B x - E (B x - atan(B x))).
double mf_argument(double B, double C, double E, double x) {
  const double Bx = B * x;
  return C * std::atan(Bx - E * (Bx - std::atan(Bx)));
}

std::string upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

/// Pure longitudinal slip (4.E9-4.E18) and the quantities combined slip needs.
struct Longitudinal {
  SlipCurve curve;
  double Fx0 = 0;
};

/// Pure lateral slip (4.E19-4.E30).
struct Lateral {
  SlipCurve curve;
  double mu_y = 0;
  double Fy0 = 0;
};

Longitudinal longitudinal(const MagicFormulaTyre::Coefficients& c, double Fz, double dfz, double kappa,
                          double gamma) {
  Longitudinal r;
  SlipCurve& k = r.curve;
  const double gamma_x = gamma * c.LGAX;   // camber scaled
  k.SH = (c.PHX1 + c.PHX2 * dfz) * c.LHX;  // 4.E17 S_Hx
  const double kappa_x = kappa + k.SH;     // 4.E10 kappa_x
  k.C = c.PCX1 * c.LCX;                    // 4.E11 C_x
  const double mu_x = (c.PDX1 + c.PDX2 * dfz) * (1.0 + c.PPX3 * c.dpi + c.PPX4 * c.dpi * c.dpi) *
                      (1.0 - c.PDX3 * gamma_x * gamma_x) * c.LMUX;  // 4.E13 mu_x
  k.D = mu_x * Fz;                                                  // 4.E12 D_x
  k.E = limit_curvature((c.PEX1 + c.PEX2 * dfz + c.PEX3 * dfz * dfz) * (1.0 - c.PEX4 * sgn(kappa_x)) *
                        c.LEX);  // 4.E14 E_x
  k.K = Fz * (c.PKX1 + c.PKX2 * dfz) * std::exp(c.PKX3 * dfz) *
        (1.0 + c.PPX1 * c.dpi + c.PPX2 * c.dpi * c.dpi) * c.LKX;       // 4.E15 K_xk
  k.B = k.K / (k.C * k.D);                                             // 4.E16 B_x
  k.SV = Fz * (c.PVX1 + c.PVX2 * dfz) * c.LVX * c.LMUX;                // 4.E18 S_Vx
  r.Fx0 = k.D * std::sin(mf_argument(k.B, k.C, k.E, kappa_x)) + k.SV;  // 4.E9 F_x0
  return r;
}

Lateral lateral(const MagicFormulaTyre::Coefficients& c, double Fz, double dfz, double alpha, double gamma) {
  Lateral r;
  SlipCurve& y = r.curve;
  const double gamma_y = gamma * c.LGAY;                      // 4.E4 camber (scaled)
  y.SH = (c.PHY1 + c.PHY2 * dfz) * c.LHY + c.PHY3 * gamma_y;  // 4.E27 S_Hy
  const double alpha_y = alpha + y.SH;                        // 4.E20 alpha_y
  y.C = c.PCY1 * c.LCY;                                       // 4.E21 C_y
  r.mu_y = (c.PDY1 + c.PDY2 * dfz) * (1.0 + c.PPY3 * c.dpi + c.PPY4 * c.dpi * c.dpi) *
           (1.0 - c.PDY3 * gamma_y * gamma_y) * c.LMUY;  // 4.E23 mu_y
  y.D = r.mu_y * Fz;                                     // 4.E22 D_y
  y.E = limit_curvature((c.PEY1 + c.PEY2 * dfz) * (1.0 - (c.PEY3 + c.PEY4 * gamma_y) * sgn(alpha_y)) *
                        c.LEY);  // 4.E24 E_y
  y.K = c.PKY1 * c.Fz0p * (1.0 + c.PPY1 * c.dpi) *
        std::sin(2.0 * std::atan(Fz / (c.PKY2 * c.Fz0p * (1.0 + c.PPY2 * c.dpi)))) *
        (1.0 - c.PKY3 * std::abs(gamma_y)) * c.LKY;                                            // 4.E25 K_ya
  y.B = y.K / (y.C * y.D);                                                                     // 4.E26 B_y
  y.SV = Fz * ((c.PVY1 + c.PVY2 * dfz) * c.LVY + (c.PVY3 + c.PVY4 * dfz) * gamma_y) * c.LMUY;  // 4.E29 S_Vy
  r.Fy0 = y.D * std::sin(mf_argument(y.B, y.C, y.E, alpha_y)) + y.SV;                          // 4.E19 F_y0
  return r;
}

}  // namespace

MagicFormulaTyre MagicFormulaTyre::from_tir(const std::string& path) {
  return from_parameters(TirFile::read(path));
}

MagicFormulaTyre MagicFormulaTyre::from_parameters(TirFile file) {
  MagicFormulaTyre t;
  const TirFile& f = file;

  // Format: PAC2002 = MF 5.2 in ADAMS; TNO writes MF 5.x files as 'MF_05'.
  const std::string format = upper(f.text("MODEL", "PROPERTY_FILE_FORMAT"));
  if (format != "PAC2002" && format != "MF_05" && format != "MF5.2" && format != "MF_52" && format != "MF52")
    throw Error(f.location("MODEL", "PROPERTY_FILE_FORMAT"),
                fmt::format("unsupported PROPERTY_FILE_FORMAT '{}': this model implements PAC2002 (MF 5.2); "
                            "accepted: 'PAC2002', 'MF_05', 'MF5.2'",
                            format));

  const long mode = std::lround(f.number_or("MODEL", "USE_MODE", 4.0));
  const bool mode_ok = (mode >= 1 && mode <= 4) || (mode >= 11 && mode <= 14);
  if (!mode_ok || static_cast<double>(mode) != f.number_or("MODEL", "USE_MODE", 4.0))
    throw Error(f.location("MODEL", "USE_MODE"),
                fmt::format("unsupported USE_MODE {} (1: Fx, 2: Fy+Mz, 3: uncombined, 4: combined; 11-14 "
                            "likewise with relaxation, evaluated here in steady state)",
                            f.number_or("MODEL", "USE_MODE", 4.0)));
  if (mode > 10) {
    log::warning(
        "{}: USE_MODE {}: relaxation-length transients are not modelled; evaluated as steady-state "
        "USE_MODE {}",
        f.location("MODEL", "USE_MODE").to_string(), mode, mode - 10);
  }
  t.use_mode_ = static_cast<int>(mode > 10 ? mode - 10 : mode);

  const std::string fe = upper(f.text_or("MODEL", "FE_METHOD", "NO"));
  if (fe != "NO")
    throw Error(
        f.location("MODEL", "FE_METHOD"),
        fmt::format("FE_METHOD '{}': the friction-ellipse combination is not implemented; this model uses "
                    "the PAC2002 combined-slip formulas (set FE_METHOD = 'NO')",
                    fe));

  const std::string side = upper(f.text_or("MODEL", "TYRESIDE", "LEFT"));
  if (side == "LEFT" || side == "SYMMETRIC")
    t.measured_side_ = TyreSide::left;
  else if (side == "RIGHT")
    t.measured_side_ = TyreSide::right;
  else
    throw Error(f.location("MODEL", "TYRESIDE"),
                fmt::format("TYRESIDE '{}': expected 'LEFT' or 'RIGHT'", side));

  Coefficients& c = t.c_;
  auto req = [&](const char* section, const char* key) { return f.number(section, key); };
  auto opt = [&](const char* section, const char* key) { return f.number_or(section, key, 0.0); };
  auto scale = [&](const char* key) { return f.number_or("SCALING_COEFFICIENTS", key, 1.0); };
  auto positive = [&](double v, const char* section, const char* key, const char* why) {
    if (!(v > 0.0)) throw Error(f.location(section, key), fmt::format("must be > 0 ({}), found {}", why, v));
  };

  // Scaling factors (default 1).
  c.LFZO = scale("LFZO"), c.LCX = scale("LCX"), c.LMUX = scale("LMUX"), c.LEX = scale("LEX"),
  c.LKX = scale("LKX");
  c.LHX = scale("LHX"), c.LVX = scale("LVX"), c.LGAX = scale("LGAX"), c.LCY = scale("LCY"),
  c.LMUY = scale("LMUY");
  c.LEY = scale("LEY"), c.LKY = scale("LKY"), c.LHY = scale("LHY"), c.LVY = scale("LVY"),
  c.LGAY = scale("LGAY");
  c.LTR = scale("LTR"), c.LRES = scale("LRES"), c.LGAZ = scale("LGAZ"), c.LXAL = scale("LXAL");
  c.LYKA = scale("LYKA"), c.LVYKA = scale("LVYKA"), c.LS = scale("LS");
  positive(c.LFZO, "SCALING_COEFFICIENTS", "LFZO", "nominal-load scale");
  positive(c.LMUY, "SCALING_COEFFICIENTS", "LMUY", "divides Bt and Br");

  const double fnomin = req("VERTICAL", "FNOMIN");
  positive(fnomin, "VERTICAL", "FNOMIN", "nominal load");
  c.Fz0p = fnomin * c.LFZO;  // 4.E1 F'z0 = Fz0 * LFZO
  c.R0 = req("DIMENSION", "UNLOADED_RADIUS");
  positive(c.R0, "DIMENSION", "UNLOADED_RADIUS", "unloaded radius");
  c.VXLOW = opt("MODEL", "VXLOW");

  // Inflation pressure (MF 6.1 terms of the 3rd ed., present in Chrono's PAC2002): dpi = (p - p0)/p0.
  if (f.has("TIRE_CONDITIONS", "IP") && f.has("TIRE_CONDITIONS", "IP_NOM")) {
    const double p0 = f.number("TIRE_CONDITIONS", "IP_NOM");
    positive(p0, "TIRE_CONDITIONS", "IP_NOM", "nominal inflation pressure");
    c.dpi = (f.number("TIRE_CONDITIONS", "IP") - p0) / p0;  // 4.E2b
  }

  const char* LX = "LONGITUDINAL_COEFFICIENTS";
  c.PCX1 = req(LX, "PCX1"), c.PDX1 = req(LX, "PDX1"), c.PDX2 = opt(LX, "PDX2"), c.PDX3 = opt(LX, "PDX3");
  c.PEX1 = opt(LX, "PEX1"), c.PEX2 = opt(LX, "PEX2"), c.PEX3 = opt(LX, "PEX3"), c.PEX4 = opt(LX, "PEX4");
  c.PKX1 = req(LX, "PKX1"), c.PKX2 = opt(LX, "PKX2"), c.PKX3 = opt(LX, "PKX3");
  c.PHX1 = opt(LX, "PHX1"), c.PHX2 = opt(LX, "PHX2"), c.PVX1 = opt(LX, "PVX1"), c.PVX2 = opt(LX, "PVX2");
  c.PPX1 = opt(LX, "PPX1"), c.PPX2 = opt(LX, "PPX2"), c.PPX3 = opt(LX, "PPX3"), c.PPX4 = opt(LX, "PPX4");
  c.RBX1 = req(LX, "RBX1"), c.RBX2 = opt(LX, "RBX2"), c.RCX1 = req(LX, "RCX1");
  c.REX1 = opt(LX, "REX1"), c.REX2 = opt(LX, "REX2"), c.RHX1 = opt(LX, "RHX1");

  const char* LY = "LATERAL_COEFFICIENTS";
  c.PCY1 = req(LY, "PCY1"), c.PDY1 = req(LY, "PDY1"), c.PDY2 = opt(LY, "PDY2"), c.PDY3 = opt(LY, "PDY3");
  c.PEY1 = opt(LY, "PEY1"), c.PEY2 = opt(LY, "PEY2"), c.PEY3 = opt(LY, "PEY3"), c.PEY4 = opt(LY, "PEY4");
  c.PKY1 = req(LY, "PKY1"), c.PKY2 = req(LY, "PKY2"), c.PKY3 = opt(LY, "PKY3");
  c.PHY1 = opt(LY, "PHY1"), c.PHY2 = opt(LY, "PHY2"), c.PHY3 = opt(LY, "PHY3");
  c.PVY1 = opt(LY, "PVY1"), c.PVY2 = opt(LY, "PVY2"), c.PVY3 = opt(LY, "PVY3"), c.PVY4 = opt(LY, "PVY4");
  c.PPY1 = opt(LY, "PPY1"), c.PPY2 = opt(LY, "PPY2"), c.PPY3 = opt(LY, "PPY3"), c.PPY4 = opt(LY, "PPY4");
  c.RBY1 = req(LY, "RBY1"), c.RBY2 = opt(LY, "RBY2"), c.RBY3 = opt(LY, "RBY3"), c.RCY1 = req(LY, "RCY1");
  c.REY1 = opt(LY, "REY1"), c.REY2 = opt(LY, "REY2"), c.RHY1 = opt(LY, "RHY1"), c.RHY2 = opt(LY, "RHY2");
  c.RVY1 = opt(LY, "RVY1"), c.RVY2 = opt(LY, "RVY2"), c.RVY3 = opt(LY, "RVY3"), c.RVY4 = opt(LY, "RVY4");
  c.RVY5 = opt(LY, "RVY5"), c.RVY6 = opt(LY, "RVY6");

  const char* AZ = "ALIGNING_COEFFICIENTS";
  c.QBZ1 = req(AZ, "QBZ1"), c.QBZ2 = opt(AZ, "QBZ2"), c.QBZ3 = opt(AZ, "QBZ3"), c.QBZ4 = opt(AZ, "QBZ4");
  c.QBZ5 = opt(AZ, "QBZ5"), c.QBZ9 = opt(AZ, "QBZ9"), c.QBZ10 = opt(AZ, "QBZ10"), c.QCZ1 = req(AZ, "QCZ1");
  c.QDZ1 = req(AZ, "QDZ1"), c.QDZ2 = opt(AZ, "QDZ2"), c.QDZ3 = opt(AZ, "QDZ3"), c.QDZ4 = opt(AZ, "QDZ4");
  c.QDZ6 = opt(AZ, "QDZ6"), c.QDZ7 = opt(AZ, "QDZ7"), c.QDZ8 = opt(AZ, "QDZ8"), c.QDZ9 = opt(AZ, "QDZ9");
  c.QEZ1 = opt(AZ, "QEZ1"), c.QEZ2 = opt(AZ, "QEZ2"), c.QEZ3 = opt(AZ, "QEZ3"), c.QEZ4 = opt(AZ, "QEZ4");
  c.QEZ5 = opt(AZ, "QEZ5"), c.QHZ1 = opt(AZ, "QHZ1"), c.QHZ2 = opt(AZ, "QHZ2"), c.QHZ3 = opt(AZ, "QHZ3");
  c.QHZ4 = opt(AZ, "QHZ4"), c.QPZ1 = opt(AZ, "QPZ1"), c.QPZ2 = opt(AZ, "QPZ2");
  c.SSZ1 = opt(AZ, "SSZ1"), c.SSZ2 = opt(AZ, "SSZ2"), c.SSZ3 = opt(AZ, "SSZ3"), c.SSZ4 = opt(AZ, "SSZ4");

  // Signs of the W-axis convention and the constraints of the formulation (C > 0, "(> 0)" in 4.E11,
  // 4.E21, 4.E41): a file written in another convention must not be used with flipped forces.
  positive(c.PCX1 * c.LCX, LX, "PCX1", "shape factor Cx = PCX1*LCX");
  positive(c.PCY1 * c.LCY, LY, "PCY1", "shape factor Cy = PCY1*LCY");
  positive(c.QCZ1, AZ, "QCZ1", "shape factor Ct of the pneumatic trail");
  positive(c.PDX1, LX, "PDX1", "longitudinal friction at the nominal load");
  positive(c.PDY1, LY, "PDY1", "lateral friction at the nominal load, W-axis convention");
  positive(c.PKX1, LX, "PKX1", "longitudinal slip stiffness");
  positive(c.PKY2, LY, "PKY2", "load of maximum cornering stiffness");
  if (!(c.PKY1 < 0.0))
    throw Error(
        f.location(LY, "PKY1"),
        fmt::format("must be < 0 in the TYDEX W-axis convention of PAC2002 files (positive slip angle "
                    "atan(vy/|vx|) gives a negative Fy), found {}; the file seems to use another sign "
                    "convention",
                    c.PKY1));

  t.file_ = std::move(file);
  return t;
}

MagicFormulaTyre MagicFormulaTyre::mounted_on(TyreSide side) const {
  MagicFormulaTyre t = *this;
  t.mirrored_ = side != measured_side_;
  return t;
}

SlipCurve MagicFormulaTyre::lateral_curve(double Fz, double camber_w) const {
  const double dfz = (Fz - c_.Fz0p) / c_.Fz0p;
  return lateral(c_, Fz, dfz, 0.0, camber_w).curve;
}

SlipCurve MagicFormulaTyre::longitudinal_curve(double Fz, double camber_w) const {
  const double dfz = (Fz - c_.Fz0p) / c_.Fz0p;
  return longitudinal(c_, Fz, dfz, 0.0, camber_w).curve;
}

double MagicFormulaTyre::lateral_slip_stiffness(double Fz) const {
  return std::abs(lateral_curve(Fz).K);
}

double MagicFormulaTyre::longitudinal_slip_stiffness(double Fz) const {
  return longitudinal_curve(Fz).K;
}

double MagicFormulaTyre::cornering_stiffness(double Fz) const {
  if (!(Fz > 0.0) || use_mode_ == 1) return 0.0;
  // At kappa = 0 the combined-slip factor G_yk is 1 and S_Vyk = 0 for every alpha (4.E58, 4.E66), so
  // dFy/dalpha is that of F_y0: d/dalpha_y [D sin(C atan(x))], x = B a - E (B a - atan(B a)), a = S_Hy.
  const double dfz = (Fz - c_.Fz0p) / c_.Fz0p;
  const Lateral lat = lateral(c_, Fz, dfz, 0.0, 0.0);
  const SlipCurve& y = lat.curve;
  const double a = y.SH;  // alpha_y at alpha_W = 0
  const double Ba = y.B * a;
  const double x = Ba - y.E * (Ba - std::atan(Ba));
  const double dx = y.B * (1.0 - y.E) + y.E * y.B / (1.0 + Ba * Ba);
  const double dFy_dalpha_w = y.D * y.C * std::cos(y.C * std::atan(x)) / (1.0 + x * x) * dx;
  // alpha_W = -m alpha and Fy = m Fy_W, so dFy/dalpha = -dFy_W/dalpha_W on either side.
  return -dFy_dalpha_w;
}

TyreForces MagicFormulaTyre::evaluate(const TyreInput& in) const {
  if (!std::isfinite(in.Fz) || !std::isfinite(in.slip_angle) || !std::isfinite(in.slip_ratio) ||
      !std::isfinite(in.camber) || !std::isfinite(in.Vx))
    throw Error(
        Location{file_.path(), 0, ""},
        fmt::format("tyre evaluated with non-finite input (Fz {}, alpha {}, kappa {}, gamma {}, Vx {})",
                    in.Fz, in.slip_angle, in.slip_ratio, in.camber, in.Vx));
  if (in.Fz <= 0.0) return {0.0, 0.0, 0.0};  // off the ground: no contact, no force
  const double m = mirrored_ ? -1.0 : 1.0;
  const TyreForces w = evaluate_file_convention(in.Fz, -m * in.slip_angle, in.slip_ratio, m * in.camber);
  return {w.Fx, m * w.Fy, m * w.Mz};
}

TyreForces MagicFormulaTyre::evaluate_file_convention(double Fz, double alpha, double kappa,
                                                      double gamma) const {
  const Coefficients& c = c_;
  const double dfz = (Fz - c.Fz0p) / c.Fz0p;  // 4.E2a normalised load change
  const Longitudinal lon = longitudinal(c, Fz, dfz, kappa, gamma);
  const Lateral lat = lateral(c, Fz, dfz, alpha, gamma);
  const SlipCurve& X = lon.curve;
  const SlipCurve& Y = lat.curve;

  // --- Aligning torque, pure slip (4.E31-4.E49) -------------------------------------------------
  const double gamma_z = gamma * c.LGAZ;
  const double SHt = c.QHZ1 + c.QHZ2 * dfz + (c.QHZ3 + c.QHZ4 * dfz) * gamma_z;  // 4.E35 S_Ht
  const double alpha_t = alpha + SHt;                                            // 4.E34 alpha_t
  const double SHf = Y.SH + Y.SV / Y.K;                                          // 4.E38 S_Hf
  const double alpha_r = alpha + SHf;                                            // 4.E37 alpha_r
  const double Bt = (c.QBZ1 + c.QBZ2 * dfz + c.QBZ3 * dfz * dfz) *
                    (1.0 + c.QBZ4 * gamma_z + c.QBZ5 * std::abs(gamma_z)) * c.LKY / c.LMUY;  // 4.E40 B_t
  const double Ct = c.QCZ1;                                                                  // 4.E41 C_t
  const double Dt = Fz * (c.QDZ1 + c.QDZ2 * dfz) * (1.0 - c.QPZ1 * c.dpi) *
                    (1.0 + c.QDZ3 * gamma_z + c.QDZ4 * gamma_z * gamma_z) * (c.R0 / c.Fz0p) *
                    c.LTR;  // 4.E42 D_t
  const double Et = limit_curvature(
      (c.QEZ1 + c.QEZ2 * dfz + c.QEZ3 * dfz * dfz) *
      (1.0 + (c.QEZ4 + c.QEZ5 * gamma_z) * (2.0 / kPi) * std::atan(Bt * Ct * alpha_t)));  // 4.E44 E_t
  const double Br = c.QBZ9 * c.LKY / c.LMUY + c.QBZ10 * Y.B * Y.C;                        // 4.E45 B_r
  const double Dr =
      Fz * ((c.QDZ6 + c.QDZ7 * dfz) * c.LRES + (c.QDZ8 + c.QDZ9 * dfz) * (1.0 + c.QPZ2 * c.dpi) * gamma_z) *
      c.R0 * c.LMUY;  // 4.E47 D_r
  const double cos_alpha = std::cos(alpha);
  // Pneumatic trail t(a) = Dt cos(Ct atan(Bt a - Et (Bt a - atan(Bt a)))) cos(alpha)  (4.E33 / 4.E73)
  // and residual torque Mzr(a) = Dr cos(atan(Br a)) cos(alpha)  (4.E36 / 4.E75).
  auto trail = [&](double a) { return Dt * std::cos(mf_argument(Bt, Ct, Et, a)) * cos_alpha; };
  auto residual = [&](double a) { return Dr * std::cos(std::atan(Br * a)) * cos_alpha; };

  TyreForces out{0.0, 0.0, 0.0};
  switch (use_mode_) {
    case 1:  // Fx only
      out.Fx = lon.Fx0;
      return out;
    case 2:  // Fy and Mz only
    case 3:  // uncombined: pure-slip Fx, Fy, Mz
      out.Fx = use_mode_ == 3 ? lon.Fx0 : 0.0;
      out.Fy = lat.Fy0;
      out.Mz = -trail(alpha_t) * lat.Fy0 + residual(alpha_r);  // 4.E31-4.E32 Mz0 = -t Fy0 + Mzr
      return out;
    default:
      break;
  }

  // --- Longitudinal force, combined slip (4.E50-4.E57) ------------------------------------------
  const double Bxa = c.RBX1 * std::cos(std::atan(c.RBX2 * kappa)) * c.LXAL;  // 4.E54 B_xa
  const double Cxa = c.RCX1;                                                 // 4.E55 C_xa
  const double Exa = limit_curvature(c.REX1 + c.REX2 * dfz);                 // 4.E56 E_xa
  const double SHxa = c.RHX1;                                                // 4.E57 S_Hxa
  const double alpha_s = alpha + SHxa;                                       // 4.E53 alpha_S
  const double Gxa0 = std::cos(mf_argument(Bxa, Cxa, Exa, SHxa));            // 4.E52 G_xa0
  const double Gxa = std::cos(mf_argument(Bxa, Cxa, Exa, alpha_s)) / Gxa0;   // 4.E51 G_xa
  out.Fx = Gxa * lon.Fx0;                                                    // 4.E50 F_x

  // --- Lateral force, combined slip (4.E58-4.E67) -----------------------------------------------
  const double Byk = c.RBY1 * std::cos(std::atan(c.RBY2 * (alpha - c.RBY3))) * c.LYKA;  // 4.E62 B_yk
  const double Cyk = c.RCY1;                                                            // 4.E63 C_yk
  const double Eyk = limit_curvature(c.REY1 + c.REY2 * dfz);                            // 4.E64 E_yk
  const double SHyk = c.RHY1 + c.RHY2 * dfz;                                            // 4.E65 S_Hyk
  const double kappa_s = kappa + SHyk;                                                  // 4.E61 kappa_S
  const double Gyk0 = std::cos(mf_argument(Byk, Cyk, Eyk, SHyk));                       // 4.E60 G_yk0
  const double Gyk = std::cos(mf_argument(Byk, Cyk, Eyk, kappa_s)) / Gyk0;              // 4.E59 G_yk
  const double DVyk = lat.mu_y * Fz * (c.RVY1 + c.RVY2 * dfz + c.RVY3 * gamma * c.LGAY) *
                      std::cos(std::atan(c.RVY4 * alpha));                            // 4.E67 D_Vyk
  const double SVyk = DVyk * std::sin(c.RVY5 * std::atan(c.RVY6 * kappa)) * c.LVYKA;  // 4.E66 S_Vyk
  out.Fy = Gyk * lat.Fy0 + SVyk;                                                      // 4.E58 F_y

  // --- Aligning torque, combined slip (4.E71-4.E78) ---------------------------------------------
  // Equivalent slip angles in the arctan form of Besselink, Schmeitz & Pacejka (2010), as MFeval and
  // TNO's solver (not the book's sqrt form of 4.E77-4.E78; magic_formula.hpp says why).
  const double k_ratio = X.K / Y.K;
  const double alpha_t_eq =
      std::atan(std::sqrt(std::tan(alpha_t) * std::tan(alpha_t) + k_ratio * k_ratio * kappa * kappa)) *
      sgn(alpha_t);  // 4.E77 (arctan form)
  const double alpha_r_eq =
      std::atan(std::sqrt(std::tan(alpha_r) * std::tan(alpha_r) + k_ratio * k_ratio * kappa * kappa)) *
      sgn(alpha_r);  // 4.E78 (arctan form)
  const double s =
      c.R0 * (c.SSZ1 + c.SSZ2 * (out.Fy / c.Fz0p) + (c.SSZ3 + c.SSZ4 * dfz) * gamma_z) * c.LS;  // 4.E76
  const double Fy_prime = out.Fy - SVyk;                                                        // 4.E74 F'y
  out.Mz = -trail(alpha_t_eq) * Fy_prime + residual(alpha_r_eq) + s * out.Fx;                   // 4.E71-4.E72
  return out;
}

}  // namespace vehaero::tyre
