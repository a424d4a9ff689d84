#include <cmath>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>

#include "error_norms.hpp"
#include "vehicle_test_support.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using vehaero::AeroLoads;
using vehaero::Vec3;
using namespace vehaero::vehicle;
namespace vt = vehaero::test;

namespace {
// Runs a prescribed constant steer to its steady state (the slowest lateral mode decays in ~1 s,
// the speed loop at 4 rad/s: 40 s leaves e^-40 of the transient).
TruckReport steady_turn(TruckModel& model, double delta, double t_end = 40.0, double dt = 0.01) {
  model.set_prescribed_steer([delta](double) { return delta; });
  model.reset(model.straight_running());
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int i = 0; i < n; ++i) model.step(dt, {});
  return model.report();
}

AeroLoads loads(double Fx, double Fy, double Fz, double Mx, double My, double Mz) {
  AeroLoads l;
  l.force = Vec3(Fx, Fy, Fz);
  l.moment = Vec3(Mx, My, Mz);
  return l;
}
}  // namespace

TEST_CASE("linear tyres: steady turn matches the linear three-axle bicycle model", "[vehicle]") {
  const TruckParameters p;
  const auto lin = vt::linear_tyres_like_mf(p);
  TruckModel model(p, lin.pointers());
  const double delta = 0.004;  // 0.23 deg: lateral acceleration ~0.2 m/s^2
  const auto rep = steady_turn(model, delta);
  const auto ref = vt::bicycle_steady_state(p, lin.cornering, lin.aligning, delta, 25.1);
  const auto& s = model.state();
  INFO("V = " << s.V << " (linear " << ref(0) << "), r = " << s.yaw_rate << " (linear " << ref(1) << ")");
  // The nonlinear model differs from the linear one by O(delta^2, beta^2) ~ 2e-5 relative (cos, atan,
  // the rotation of the front forces): measured 2.4e-6 in r and 1.9e-5 in V / U, bounds 4x and 2x
  // that (the O(delta^2) estimate). The speed loop holds U = 25.1 exactly in the steady state, and
  // the yaw acceleration is round-off (measured 7e-17 rad/s^2).
  CHECK_THAT(s.yaw_rate, WithinRel(ref(1), 1e-5));
  CHECK_THAT(s.V / s.U, WithinRel(ref(0) / 25.1, 4e-5));
  CHECK_THAT(s.U, WithinRel(25.1, 1e-14));
  CHECK(std::abs(rep.yaw_acceleration) < 1e-13);
  CHECK(rep.ay_body > 0.1);  // a real turn to the left
}

TEST_CASE("Magic Formula tyres at a tiny steer match the linear bicycle model within 1%", "[vehicle]") {
  const TruckParameters p;
  TruckModel model(p, vt::truck_tyre());
  const double delta = 0.002;
  steady_turn(model, delta);
  const auto ref = vt::mf_linear_steady_state(p, delta, 25.1);
  const auto& s = model.state();
  INFO("V = " << s.V << " (linear " << ref(0) << "), r = " << s.yaw_rate << " (linear " << ref(1) << ")");
  CHECK_THAT(s.yaw_rate, WithinRel(ref(1), 0.01));
  CHECK_THAT(s.V, WithinRel(ref(0), 0.01));
}

TEST_CASE("no wind and no steer keeps the truck exactly on the course", "[vehicle]") {
  // The PAC2002 file has ply-steer and conicity terms (PHY1, PVY1, QHZ1, ...): only the mirrored
  // right-hand tyres make the vehicle symmetric, so this also tests the mounting.
  TruckModel model(TruckParameters{}, vt::truck_tyre());
  model.reset(model.straight_running());
  model.trim_speed_control({});
  for (int i = 0; i < 2000; ++i) model.step(0.005, {});
  const auto& s = model.state();
  CHECK(s.Y == 0.0);
  CHECK(s.yaw == 0.0);
  CHECK(s.V == 0.0);
  CHECK(s.yaw_rate == 0.0);
  CHECK(s.A == 0.0);
  CHECK(model.report().delta == 0.0);
  CHECK_THAT(s.X, WithinRel(25.1 * 10.0, 1e-12));
  CHECK_THAT(s.U, WithinRel(25.1, 1e-12));
  CHECK_FALSE(model.driver().active());
}

TEST_CASE("a mirrored wind gives the mirrored response", "[vehicle]") {
  TruckParameters p;
  p.driver.preview_time = 1.0;
  TruckModel a(p, vt::truck_tyre()), b(p, vt::truck_tyre());
  a.reset(a.straight_running());
  b.reset(b.straight_running());
  double max_Y = 0;
  for (int i = 0; i < 1200; ++i) {
    const double t = i * 0.005;
    const double g = t < 0.5 ? 0.0 : std::sin(M_PI * std::min(1.0, (t - 0.5) / 2.0));  // 2 s gust
    const auto la = loads(-4000 - 2000 * g, 12000 * g, -3000 * g, -15000 * g, 2000 * g, 20000 * g);
    auto lb = la;
    lb.force.y() = -la.force.y();
    lb.moment.x() = -la.moment.x();
    lb.moment.z() = -la.moment.z();
    a.step(0.005, la);
    b.step(0.005, lb);
    max_Y = vehaero::test::max_finite(max_Y, std::abs(a.state().Y));
  }
  REQUIRE(a.driver().active());  // the driver took part
  REQUIRE(max_Y > 0.5);
  const auto &sa = a.state(), &sb = b.state();
  // Every operation is mirrored (sums taken left + right per axle, odd libm functions), so the two
  // runs agree to round-off of the accumulated state.
  const double tol = 1e-12;
  CHECK_THAT(sb.Y, WithinAbs(-sa.Y, tol * max_Y));
  CHECK_THAT(sb.yaw, WithinAbs(-sa.yaw, tol));
  CHECK_THAT(sb.V, WithinAbs(-sa.V, tol));
  CHECK_THAT(sb.yaw_rate, WithinAbs(-sa.yaw_rate, tol));
  CHECK_THAT(sb.A, WithinAbs(-sa.A, tol));
  CHECK_THAT(sb.X, WithinRel(sa.X, 1e-14));
  CHECK_THAT(sb.U, WithinRel(sa.U, 1e-14));
  CHECK_THAT(b.report().delta, WithinAbs(-a.report().delta, tol));
  CHECK_THAT(b.report().driver_force, WithinAbs(-a.report().driver_force, 1e-9));
  for (int i = 0; i < 3; ++i) {
    CHECK_THAT(b.wheels()[2 * i].Fz, WithinRel(a.wheels()[2 * i + 1].Fz, 1e-12));
    CHECK_THAT(b.wheels()[2 * i].Fy, WithinAbs(-a.wheels()[2 * i + 1].Fy, 1e-8));
  }
}

namespace {
// State after 2 s of a smooth manoeuvre (prescribed steer, side load) with step dt.
TruckState smooth_run(double dt, bool steering_dynamics) {
  TruckParameters p;
  if (steering_dynamics) {
    // The driver activates at t = 0 (target offset, no threshold) so its samples t = 0.6 k fall on
    // step ends for every dt used: the held force is then the same piecewise-constant input.
    p.driver.activation_threshold = 0.0;
    p.driver.target_Y = 0.3;
  }
  TruckModel m(p, vt::truck_tyre());
  if (!steering_dynamics) m.set_prescribed_steer([](double t) { return 0.01 * std::sin(2.0 * t); });
  TruckState s0 = m.straight_running();
  s0.Y = 0.0;
  m.reset(s0);
  const int n = static_cast<int>(std::lround(2.0 / dt));
  for (int i = 0; i < n; ++i) m.step(dt, loads(-3000, 5000, 0, -5000, 0, 8000));
  return m.state();
}

double distance(const TruckState& a, const TruckState& b) {
  // Weighted so that each component is O(1) in the manoeuvre.
  return std::abs(a.Y - b.Y) + std::abs(a.yaw - b.yaw) * 10 + std::abs(a.V - b.V) +
         std::abs(a.yaw_rate - b.yaw_rate) * 10 + std::abs(a.U - b.U) + std::abs(a.A - b.A) +
         std::abs(a.X - b.X);
}
}  // namespace

TEST_CASE("RK4 converges at fourth order in the time step", "[vehicle][convergence]") {
  SECTION("prescribed smooth steer") {
    const auto s1 = smooth_run(0.04, false), s2 = smooth_run(0.02, false), s3 = smooth_run(0.01, false);
    const double ratio = distance(s1, s2) / distance(s2, s3);
    INFO("error ratio " << ratio << " (differences " << distance(s1, s2) << ", " << distance(s2, s3) << ")");
    CHECK(ratio > 13.0);  // 2^4 = 16; the leading term dominates to a few percent at these steps
    CHECK(ratio < 19.0);
  }
  SECTION("steering system and driver, sample instants on step ends") {
    // The steering wheel mode (C / I = 74 1/s) needs dt * 74 << 2.8 to be in the asymptotic range.
    const auto s1 = smooth_run(0.01, true), s2 = smooth_run(0.005, true), s3 = smooth_run(0.0025, true);
    const double ratio = distance(s1, s2) / distance(s2, s3);
    INFO("error ratio " << ratio << " (differences " << distance(s1, s2) << ", " << distance(s2, s3) << ")");
    CHECK(ratio > 13.0);
    CHECK(ratio < 19.0);
  }
}

TEST_CASE("tyre loads balance weight, lift, pitch and roll exactly", "[vehicle][loads]") {
  const TruckParameters p;
  TruckModel model(p, vt::truck_tyre());
  TruckState s = model.straight_running();
  s.V = -0.3;
  s.yaw_rate = 0.08;
  s.A = 1.0;  // steering wheel turned left: delta ~ 0.03 rad
  s.speed_integral = 0.2;
  const auto L = loads(-5000, 9000, 4000, -12000, 6000, 15000);
  TruckReport rep;
  model.derivative(s, L, 0.0, &rep);
  double sum = 0, pitch = 0, roll = 0, yaw = 0, sx = 0, sy = 0;
  for (const auto& w : rep.wheels) {
    sum += w.Fz;
    pitch += w.x * w.Fz;
    roll += w.y * w.Fz;
    sx += w.Fx_body;
    sy += w.Fy_body;
    yaw += w.x * w.Fy_body - w.y * w.Fx_body + w.Mz;
  }
  const double W = p.mass * p.gravity;
  // Loads are linear in the force sums; those are converged to 1e-12 W, so the balances hold to that.
  CHECK_THAT(sum, WithinRel(W - 4000, 1e-14));
  CHECK_THAT(pitch, WithinAbs(6000 - p.cg_height * sx, 1e-9 * W));
  CHECK_THAT(roll, WithinAbs(12000 - p.cg_height * sy, 1e-9 * W));
  CHECK_THAT(sx, WithinAbs(rep.sum_Fx, 1e-9 * W));
  CHECK_THAT(sy, WithinAbs(rep.sum_Fy, 1e-9 * W));
  // Eq. (9) as the moment r x F: a forward force on a left wheel (y > 0) yaws clockwise.
  CHECK_THAT(rep.tyre_yaw_moment, WithinRel(yaw, 1e-12));
  CHECK_THAT(rep.ax_body, WithinRel((sx - 5000) / p.mass, 1e-9));
  CHECK_THAT(rep.ay_body, WithinRel((sy + 9000) / p.mass, 1e-9));
  CHECK(rep.load_iterations > 1);
  // Front slip and steer: delta from Eq. (11) with the aligning torques of the final loads.
  CHECK_THAT(
      rep.delta,
      WithinAbs(p.steering.ratio_inverse * s.A + rep.front_aligning_torque / p.steering.stiffness, 1e-15));
  // Compatibility of the three axle springs: deflections F_i / k_i lie on a straight line in x.
  std::array<double, 3> defl{}, xs{};
  for (int i = 0; i < 3; ++i) {
    defl[i] = (rep.wheels[2 * i].Fz + rep.wheels[2 * i + 1].Fz) / p.vertical_stiffness[i];
    xs[i] = p.axle_x(i);
  }
  CHECK_THAT((defl[0] - defl[1]) / (xs[0] - xs[1]), WithinRel((defl[1] - defl[2]) / (xs[1] - xs[2]), 1e-10));
  // Roll moment shared in proportion to the axle roll stiffnesses.
  for (int i = 1; i < 3; ++i) {
    const double mi = (rep.wheels[2 * i].Fz - rep.wheels[2 * i + 1].Fz) * p.track[i] / 2;
    const double m0 = (rep.wheels[0].Fz - rep.wheels[1].Fz) * p.track[0] / 2;
    CHECK_THAT(mi / m0, WithinRel(p.roll_stiffness[i] / p.roll_stiffness[0], 1e-10));
  }
}

TEST_CASE("static loads of the straight-running truck", "[vehicle][loads]") {
  const TruckParameters p;
  const auto Fz = vt::static_wheel_loads(p);
  const double W = p.mass * p.gravity;
  // Three equal springs at x = 2.8, -3.4, -4.7: F_i = W k (x_i sum x - sum x^2) / ((sum x)^2 - 3 sum x^2).
  const double s1 = 2.8 - 3.4 - 4.7, s2 = 2.8 * 2.8 + 3.4 * 3.4 + 4.7 * 4.7;
  const std::array<double, 3> x = {2.8, -3.4, -4.7};
  for (int i = 0; i < 3; ++i)
    CHECK_THAT(2 * Fz[i], WithinRel(W * (x[i] * s1 - s2) / (s1 * s1 - 3 * s2), 1e-13));
  CHECK_THAT(2 * Fz[0] / W, WithinAbs(0.585, 0.001));  // DESIGN.md: about 59 % on the front axle
}

TEST_CASE("a wheel that would carry a negative load is flagged and carries no force", "[vehicle][loads]") {
  TruckModel model(TruckParameters{}, vt::truck_tyre());
  TruckState s = model.straight_running();
  s.V = -0.5;  // side slip so that tyres carry lateral force
  TruckReport rep;
  model.derivative(s, loads(0, 0, 0, 1.5e5, 0, 0), 0.0, &rep);  // roll moment beyond the weight's
  REQUIRE(rep.any_lifted);
  int lifted = 0;
  for (const auto& w : rep.wheels) {
    if (!w.lifted) continue;
    ++lifted;
    CHECK(w.Fz < 0);
    CHECK(w.y > 0);  // sum y Fz = -M_w,x - h sum Fy': a positive roll moment unloads the left wheels
    CHECK(w.Fy == 0.0);
    CHECK(w.Mz == 0.0);
  }
  CHECK(lifted > 0);
}

TEST_CASE("speed stays at 25.1 m/s through a crosswind gust", "[vehicle]") {
  TruckModel model(TruckParameters{}, vt::truck_tyre());
  model.reset(model.straight_running());
  const auto base = loads(-3500, 0, 0, 0, 0, 0);
  model.trim_speed_control(base);
  double max_err = 0;
  for (int i = 0; i < 1500; ++i) {
    const double t = i * 0.004;
    // 3 s gust (seed paper: ~50 m at 25.1 m/s): drag up by 3.5 kN, side force 14 kN (C_S ~ 2 at
    // V_R = 35.5 m/s on 9.5 m^2), yaw moment 25 kN m, roll moment -20 kN m.
    const double g = (t > 0.5 && t < 3.5) ? std::pow(std::sin(M_PI * (t - 0.5) / 3.0), 2) : 0.0;
    model.step(0.004, loads(-3500 - 3500 * g, 14000 * g, 0, -20000 * g, 0, 25000 * g));
    max_err = vehaero::test::max_finite(max_err, std::abs(model.state().U - 25.1));
  }
  INFO("max |U - 25.1| = " << max_err);
  // PI loop at omega_n = 4 rad/s: a drag change d F reaches at most about dF / (4 e m) + the Vr term.
  CHECK(max_err < 0.05);
  CHECK(std::abs(model.state().Y) > 0.5);  // the gust did push the truck aside
}
