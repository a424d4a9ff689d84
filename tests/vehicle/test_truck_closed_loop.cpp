#include <algorithm>
#include <cmath>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>

#include "error_norms.hpp"
#include "vehicle_test_support.hpp"

using namespace vehaero::vehicle;
namespace vt = vehaero::test;

TEST_CASE("the driver brings a laterally displaced truck back to the course", "[vehicle][driver]") {
  TruckParameters p;
  TruckModel model(p, vt::truck_tyre());
  TruckState s = model.straight_running();
  s.Y = 1.0;  // 1 m left of the course
  model.reset(s);
  model.trim_speed_control({});
  REQUIRE(model.driver().active());            // |eps| = 1 m > 0.5 m at once
  CHECK(model.driver().steering_force() < 0);  // left of the course: steer right
  const double dt = 0.01;
  double first_peak = 0, late_peak = 0, min_Y = 1e9;
  for (int i = 1; i <= 12000; ++i) {
    model.step(dt, {});
    const double t = i * dt, Y = model.state().Y;
    if (t < 40) first_peak = vehaero::test::max_finite(first_peak, std::abs(Y));
    if (t > 80) late_peak = vehaero::test::max_finite(late_peak, std::abs(Y));
    min_Y = std::min(min_Y, Y);
  }
  INFO("max |Y| in first 40 s " << first_peak << ", after 80 s " << late_peak << ", min Y " << min_Y);
  // Measured 5.4e-4 m after 80 s (the closed loop's decay from 1 m); 4x that for small changes of
  // the tyre or driver arithmetic. A driver that only halves the offset leaves ~0.1 m or more.
  CHECK(late_peak < 2e-3);
  CHECK(min_Y < 0.5);  // it did move back towards Y = 0
  CHECK(std::abs(model.state().yaw) < 0.01);
}

TEST_CASE("without the driver (hands off) the offset truck stays offset", "[vehicle][driver]") {
  TruckParameters p;
  p.driver.enabled = false;
  TruckModel model(p, vt::truck_tyre());
  TruckState s = model.straight_running();
  s.Y = 1.0;
  model.reset(s);
  for (int i = 0; i < 2000; ++i) model.step(0.01, {});
  // Nothing pushes it: a symmetric truck on a straight course keeps Y (the driver is what corrects).
  CHECK(model.state().Y == 1.0);
  CHECK(model.report().driver_force == 0.0);
}

TEST_CASE("the driver's force is held between its samples during a run", "[vehicle][driver]") {
  TruckParameters p;
  TruckModel model(p, vt::truck_tyre());
  TruckState s = model.straight_running();
  s.Y = -0.8;
  model.reset(s);
  double held = model.report().driver_force;
  CHECK(held > 0);  // right of the course: steer left
  const double t_a = model.driver().activation_time();
  const double dt = 0.007;  // sample instants do not fall on step ends
  for (int i = 0; i < 600; ++i) {
    const double before = model.state().time;
    model.step(dt, {});
    const double t = model.state().time;
    // A new sample only in the step whose end first reaches t_a + k T_r.
    const bool crossed = std::floor((t - t_a) / 0.6 + 1e-9) > std::floor((before - t_a) / 0.6 + 1e-9);
    if (!crossed) CHECK(model.report().driver_force == held);
    held = model.report().driver_force;
  }
}

TEST_CASE("output columns and values for the time-series writer", "[vehicle]") {
  TruckModel model(TruckParameters{}, vt::truck_tyre());
  TruckState s = model.straight_running();
  s.Y = 0.7;
  s.yaw = 0.01;
  model.reset(s);
  vehaero::AeroLoads L;
  L.force = vehaero::Vec3(-3000, 8000, -1000);
  L.moment = vehaero::Vec3(-9000, 500, 12000);
  model.step(0.01, L);
  const auto names = TruckModel::output_columns();
  const auto values = model.output_values();
  REQUIRE(names.size() == values.size());
  REQUIRE(names.size() == 23 + 6 * 6);
  const auto value_of = [&](const std::string& n) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return values[i];
    FAIL("no column " << n);
    return 0.0;
  };
  CHECK(value_of("t_s") == model.state().time);
  CHECK(value_of("Y_m") == model.state().Y);
  CHECK_THAT(value_of("yaw_deg"), Catch::Matchers::WithinRel(model.state().yaw * 180 / M_PI, 1e-15));
  CHECK(value_of("ay_earth_m_s2") == model.motion().ay_earth);
  CHECK(value_of("driver_force_N") == model.driver().steering_force());
  CHECK(value_of("driver_active") == 1.0);
  CHECK(value_of("aero_Mz_Nm") == 12000.0);
  CHECK(value_of("tyre_3r_Fz_N") == model.wheels()[5].Fz);
  CHECK(value_of("tyre_1l_Mz_Nm") == model.wheels()[0].Mz);
}

TEST_CASE("signs: a wind towards +Y pushes the truck left and the driver steers right", "[vehicle][driver]") {
  TruckModel model(TruckParameters{}, vt::truck_tyre());
  model.reset(model.straight_running());
  vehaero::AeroLoads gust;
  gust.force = vehaero::Vec3(0, 10000, 0);        // crosswind from the right blows towards +Y
  gust.moment = vehaero::Vec3(-12000, 0, 15000);  // centre of pressure above and ahead of the CG
  double min_force = 0, min_A = 0;
  for (int i = 0; i < 600; ++i) {
    model.step(0.005, i < 400 ? gust : vehaero::AeroLoads{});
    min_force = std::min(min_force, model.report().driver_force);
    min_A = std::min(min_A, model.state().A);
  }
  CHECK(model.state().Y > 0.5);
  CHECK(model.state().yaw > 0);  // the yaw moment turns the nose to the left (downwind)
  REQUIRE(model.driver().active());
  CHECK(min_force < 0);  // the driver steers right, against the drift
  CHECK(min_A < 0);
  vehaero::AeroLoads bad;
  bad.force.x() = std::nan("");
  CHECK_THROWS_AS(model.step(0.005, bad), vehaero::Error);
  CHECK_THROWS_AS(model.step(0.0, {}), vehaero::Error);
}
