// The strip model (aero/strip_model.hpp, coupler/strip_aero_model.hpp): one slice is the
// quasi-steady model exactly; a slice's lag reproduces the step response it was identified from;
// the sectional table and the slices.
#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>

#include "test_support.hpp"
#include "vehaero/aero/sectional_loads.hpp"
#include "vehaero/aero/strip_model.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/coupler/coupled_run.hpp"
#include "vehaero/coupler/quasi_steady_model.hpp"
#include "vehaero/coupler/strip_aero_model.hpp"
#include "vehaero/coupler/truck_vehicle_model.hpp"

using namespace vehaero;
using namespace vehaero::coupler;
using Catch::Approx;

namespace {
const vehicle::MagicFormulaTyreModel& truck_tyre() {
  static const auto tyre = vehicle::MagicFormulaTyreModel::from_tir(
      (test::reference_dir() / "truck_315_80R22.5_pac2002.tir").string());
  return *tyre;
}

aero::AeroCoefficientTable provisional_table() {
  return aero::AeroCoefficientTable::from_file(
      (test::source_dir() / "examples" / "crosswind_truck" / "truck_coefficients_provisional.csv").string());
}

aero::CrosswindProfile paper_wind(double ramp_length) {
  aero::CrosswindProfile::Parameters w;
  w.start_X = 20;
  w.length = 50;
  w.max_speed = 25.1;
  w.ramp_length = ramp_length;
  return aero::CrosswindProfile(w);
}

aero::QuasiSteadyAerodynamics::Parameters paper_reference() {
  aero::QuasiSteadyAerodynamics::Parameters p;
  p.reference = {2.54 * 3.75, aero::ReferenceGeometry::paper_length(2.8, 3.4, 4.7)};
  return p;
}

// A crosswind that switches on everywhere at once at t = t_on (a step in time at every slice).
class SwitchedWind final : public aero::GustShape {
 public:
  SwitchedWind(double t_on, double speed) : t_on_(t_on), speed_(speed) {}
  double velocity(double, double t) const override { return t >= t_on_ ? speed_ : 0.0; }
  std::string name() const override { return "switched"; }

 private:
  double t_on_, speed_;
};

vehicle::TruckModel make_truck(AerodynamicModel& aero) {
  vehicle::TruckModel truck(vehicle::TruckParameters{}, truck_tyre());
  truck.reset(truck.straight_running());
  aero.initialize(truck.motion());
  truck.reset(truck.straight_running(), aero.loads());
  truck.trim_speed_control(aero.loads());
  return truck;
}
}  // namespace

TEST_CASE("a single slice at the CG without lag is the quasi-steady model exactly", "[strip]") {
  // Coupled with the truck and its driver through the paper's gust (yaw, yaw rate and side slip
  // all non-zero): the same loads and the same vehicle states, bit for bit, at every step.
  for (double ramp : {0.0, 20.0}) {
    QuasiSteadyAeroModel qs(
        aero::QuasiSteadyAerodynamics(provisional_table(), paper_wind(ramp), paper_reference()));
    StripAeroModel strip(aero::StripAerodynamics({{0.0, provisional_table(), 0.0}},
                                                 std::make_shared<aero::StepGust>(paper_wind(ramp)),
                                                 paper_reference()));
    TruckVehicleModel truck_qs(make_truck(qs)), truck_strip(make_truck(strip));
    CoupledRun run_qs(qs, truck_qs, {1e-3, 5.0}), run_strip(strip, truck_strip, {1e-3, 5.0});
    run_qs.initialize();
    run_strip.initialize();
    long mismatches = 0;
    double largest_yaw_rate = 0;
    while (run_qs.ongoing()) {
      run_qs.step();
      run_strip.step();
      const AeroLoads a = qs.loads(), b = strip.loads();
      for (int c = 0; c < 3; ++c)
        if (a.force[c] != b.force[c] || a.moment[c] != b.moment[c]) ++mismatches;
      const auto& sa = truck_qs.truck().state();
      const auto& sb = truck_strip.truck().state();
      if (sa.Y != sb.Y || sa.yaw != sb.yaw || sa.yaw_rate != sb.yaw_rate || sa.A != sb.A) ++mismatches;
      largest_yaw_rate = std::max(largest_yaw_rate, std::abs(sa.yaw_rate));
    }
    CHECK(mismatches == 0);
    CHECK(run_strip.steps() == 5000);
    CHECK(largest_yaw_rate > 0.01);  // the run did exercise yaw (rad/s)
    CHECK(std::abs(truck_qs.truck().state().Y) > 0.1);
  }
}

TEST_CASE("a slice's lag reproduces the step response it was identified from", "[strip]") {
  // The truth: a first-order response with lag length d = 7.3 m to a step of the steady load at
  // t = 0.5 s at constant relative speed (the slice's sampled exponential). The identification
  // must find d, and the model driven by a crosswind switched on at that time must reproduce the
  // response with the identified lag.
  const double d_true = 7.3, dt = 2e-3, t_on = 0.5, U = 25.1, Vcw = 20.0;
  aero::StripAerodynamics lagged({{-3.0, provisional_table(), d_true}},
                                 std::make_shared<SwitchedWind>(t_on, Vcw), paper_reference());
  VehicleMotion m;
  m.U = U;
  const double S0 = lagged.steady(m)[0].steady.force.y();
  m.time = t_on;
  const auto on = lagged.steady(m)[0];
  const double S1 = on.steady.force.y(), VR = on.air.speed;
  REQUIRE(std::abs(S1 - S0) > 1e4);  // a real step (N)
  std::vector<double> t, steady, speed, target;
  for (int i = 0; i <= 1000; ++i) {
    const double ti = i * dt;
    t.push_back(ti);
    const bool after = ti >= t_on - 1e-12;
    steady.push_back(after ? S1 : S0);
    speed.push_back(after ? VR : U);
    // The step is taken over the step that ends at t_on (the new steady value held over it).
    target.push_back(after ? S1 + (S0 - S1) * std::exp(-(ti - (t_on - dt)) * VR / d_true) : S0);
  }
  const aero::LagFit fit = aero::identify_lag_length(t, steady, speed, target, 0.0, 2.0, 30.0);
  // The target is the model's own discrete response, so the fit is exact up to the golden-section
  // tolerance (1e-9 of the range) and the flatness of the residual near its minimum.
  CHECK(fit.lag_length == Approx(d_true).epsilon(1e-6));
  CHECK(fit.rms_residual < 1e-6 * std::abs(S1 - S0));
  CHECK(fit.rms_without_lag > 0.05 * std::abs(S1 - S0));

  StripAeroModel model(aero::StripAerodynamics({{-3.0, provisional_table(), fit.lag_length}},
                                               std::make_shared<SwitchedWind>(t_on, Vcw), paper_reference()));
  m = VehicleMotion{};
  m.U = U;
  model.initialize(m);
  double worst = 0;
  for (int i = 1; i <= 1000; ++i) {
    m.time = i * dt;
    m.X = U * m.time;
    model.advance(m, dt);
    worst = std::max(worst, std::abs(model.slice_loads()[0].force.y() - target[static_cast<std::size_t>(i)]));
  }
  // Differences: d identified to ~1e-6 relative moves the exponential by < 1e-6 of the step.
  CHECK(worst < 1e-5 * std::abs(S1 - S0));
  CHECK(std::isfinite(worst));
}

TEST_CASE("each slice sees the wind at its own station and moves with the yaw rate", "[strip]") {
  // A sharp edge at X = 20 m; the truck's CG at X = 18 m: the front slice (station +3 m) is in the
  // wind, the rear one (-3 m) is not.
  const auto table = provisional_table();
  aero::StripAerodynamics strip({{3.0, table, 0.0}, {-3.0, table, 0.0}},
                                std::make_shared<aero::StepGust>(paper_wind(0.0)), paper_reference());
  VehicleMotion m;
  m.U = 25.1;
  m.X = 18.0;
  const auto s = strip.steady(m);
  CHECK(s[0].crosswind == 25.1);
  CHECK(s[1].crosswind == 0.0);
  CHECK(s[0].air.beta_w == Approx(std::atan2(25.1, 25.1)).epsilon(1e-14));
  CHECK(s[0].steady.force.y() > 0);
  CHECK(s[1].steady.force.y() == 0.0);  // beta 0: an odd fit is zero
  // Yaw rate: the front moves left (+y) at r * 3 m, the rear right.
  m.X = 0;
  m.yaw_rate = 0.1;
  const auto r = strip.steady(m);
  CHECK(r[0].air.v == Approx(-0.3).epsilon(1e-14));
  CHECK(r[1].air.v == Approx(0.3).epsilon(1e-14));
}

TEST_CASE("lag identification refuses what it cannot fit", "[strip]") {
  std::vector<double> t = {0, 1, 2, 3}, s = {0, 1, 1, 1}, v = {25, 25, 25, 25}, y = {0, 0.5, 0.75, 0.9};
  CHECK(aero::identify_lag_length(t, s, v, y, 0, 3, 100).lag_length > 0);
  std::vector<double> bad = y;
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(aero::identify_lag_length(t, s, v, bad, 0, 3, 100), Error);
  CHECK_THROWS_AS(aero::identify_lag_length(t, s, v, y, 5, 6, 100), Error);
  CHECK_THROWS_AS(
      aero::StripAerodynamics({{0.0, provisional_table(), -1.0}},
                              std::make_shared<aero::StepGust>(paper_wind(0.0)), paper_reference()),
      Error);
}

TEST_CASE("slices and the sectional table", "[strip]") {
  const auto s = aero::VehicleSlices::uniform(4.3, -7.7, 6);
  REQUIRE(s.count() == 6);
  CHECK(s.slice_of(4.3) == 0);
  CHECK(s.slice_of(5.0) == 0);
  CHECK(s.slice_of(2.31) == 0);
  CHECK(s.slice_of(2.29) == 1);
  CHECK(s.slice_of(-7.7) == 5);
  CHECK(s.slice_of(-9.0) == 5);
  CHECK(s.centre(0) == Approx(3.3).epsilon(1e-14));
  // Round trip of the table: two slices, three angles.
  std::vector<std::vector<aero::SweepPoint>> sections;
  for (double deg : {0.0, 10.0, 20.0}) {
    std::vector<aero::SweepPoint> angle(2);
    for (int k = 0; k < 2; ++k) {
      angle[static_cast<std::size_t>(k)].beta = deg * 3.14159265358979323846 / 180;
      angle[static_cast<std::size_t>(k)].value.value = {0.1 * k,     deg / 10 + k, 0.2,
                                                        -0.01 * deg, 0.03,         0.5 - k};
      angle[static_cast<std::size_t>(k)].mean_loads.force = Vec3(1, 2 + k, 3);
    }
    sections.push_back(angle);
  }
  const auto two = aero::VehicleSlices::uniform(1.0, -1.0, 2);
  const std::string path = (test::scratch_dir("strip_sections") / "sections.csv").string();
  aero::write_sectional_table(path, two, sections, {9.525, 6.85}, {"test"});
  const aero::SectionalTable t = aero::read_sectional_table(path);
  CHECK(t.slices.edges == two.edges);
  CHECK(t.reference.area == 9.525);
  REQUIRE(t.points.size() == 2);
  CHECK(t.points[1].beta.size() == 3);
  CHECK(t.points[1].coefficient[1][2] == 3.0);
  REQUIRE(t.sections.size() == 3);
  CHECK(t.sections[2][1].mean_loads.force.y() == 3.0);
}

TEST_CASE("a slice's wind window and lag are identified back from a response they made", "[strip]") {
  // The truth: slice -3 m with a wind window of 6 m and a lag length of 2 m driven through the
  // paper's gust with 20 m cosine edges at constant speed. The identification (windows every 0.5 m)
  // must find both, and without a window the fit must be clearly worse.
  const auto wind = std::make_shared<aero::StepGust>(paper_wind(20.0));
  aero::StripAerodynamics truth({{-3.0, provisional_table(), 2.0, 6.0}}, wind, paper_reference());
  StripAeroModel model(truth);
  std::vector<VehicleMotion> motions;
  std::vector<double> target;
  VehicleMotion m;
  m.U = 25.1;
  const double dt = 2e-3;
  model.initialize(m);
  motions.push_back(m);
  target.push_back(model.slice_loads()[0].force.y());
  for (int i = 1; i <= 2000; ++i) {
    m.time = i * dt;
    m.X = m.U * m.time;
    model.advance(m, dt);
    motions.push_back(m);
    target.push_back(model.slice_loads()[0].force.y());
  }
  const aero::StripAerodynamics blank = truth.with_wind_window(0, 0.0);
  const aero::SliceFit fit =
      aero::identify_slice_response(blank, 0, motions, target, 0.0, 4.0, 20.0, 0.5, 20.0);
  CHECK(fit.wind_window == 6.0);
  // The lag found at the true window: as exact as in the step test (the target is the model's own).
  CHECK(fit.lag.lag_length == Approx(2.0).epsilon(1e-5));
  const double peak = *std::max_element(target.begin(), target.end());
  CHECK(fit.lag.rms_residual < 1e-6 * peak);
  CHECK(fit.rms_point_wind > 1e-3 * peak);
  // A window over a uniform wind changes nothing.
  aero::StripAerodynamics wide({{0.0, provisional_table(), 0.0, 5.0}},
                               std::make_shared<SwitchedWind>(0.0, 20.0), paper_reference());
  aero::StripAerodynamics point({{0.0, provisional_table(), 0.0, 0.0}},
                                std::make_shared<SwitchedWind>(0.0, 20.0), paper_reference());
  m.time = 1.0;
  CHECK(wide.steady(m)[0].crosswind == point.steady(m)[0].crosswind);
}
