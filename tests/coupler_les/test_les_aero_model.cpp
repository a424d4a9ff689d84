// The LES as the aerodynamic side of CoupledRun, with the truck of the vehicle module on the other
// side, on a tiny truck-in-duct mesh with a crosswind on the windward wall from the start: loads
// finite and rotated by -psi into body axes, the same on 1 and 2 ranks, and a run continued from
// saved states equal to the uninterrupted one bit for bit.
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <sstream>

#include "test_support.hpp"
#include "vehaero/aero/traversing_gust.hpp"
#include "vehaero/coupler/coupled_run.hpp"
#include "vehaero/coupler/les_aero_model.hpp"
#include "vehaero/coupler/truck_vehicle_model.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"
#include "vehaero/vehicle/truck_model.hpp"

using namespace vehaero;
using namespace vehaero::coupler;

namespace {

const vehicle::MagicFormulaTyreModel& truck_tyre() {
  static const auto tyre = vehicle::MagicFormulaTyreModel::from_tir(
      (test::reference_dir() / "truck_315_80R22.5_pac2002.tir").string());
  return *tyre;
}

TruckVehicleModel make_vehicle() {
  vehicle::TruckModel truck(vehicle::TruckParameters{}, truck_tyre());
  truck.reset(truck.straight_running(), {});
  truck.trim_speed_control({});
  return TruckVehicleModel(std::move(truck));
}

const mesh::Mesh& tiny_truck() {
  static const mesh::Mesh m = [] {
    mesh::TruckInDuctOptions o;
    o.elements = mesh::TruckMeshElements::hexa;
    o.spacing.size = 0.3;
    return mesh::make_truck_in_duct(o).mesh;
  }();
  return m;
}

// The paper's boundary conditions; the crosswind covers the whole road (the truck is in it from the
// start, so that it yaws within a few steps).
flow::FlowSettings truck_settings(const std::shared_ptr<CgTrack>& track) {
  flow::FlowSettings s;
  s.density = 1.2;
  s.kinematic_viscosity = 1.5e-5;
  s.pressure.rtol = 1e-10;
  aero::CrosswindProfile::Parameters w;
  w.start_X = -1000;
  w.length = 3000;
  w.max_speed = 25.1;
  const auto gust = std::make_shared<aero::StepGust>(aero::CrosswindProfile(w));
  const auto wind = aero::gust_inlet_velocity(gust, [track](Real t) { return track->position(t); });
  s.boundary["inlet"] = flow::BoundaryCondition::velocity_inlet(wind);
  s.boundary["side_windward"] = flow::BoundaryCondition::velocity_inlet(wind);
  s.boundary["outlet"] = flow::BoundaryCondition::outlet();
  for (const char* p : {"side_leeward", "top", "bottom"})
    s.boundary[p] = flow::BoundaryCondition::free_slip();
  s.boundary["vehicle"] = flow::BoundaryCondition::no_slip();
  return s;
}

struct Coupled {
  std::shared_ptr<CgTrack> track = std::make_shared<CgTrack>();
  LesAerodynamicModel aero;
  TruckVehicleModel vehicle;
  explicit Coupled(const Communicator& comm, const LesAeroOptions& options = {})
      : aero(tiny_truck(), truck_settings(track), options, comm, track), vehicle(make_vehicle()) {}
};

constexpr double kDt = 5e-3;

bool finite(const AeroLoads& l) {
  return l.force.allFinite() && l.moment.allFinite();
}

}  // namespace

TEST_CASE("the LES model through CoupledRun: finite loads in body axes, 1 rank = 2 ranks",
          "[coupler][les][mpi]") {
  const Communicator world = Communicator::world();
  Coupled par(world);
  CoupledRun run(par.aero, par.vehicle, {kDt, 12 * kDt});
  run.initialize();
  while (run.ongoing()) {
    run.step();
    const AeroLoads& body = par.aero.loads();
    REQUIRE(finite(body));
    // Body axes = the fluid frame's axes turned by -psi.
    const AeroLoads expected =
        aero::fluid_to_body_axes(par.aero.loads_fluid_axes(), par.vehicle.motion().yaw);
    CHECK((body.force - expected.force).norm() == 0.0);
    CHECK((body.moment - expected.moment).norm() == 0.0);
  }
  const AeroLoads l = par.aero.loads_fluid_axes();
  // The truck is pushed back by the relative wind and to +y by the crosswind; it starts to yaw.
  CHECK(l.force[0] < 0);
  CHECK(l.force[1] > 0);
  CHECK(std::abs(par.vehicle.motion().yaw) > 0);
  CHECK(std::abs(par.aero.last_report().max_divergence) < 1e-6);

  // The same on this rank alone (the serial reference): partition and preconditioner differ, the
  // pressure is converged to 1e-10, so the loads agree to about that relative to their size.
  Coupled ser(Communicator::self());
  CoupledRun serial(ser.aero, ser.vehicle, {kDt, 12 * kDt});
  serial.run();
  const AeroLoads s = ser.aero.loads_fluid_axes();
  const Real scale = s.force.norm();
  INFO("force " << l.force.transpose() << " serial " << s.force.transpose());
  CHECK((l.force - s.force).norm() <= 1e-7 * scale);
  CHECK((l.moment - s.moment).norm() <= 1e-7 * scale * 12.0);  // moments ~ force x truck length
  CHECK(std::abs(par.vehicle.motion().yaw - ser.vehicle.motion().yaw) <=
        1e-9 * std::abs(ser.vehicle.motion().yaw));
}

TEST_CASE("a coupled LES run continued from saved states equals the uninterrupted run bit for bit",
          "[coupler][les][mpi]") {
  const Communicator world = Communicator::world();
  Coupled whole(world);
  CoupledRun a(whole.aero, whole.vehicle, {kDt, 10 * kDt});
  a.run();

  Coupled first(world);
  CoupledRun b(first.aero, first.vehicle, {kDt, 5 * kDt});
  b.run();
  std::stringstream saved_aero, saved_vehicle;  // what the checkpoint files hold
  first.aero.save_state(saved_aero);
  first.vehicle.save_state(saved_vehicle);

  // Fresh models restored from the saved states continue.
  Coupled second(world);
  second.vehicle.restore_state(saved_vehicle);
  CoupledRun c(second.aero, second.vehicle, {kDt, 10 * kDt});
  c.initialize();
  second.aero.restore_state(saved_aero);
  while (c.ongoing()) c.step();

  const AeroLoads la = whole.aero.loads(), lc = second.aero.loads();
  CHECK(la.force == lc.force);
  CHECK(la.moment == lc.moment);
  const VehicleMotion ma = whole.vehicle.motion(), mc = second.vehicle.motion();
  CHECK(ma.yaw == mc.yaw);
  CHECK(ma.Y == mc.Y);
  CHECK(whole.aero.state().mesh_positions == second.aero.state().mesh_positions);
  CHECK(std::abs(ma.yaw) > 0);  // the mesh moved, so lost positions would show
}

TEST_CASE("the loads of the vehicle's slices add up to the vehicle's, the mesh yawing",
          "[coupler][les][mpi]") {
  LesAeroOptions options;
  options.slices = aero::VehicleSlices::uniform(4.3, -7.7, 6);  // the default truck's front and rear
  Coupled c(Communicator::world(), options);
  CoupledRun run(c.aero, c.vehicle, {kDt, 12 * kDt});
  run.initialize();
  while (run.ongoing()) {
    run.step();
    const auto& sections = c.aero.sectional_loads();
    REQUIRE(sections.size() == 6);
    AeroLoads sum;
    int loaded = 0;
    for (const auto& l : sections) {
      REQUIRE(finite(l));
      sum.force += l.force;
      sum.moment += l.moment;
      if (std::abs(l.force.y()) > 1e-3 * std::abs(c.aero.loads().force.y())) ++loaded;
    }
    // Each surface node is in exactly one slice: the sums differ from the whole by the order of the
    // additions only (round-off of the largest nodal terms, far below 1e-10 of the load).
    const AeroLoads& whole = c.aero.loads();
    CHECK((sum.force - whole.force).norm() <= 1e-10 * whole.force.norm());
    CHECK((sum.moment - whole.moment).norm() <= 1e-10 * whole.force.norm() * 12.0);
    CHECK(loaded >= 3);  // the side force is spread along the truck, not in one slice
  }
  CHECK(std::abs(c.vehicle.motion().yaw) > 0);
}
