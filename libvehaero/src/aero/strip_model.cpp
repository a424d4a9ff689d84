#include "vehaero/aero/strip_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "vehaero/core/atomic_file.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/core/error.hpp"

namespace vehaero::aero {
namespace {
constexpr double rad_to_deg = 180.0 / 3.14159265358979323846;

// exp(-dt / tau) with tau = d / V_R; no lag (d = 0) or no air: 0 (the steady value at once).
double decay(double lag_length, double relative_speed, double dt) {
  if (lag_length <= 0 || relative_speed <= 0) return 0.0;
  return std::exp(-dt * relative_speed / lag_length);
}
}  // namespace

StripAerodynamics::StripAerodynamics(std::vector<StripSlice> slices, std::shared_ptr<const GustShape> wind,
                                     Parameters p)
    : slices_(std::move(slices)), wind_(std::move(wind)), p_(p) {
  require(!slices_.empty(), "strip model: no slice");
  require(wind_ != nullptr, "strip model: no wind");
  require(p_.air_density > 0, "air density {} must be positive", p_.air_density);
  require(p_.reference.area > 0, "reference area {} must be positive", p_.reference.area);
  require(p_.reference.length > 0, "reference length {} must be positive", p_.reference.length);
  require(p_.extrapolation_margin >= 0, "extrapolation margin must not be negative");
  for (std::size_t k = 0; k < slices_.size(); ++k)
    require(
        slices_[k].lag_length >= 0 && std::isfinite(slices_[k].lag_length) && slices_[k].wind_window >= 0 &&
            std::isfinite(slices_[k].wind_window),
        "strip model: slice {} has the lag length {} m and wind window {} m (both must be finite and >= 0)",
        k, slices_[k].lag_length, slices_[k].wind_window);
}

StripAerodynamics StripAerodynamics::from_table(const SectionalTable& table,
                                                const std::vector<double>& lag_lengths,
                                                std::shared_ptr<const GustShape> wind, Parameters p,
                                                FitDegrees degrees, const std::vector<double>& windows) {
  const int n = table.slices.count();
  require(lag_lengths.empty() || static_cast<int>(lag_lengths.size()) == n, Location{table.source, 0, ""},
          "strip model: {} lag lengths for the table's {} slices", lag_lengths.size(), n);
  require(windows.empty() || static_cast<int>(windows.size()) == n, Location{table.source, 0, ""},
          "strip model: {} wind windows for the table's {} slices", windows.size(), n);
  std::vector<StripSlice> slices;
  for (int k = 0; k < n; ++k) {
    YawSweepPoints points = table.points[static_cast<std::size_t>(k)];
    points.source = fmt::format("{} (slice {})", table.source, k);
    slices.push_back({table.slices.centre(k), AeroCoefficientTable(std::move(points), degrees),
                      lag_lengths.empty() ? 0.0 : lag_lengths[static_cast<std::size_t>(k)],
                      windows.empty() ? 0.0 : windows[static_cast<std::size_t>(k)]});
  }
  return StripAerodynamics(std::move(slices), std::move(wind), p);
}

std::vector<StripSliceState> StripAerodynamics::steady(const VehicleMotion& m) const {
  std::vector<StripSliceState> out;
  out.reserve(slices_.size());
  for (int k = 0; k < count(); ++k) out.push_back(steady_slice(k, m));
  return out;
}

StripAerodynamics StripAerodynamics::with_wind_window(int k, double window) const {
  StripAerodynamics copy = *this;
  copy.slices_.at(static_cast<std::size_t>(k)).wind_window = window;
  return copy;
}

StripSliceState StripAerodynamics::steady_slice(int k, const VehicleMotion& m) const {
  const StripSlice& s = slices_.at(static_cast<std::size_t>(k));
  StripSliceState st;
  VehicleMotion at_slice = m;
  at_slice.V = m.V + m.yaw_rate * s.station;  // the slice's lateral velocity in body axes
  const double X = m.X + s.station * std::cos(m.yaw);
  if (s.wind_window > 0) {
    // Midpoint rule with 32 intervals over X +- w (the gusts' edges are smooth over metres).
    constexpr int n = 32;
    double sum = 0;
    for (int i = 0; i < n; ++i)
      sum += wind_->velocity(X + s.wind_window * (-1.0 + (2.0 * i + 1.0) / n), m.time);
    st.crosswind = sum / n;
  } else {
    st.crosswind = wind_->velocity(X, m.time);
  }
  st.air = relative_air(at_slice, 0.0, st.crosswind);
  const double limit = s.table.max_abs_beta() + p_.extrapolation_margin;
  if (std::abs(st.air.beta_w) > limit)
    throw Error(Location{s.table.points().source, 0, {}},
                fmt::format("strip model: aerodynamic yaw angle {:.2f} deg of slice {} at t = {:.4f} s is "
                            "beyond the yaw sweep (|beta_w| <= {:.1f} deg) plus the allowed extrapolation "
                            "of {:.1f} deg",
                            st.air.beta_w * rad_to_deg, k, m.time, s.table.max_abs_beta() * rad_to_deg,
                            p_.extrapolation_margin * rad_to_deg));
  st.steady =
      loads_from_coefficients(s.table.evaluate(st.air.beta_w), p_.air_density, st.air.speed, p_.reference);
  return st;
}

AeroLoads StripAerodynamics::lag_step(int k, const AeroLoads& loads, const AeroLoads& steady,
                                      double relative_speed, double dt) const {
  const double a = decay(slices_.at(static_cast<std::size_t>(k)).lag_length, relative_speed, dt);
  if (a == 0.0) return steady;
  return {steady.force + a * (loads.force - steady.force),
          steady.moment + a * (loads.moment - steady.moment)};
}

std::vector<double> lagged_response(const std::vector<double>& t, const std::vector<double>& steady,
                                    const std::vector<double>& v, double d) {
  require(t.size() == steady.size() && t.size() == v.size(), "lagged response: series of {}, {}, {} samples",
          t.size(), steady.size(), v.size());
  std::vector<double> y(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i == 0) {
      y[i] = steady[i];
      continue;
    }
    const double a = decay(d, v[i], t[i] - t[i - 1]);
    y[i] = steady[i] + a * (y[i - 1] - steady[i]);
  }
  return y;
}

LagFit identify_lag_length(const std::vector<double>& t, const std::vector<double>& steady,
                           const std::vector<double>& v, const std::vector<double>& target, double t_from,
                           double t_to, double max_d) {
  require(target.size() == t.size(), "lag identification: {} times but {} target values", t.size(),
          target.size());
  require(max_d > 0, "lag identification: the largest lag length must be positive (got {})", max_d);
  int used = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    require(
        std::isfinite(t[i]) && std::isfinite(steady[i]) && std::isfinite(v[i]) && std::isfinite(target[i]),
        "lag identification: a non-finite value at sample {}", i);
    if (i > 0) require(t[i] > t[i - 1], "lag identification: times not increasing at sample {}", i);
    if (t[i] >= t_from && t[i] <= t_to) ++used;
  }
  require(used >= 3, "lag identification: {} samples in [{}, {}] s (need 3)", used, t_from, t_to);
  const auto rms = [&](double d) {
    const std::vector<double> y = lagged_response(t, steady, v, d);
    double ss = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= t_from && t[i] <= t_to) ss += (y[i] - target[i]) * (y[i] - target[i]);
    return std::sqrt(ss / used);
  };
  constexpr int scan = 200;
  int best = 0;
  double best_value = std::numeric_limits<double>::infinity();
  for (int j = 0; j <= scan; ++j) {
    const double r = rms(max_d * j / scan);
    if (r < best_value) best_value = r, best = j;
  }
  // Golden section on the bracket around the best scan point.
  double a = max_d * std::max(best - 1, 0) / scan, b = max_d * std::min(best + 1, scan) / scan;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = rms(x1), f2 = rms(x2);
  for (int it = 0; it < 60 && b - a > 1e-9 * max_d; ++it) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = rms(x1);
    } else {
      a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = rms(x2);
    }
  }
  LagFit fit;
  const double mid = 0.5 * (a + b), f_mid = rms(mid);
  fit.lag_length = f_mid <= best_value ? mid : max_d * best / scan;
  fit.rms_residual = std::min(f_mid, best_value);
  fit.rms_without_lag = rms(0.0);
  fit.samples = used;
  return fit;
}

SliceFit identify_slice_response(const StripAerodynamics& model, int k,
                                 const std::vector<VehicleMotion>& motions, const std::vector<double>& target,
                                 double t_from, double t_to, double max_window, double window_step,
                                 double max_lag) {
  require(max_window >= 0 && window_step > 0, "slice identification: window range {} m, step {} m",
          max_window, window_step);
  std::vector<double> t;
  for (const auto& m : motions) t.push_back(m.time);
  SliceFit best;
  best.lag.rms_residual = std::numeric_limits<double>::infinity();
  const int steps = static_cast<int>(std::floor(max_window / window_step + 1e-9));
  for (int j = 0; j <= steps; ++j) {
    const double w = j * window_step;
    const StripAerodynamics trial = model.with_wind_window(k, w);
    std::vector<double> steady, speed;
    for (const auto& m : motions) {
      const StripSliceState s = trial.steady_slice(k, m);
      steady.push_back(s.steady.force.y());
      speed.push_back(s.air.speed);
    }
    const LagFit fit = identify_lag_length(t, steady, speed, target, t_from, t_to, max_lag);
    if (j == 0) best.rms_point_wind = fit.rms_residual;
    if (fit.rms_residual < best.lag.rms_residual) {
      best.wind_window = w;
      best.lag = fit;
    }
  }
  return best;
}

StripCalibration read_strip_calibration(const std::string& path) {
  const CaseFile cf = CaseFile::from_file(path);
  const CaseTable root = cf.root();
  StripCalibration c;
  c.lag_length = root.get_reals("lag_length", 0, Range::non_negative());
  if (c.lag_length.empty()) root.fail("lag_length", "give one lag length per slice");
  if (root.has("wind_window")) {
    c.wind_window = root.get_reals("wind_window", c.lag_length.size(), Range::non_negative());
  } else {
    c.wind_window.assign(c.lag_length.size(), 0.0);
  }
  for (const char* info : {"rms_residual", "rms_without_lag", "rms_point_wind", "samples"})
    if (root.has(info)) root.get_reals(info);
  cf.check_no_unknown_keys();
  return c;
}

void write_strip_calibration(const std::string& path, const std::vector<SliceFit>& fits,
                             const std::vector<std::string>& comments) {
  AtomicFile f(path);
  auto& out = f.stream();
  for (const auto& c : comments) out << "# " << c << '\n';
  const auto array = [&](const char* key, auto value) {
    out << key << " = [";
    for (std::size_t k = 0; k < fits.size(); ++k)
      out << (k ? ", " : "") << fmt::format("{:.6g}", value(fits[k]));
    out << "]\n";
  };
  array("lag_length", [](const SliceFit& x) { return x.lag.lag_length; });
  array("wind_window", [](const SliceFit& x) { return x.wind_window; });
  array("rms_residual", [](const SliceFit& x) { return x.lag.rms_residual; });
  array("rms_point_wind", [](const SliceFit& x) { return x.rms_point_wind; });
  array("rms_without_lag", [](const SliceFit& x) { return x.lag.rms_without_lag; });
  array("samples", [](const SliceFit& x) { return static_cast<double>(x.lag.samples); });
  require(static_cast<bool>(out), Location{path, 0, ""}, "cannot write the strip calibration");
  f.commit();
}

}  // namespace vehaero::aero
