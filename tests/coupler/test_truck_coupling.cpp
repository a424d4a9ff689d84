// The truck of the vehicle module on the vehicle side of CoupledRun.
#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>

#include <cmath>

#include "error_norms.hpp"
#include "test_support.hpp"
#include "vehaero/coupler/coupled_run.hpp"
#include "vehaero/coupler/quasi_steady_model.hpp"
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

vehicle::TruckModel make_truck(const AeroLoads& initial_loads) {
  vehicle::TruckModel truck(vehicle::TruckParameters{}, truck_tyre());
  truck.reset(truck.straight_running(), initial_loads);
  truck.trim_speed_control(initial_loads);
  return truck;
}

aero::QuasiSteadyAerodynamics provisional_model(double wind_start_X) {
  const auto table = aero::AeroCoefficientTable::from_file(
      (test::source_dir() / "examples" / "crosswind_truck" / "truck_coefficients_provisional.csv").string());
  aero::CrosswindProfile::Parameters w;
  w.start_X = wind_start_X;
  w.length = 50;
  w.max_speed = 25.1;
  aero::QuasiSteadyAerodynamics::Parameters p;
  p.reference = {2.54 * 3.75, aero::ReferenceGeometry::paper_length(2.8, 3.4, 4.7)};
  return aero::QuasiSteadyAerodynamics(table, aero::CrosswindProfile(w), p);
}
}  // namespace

TEST_CASE("constant loads through the coupler reproduce the truck alone", "[coupler][vehicle]") {
  AeroLoads loads;
  loads.force = Vec3(-4000, 8000, 1000);
  loads.moment = Vec3(-5000, -1000, -6000);
  TruckVehicleModel coupled(make_truck(loads));
  auto alone = make_truck(loads);
  ConstantLoads aero(loads);
  CoupledRun run(aero, coupled, {1e-3, 0.5});
  run.run();
  for (int n = 0; n < 500; ++n) alone.step(1e-3, loads);
  // The same operations in the same order: bit-identical states.
  const auto& a = coupled.truck().state();
  const auto& b = alone.state();
  CHECK(run.steps() == 500);
  CHECK(a.time == Approx(b.time).epsilon(1e-14));
  CHECK(a.X == b.X);
  CHECK(a.Y == b.Y);
  CHECK(a.yaw == b.yaw);
  CHECK(a.V == b.V);
  CHECK(a.yaw_rate == b.yaw_rate);
  CHECK(a.A == b.A);
  CHECK(a.Y > 0.01);  // the side force towards +Y did move the truck (the check is not vacuous)
}

TEST_CASE("quasi-steady aerodynamics without wind: the truck keeps its course and speed", "[coupler][aero]") {
  QuasiSteadyAeroModel aero(provisional_model(1e6));  // wind region far away
  const auto loads0 =
      aero.model().evaluate(vehicle::TruckModel(vehicle::TruckParameters{}, truck_tyre()).motion()).loads;
  TruckVehicleModel vehicle(make_truck(loads0));
  CoupledRun run(aero, vehicle, {1e-3, 1.0});
  run.run();
  const auto& s = vehicle.truck().state();
  // Mirror symmetry: no lateral force anywhere, so Y, psi stay zero to round-off; the speed
  // controller was trimmed for the drag, so U stays at 25.1 m/s (1e-6: the controller's response
  // to round-off only).
  CHECK(std::abs(s.Y) < 1e-12);
  CHECK(std::abs(s.yaw) < 1e-12);
  CHECK(s.U == Approx(25.1).margin(1e-6));
  CHECK(s.X == Approx(25.1).margin(1e-5));
  CHECK(aero.state().air.beta_w == 0.0);
  CHECK(aero.state().loads.force.x() < 0);  // drag
}

TEST_CASE("quasi-steady crosswind pushes the truck to the leeward side", "[coupler][aero]") {
  QuasiSteadyAeroModel aero(provisional_model(-10));  // truck starts inside the wind region [-10, 40] m
  vehicle::TruckModel probe(vehicle::TruckParameters{}, truck_tyre());
  const auto loads0 = aero.model().evaluate(probe.motion()).loads;
  TruckVehicleModel vehicle(make_truck(loads0));
  double max_beta = 0;
  CoupledRun run(aero, vehicle, {1e-3, 1.0});
  run.add_observer(
      [&](const StepRecord&) { max_beta = vehaero::test::max_finite(max_beta, aero.state().air.beta_w); });
  run.run();
  CHECK(max_beta == Approx(0.7853981633974483).margin(2e-2));  // about 45 deg: V_CW,max = U
  CHECK(vehicle.truck().state().Y > 0.1);                      // drifted towards +Y
  CHECK(aero.state().loads.force.y() > 0);
}
