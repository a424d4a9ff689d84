// FlowSettings from a case file: values, defaults and located errors.
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "vehaero/core/error.hpp"
#include "vehaero/flow/case_settings.hpp"

using namespace vehaero;
using Catch::Matchers::ContainsSubstring;

namespace {
const std::vector<std::string> kPatches{"inlet", "outlet", "walls"};

std::string message_of(const std::string& text) {
  try {
    auto file = CaseFile::from_string(text, "case.toml");
    flow::read_flow_settings(file.root().table("flow"), kPatches);
    file.check_no_unknown_keys();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("flow settings from a case file", "[flow][case]") {
  auto file = CaseFile::from_string(R"(
[flow]
density = 1.2
kinematic_viscosity = 1.5e-5
upwind_fraction = 0.1
skew_flux_memory = 0.5
[flow.time_step]
mode = "fixed"
dt = 5e-5
[flow.pressure]
mode = "fixed_iterations"
iterations = 200
preconditioner = "gamg"
options = "-pressure_pc_type icc"
[[flow.boundary]]
patch = "inlet"
type = "velocity_inlet"
velocity = [25.1, 0, 0]
[[flow.boundary]]
patch = "outlet"
type = "outlet"
pressure = 10.0
[[flow.boundary]]
patch = "walls"
type = "moving_wall"
velocity = [0, 1, 0]
)",
                                    "case.toml");
  const auto s = flow::read_flow_settings(file.root().table("flow"), kPatches);
  file.check_no_unknown_keys();
  CHECK(s.density == 1.2);
  CHECK(s.kinematic_viscosity == 1.5e-5);
  CHECK(s.upwind_fraction == 0.1);
  CHECK(s.skew_flux_memory == 0.5);
  CHECK(s.time_step.mode == flow::TimeStepSettings::Mode::fixed);
  CHECK(s.time_step.dt == 5e-5);
  CHECK(s.pressure.mode == flow::PressureSolverSettings::Mode::fixed_iterations);
  CHECK(s.pressure.iterations == 200);
  CHECK(s.pressure.petsc_options == "-pressure_pc_type icc");
  CHECK(s.pressure.preconditioner == flow::PressureSolverSettings::Preconditioner::gamg);
  CHECK(s.boundary.at("inlet").inlet(Vec3::Zero(), 3.0) == Vec3(25.1, 0, 0));
  CHECK(s.boundary.at("outlet").outlet_pressure == 10.0);
  CHECK(s.boundary.at("walls").wall_velocity == Vec3(0, 1, 0));
}

TEST_CASE("flow case errors name the key and line", "[flow][case]") {
  const std::string bcs = R"(
[[flow.boundary]]
patch = "inlet"
type = "no_slip"
[[flow.boundary]]
patch = "outlet"
type = "outlet"
[[flow.boundary]]
patch = "walls"
type = "free_slip"
)";
  CHECK(message_of("[flow]\n" + bcs).empty());
  CHECK_THAT(message_of("[flow]\nupwind_fraction = 1.5\n" + bcs), ContainsSubstring("upwind_fraction"));
  CHECK_THAT(message_of("[flow]\nupwind_fraction = 1.5\n" + bcs), ContainsSubstring("case.toml:2"));
  CHECK_THAT(message_of("[flow]\nskew_flux_memory = 1.5\n" + bcs),
             ContainsSubstring("skew_flux_memory") && ContainsSubstring("case.toml:2"));
  CHECK_THAT(message_of("[flow]\nviscosity = 1\n" + bcs), ContainsSubstring("viscosity"));
  CHECK_THAT(message_of("[flow]\n[flow.pressure]\npreconditioner = \"amg\"\n" + bcs),
             ContainsSubstring("preconditioner") && ContainsSubstring("boomeramg") &&
                 ContainsSubstring("case.toml:3"));
  CHECK_THAT(message_of("[flow]\n" + bcs + "[[flow.boundary]]\npatch = \"roof\"\ntype = \"no_slip\"\n"),
             ContainsSubstring("roof"));
  CHECK_THAT(message_of("[flow]\n" + bcs + "[[flow.boundary]]\npatch = \"walls\"\ntype = \"no_slip\"\n"),
             ContainsSubstring("second boundary condition"));
  CHECK_THAT(message_of("[flow]\n[[flow.boundary]]\npatch = \"inlet\"\ntype = \"no_slip\"\n"),
             ContainsSubstring("outlet"));
  CHECK_THAT(message_of("[flow]\n[[flow.boundary]]\npatch = \"inlet\"\ntype = \"inflow\"\n"),
             ContainsSubstring("type"));
}
