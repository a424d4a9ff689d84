// The C API (vehaero/capi/vehaero.h) against the C++ library it wraps: the quasi-steady coupling and
// the LES model give the C++ results bit for bit; bad input and misuse give status codes and
// messages naming the file, key or argument, never an exception.
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_support.hpp"
#include "vehaero/aero/coefficient_table.hpp"
#include "vehaero/capi/vehaero.h"
#include "vehaero/coupler/coupled_run.hpp"
#include "vehaero/coupler/crosswind_case.hpp"
#include "vehaero/coupler/quasi_steady_case.hpp"
#include "vehaero/coupler/quasi_steady_model.hpp"
#include "vehaero/coupler/truck_vehicle_model.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::ContainsSubstring;

namespace {

const fs::path source_dir = VEHAERO_SOURCE_DIR;
const std::string vehicle_file = (source_dir / "examples/vehicles/truck_9t.toml").string();
const std::string qs_case = (source_dir / "examples/crosswind_truck/quasi_steady.toml").string();
const std::string les_case = (source_dir / "tests/crosswind_app/tiny_coupled.toml").string();

/// vehaero_initialize() for the test's scope; here it borrows the test main's Environment.
struct CApiSession {
  CApiSession() { REQUIRE(vehaero_initialize(nullptr, nullptr) == VEHAERO_OK); }
  ~CApiSession() { vehaero_finalize(); }
};

vehaero::VehicleMotion to_cpp(const vehaero_motion& m) {
  vehaero::VehicleMotion v;
  v.time = m.time;
  v.X = m.X;
  v.Y = m.Y;
  v.yaw = m.yaw;
  v.U = m.U;
  v.V = m.V;
  v.yaw_rate = m.yaw_rate;
  v.ax_earth = m.ax_earth;
  v.ay_earth = m.ay_earth;
  v.yaw_acceleration = m.yaw_acceleration;
  return v;
}

}  // namespace

TEST_CASE("C API: the quasi-steady coupling is CoupledRun's, bit for bit", "[capi]") {
  CApiSession session;
  // 2 s: the truck enters the crosswind at t = 0.80 s, so the driver, the tyres' lateral forces and
  // the yaw all take part.
  const double duration = 2.0, dt = 1e-3;

  // The C++ reference: the set-up of vehaero-quasi-steady and CoupledRun.
  using namespace vehaero;
  const coupler::QuasiSteadyCase c = coupler::read_quasi_steady_case(qs_case);
  const auto table = aero::AeroCoefficientTable::from_file(c.coefficient_file, c.degrees);
  coupler::QuasiSteadyAeroModel ref_aero(aero::QuasiSteadyAerodynamics(table, c.wind, c.aero));
  vehicle::TruckModel truck(c.truck, *vehicle::make_tyre_model(c.truck.tyres));
  vehicle::TruckState start = truck.straight_running();
  truck.reset(start);
  const AeroLoads loads0 = ref_aero.model().evaluate(truck.motion()).loads;
  truck.reset(start, loads0);
  truck.trim_speed_control(loads0);
  coupler::TruckVehicleModel ref_vehicle(std::move(truck));
  coupler::CoupledRun run(ref_aero, ref_vehicle, {dt, duration});
  run.run();

  // The same through the C API, with the loop of examples/c_coupling/couple.c.
  vehaero_vehicle* vehicle = nullptr;
  vehaero_aero_model* model = nullptr;
  REQUIRE(vehaero_vehicle_create(vehicle_file.c_str(), 0.0, &vehicle) == VEHAERO_OK);
  REQUIRE(vehaero_aero_create_quasi_steady(qs_case.c_str(), &model) == VEHAERO_OK);
  vehaero_motion motion;
  vehaero_loads loads;
  REQUIRE(vehaero_vehicle_motion(vehicle, &motion) == VEHAERO_OK);
  REQUIRE(vehaero_aero_initialize(model, &motion) == VEHAERO_OK);
  REQUIRE(vehaero_aero_loads(model, &loads) == VEHAERO_OK);
  REQUIRE(vehaero_vehicle_trim(vehicle, &loads) == VEHAERO_OK);
  REQUIRE(vehaero_vehicle_motion(vehicle, &motion) == VEHAERO_OK);
  REQUIRE(vehaero_aero_initialize(model, &motion) == VEHAERO_OK);
  double max_dt = 0;
  REQUIRE(vehaero_aero_max_time_step(model, &max_dt) == VEHAERO_OK);
  CHECK(std::isinf(max_dt));  // the quasi-steady model has no step limit
  long steps = 0;
  while (motion.time < duration - 1e-9 * dt) {
    const double step = std::min(dt, duration - motion.time);
    REQUIRE(vehaero_aero_loads(model, &loads) == VEHAERO_OK);
    REQUIRE(vehaero_vehicle_advance(vehicle, step, &loads) == VEHAERO_OK);
    REQUIRE(vehaero_vehicle_motion(vehicle, &motion) == VEHAERO_OK);
    REQUIRE(vehaero_aero_advance(model, &motion, step) == VEHAERO_OK);
    ++steps;
  }
  REQUIRE(vehaero_aero_loads(model, &loads) == VEHAERO_OK);
  double A = 0, delta = 0;
  REQUIRE(vehaero_vehicle_steering(vehicle, &A, &delta) == VEHAERO_OK);

  const VehicleMotion m = ref_vehicle.motion();
  const AeroLoads l = ref_aero.loads();
  CHECK(steps == run.steps());
  CHECK(motion.X == m.X);
  CHECK(motion.Y == m.Y);
  CHECK(motion.yaw == m.yaw);
  CHECK(motion.yaw_rate == m.yaw_rate);
  CHECK(motion.V == m.V);
  CHECK(loads.force[1] == l.force.y());
  CHECK(loads.moment[2] == l.moment.z());
  CHECK(A == ref_vehicle.truck().state().A);
  CHECK(delta == ref_vehicle.truck().report().delta);
  // Not a trivial agreement: the crosswind has pushed the truck sideways and yawed it.
  CHECK(std::abs(m.Y) > 0.05);
  CHECK(std::abs(l.force.y()) > 1e4);

  vehaero_aero_destroy(model);
  vehaero_vehicle_destroy(vehicle);
}

TEST_CASE("C API: the LES model of a crosswind case is LesAerodynamicModel's, bit for bit", "[capi]") {
  CApiSession session;
  using namespace vehaero;
  vehaero_aero_model* model = nullptr;
  REQUIRE(vehaero_aero_create_les(les_case.c_str(), &model) == VEHAERO_OK);
  coupler::CrosswindAeroModel ref =
      coupler::make_crosswind_aero_model(coupler::read_crosswind_case(les_case), Communicator::world());
  // A prescribed motion: the truck at 25 m/s, yawing at 0.05 rad/s (so the mesh moves as well).
  vehaero_motion motion{};
  motion.U = 25.0;
  motion.yaw_rate = 0.05;
  REQUIRE(vehaero_aero_initialize(model, &motion) == VEHAERO_OK);
  ref.model->initialize(to_cpp(motion));
  vehaero_loads loads;
  for (int step = 0; step < 3; ++step) {
    double dt = 0;
    REQUIRE(vehaero_aero_max_time_step(model, &dt) == VEHAERO_OK);
    REQUIRE(dt == ref.model->max_time_step());
    dt = std::min(dt, 0.01);
    motion.time += dt;
    motion.X += motion.U * dt;
    motion.yaw += motion.yaw_rate * dt;
    REQUIRE(vehaero_aero_advance(model, &motion, dt) == VEHAERO_OK);
    ref.model->advance(to_cpp(motion), dt);
    REQUIRE(vehaero_aero_loads(model, &loads) == VEHAERO_OK);
    const AeroLoads l = ref.model->loads();
    for (int k = 0; k < 3; ++k) {
      CHECK(loads.force[k] == l.force[k]);
      CHECK(loads.moment[k] == l.moment[k]);
    }
  }
  // The truck starting into air at rest feels a drag (negative Fx) of some kilonewtons.
  CHECK(std::isfinite(loads.force[0]));
  CHECK(loads.force[0] < -100.0);
  vehaero_aero_destroy(model);
}

TEST_CASE("C API: bad input and misuse give a status and a message, not an exception", "[capi]") {
  CApiSession session;
  vehaero_vehicle* vehicle = reinterpret_cast<vehaero_vehicle*>(0x1);  // must be reset to NULL
  CHECK(vehaero_vehicle_create("no_such_vehicle.toml", 0.0, &vehicle) == VEHAERO_ERROR_INPUT);
  CHECK(vehicle == nullptr);
  CHECK_THAT(std::string(vehaero_last_error()), ContainsSubstring("no_such_vehicle.toml"));

  // A misspelt key in a copy of the quasi-steady case (with the files it names beside it).
  int rank = 0, size = 0;
  REQUIRE(vehaero_rank(&rank, &size) == VEHAERO_OK);
  CHECK(size == vehaero::Communicator::world().size());
  const fs::path dir = vehaero::test::scratch_dir("capi_bad_case_np" + std::to_string(size), rank);
  fs::create_directories(dir / "crosswind_truck");
  for (const char* sub : {"vehicles", "tyres"})
    fs::copy(source_dir / "examples" / sub, dir / sub, fs::copy_options::recursive);
  fs::copy(source_dir / "examples/crosswind_truck/truck_coefficients_provisional.csv",
           dir / "crosswind_truck");
  std::ifstream in(qs_case);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const auto at = s.find("time_step =");
  REQUIRE(at != std::string::npos);
  s.replace(at, 11, "time_stpe =");
  const fs::path bad_case = dir / "crosswind_truck" / "bad.toml";
  std::ofstream(bad_case) << s;
  vehaero_aero_model* model = nullptr;
  CHECK(vehaero_aero_create_quasi_steady(bad_case.c_str(), &model) == VEHAERO_ERROR_INPUT);
  CHECK(model == nullptr);
  CHECK_THAT(std::string(vehaero_last_error()),
             ContainsSubstring("bad.toml:") && ContainsSubstring("time_stpe"));
  CHECK(vehaero_aero_create_les("no_such_case.toml", &model) == VEHAERO_ERROR_INPUT);
  CHECK_THAT(std::string(vehaero_last_error()), ContainsSubstring("no_such_case.toml"));

  // Misuse: NULL pointers, a non-positive step, a model advanced before it is initialised.
  CHECK(vehaero_vehicle_create(nullptr, 0.0, &vehicle) == VEHAERO_ERROR_ARGUMENT);
  CHECK_THAT(std::string(vehaero_last_error()), ContainsSubstring("parameter_file"));
  CHECK(vehaero_vehicle_create(vehicle_file.c_str(), 0.0, nullptr) == VEHAERO_ERROR_ARGUMENT);
  REQUIRE(vehaero_vehicle_create(vehicle_file.c_str(), 0.0, &vehicle) == VEHAERO_OK);
  vehaero_loads loads{};
  CHECK(vehaero_vehicle_advance(vehicle, 0.0, &loads) == VEHAERO_ERROR_ARGUMENT);
  CHECK_THAT(std::string(vehaero_last_error()), ContainsSubstring("positive"));
  CHECK(vehaero_vehicle_advance(vehicle, 1e-3, nullptr) == VEHAERO_ERROR_ARGUMENT);
  CHECK(vehaero_vehicle_motion(nullptr, nullptr) == VEHAERO_ERROR_ARGUMENT);
  CHECK(vehaero_rank(nullptr, &size) == VEHAERO_ERROR_ARGUMENT);
  REQUIRE(vehaero_aero_create_quasi_steady(qs_case.c_str(), &model) == VEHAERO_OK);
  vehaero_motion motion{};
  CHECK(vehaero_aero_advance(model, &motion, 1e-3) == VEHAERO_ERROR_ARGUMENT);
  CHECK_THAT(std::string(vehaero_last_error()), ContainsSubstring("vehaero_aero_initialize"));
  CHECK(vehaero_aero_loads(model, &loads) == VEHAERO_ERROR_ARGUMENT);
  CHECK(vehaero_initialize(nullptr, nullptr) == VEHAERO_ERROR_ARGUMENT);  // a second time
  CHECK_THAT(std::string(vehaero_last_error()), ContainsSubstring("more than once"));
  CHECK(vehaero_aero_destroy(model) == VEHAERO_OK);
  CHECK(vehaero_vehicle_destroy(vehicle) == VEHAERO_OK);
  CHECK(vehaero_aero_destroy(nullptr) == VEHAERO_OK);
  CHECK(std::string(vehaero_version()) == "0.1.0");
}
