// Periodic channels from case files (the way vehaero-flow sets them up: read_flow_case ->
// build_flow_domain folds the mesh -> the solver), driven by a mean pressure gradient or by a
// constant mass flow; and the kinetic-energy budget of a periodic box.
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>
#include <fstream>
#include <optional>

#include "test_support.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/flow/driving_force.hpp"
#include "vehaero/flow/flow_case.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/flow/statistics.hpp"

using namespace vehaero;
using Catch::Matchers::ContainsSubstring;

namespace {

constexpr Real kPi = 3.14159265358979323846;

// A channel between no-slip walls at y = -1 and y = 1 (half-height h = 1), periodic along x and z,
// 3 x 12 x 3 hexahedra graded along y (last / first cell = 3: the exactness below does not rely on
// a uniform spacing), nu = 0.1; `driving` is the [flow.driving] table.
std::string channel_case(const std::string& driving, const std::string& extra = "") {
  return R"([mesh]
generator = "box"
cells = [3, 12, 3]
lengths = [1.0, 2.0, 1.0]
origin = [0.0, -1.0, 0.0]
grading = [1.0, 3.0, 1.0]
[flow]
density = 1.0
kinematic_viscosity = 0.1
[flow.time_step]
mode = "courant"
courant = 0.5
max_diffusion_number = 0.4
[flow.pressure]
rtol = 1e-12
[[flow.periodic]]
patches = ["xmin", "xmax"]
translation = [1.0, 0, 0]
[[flow.periodic]]
patches = ["zmin", "zmax"]
translation = [0, 0, 1.0]
[[flow.boundary]]
patch = "ymin"
type = "no_slip"
[[flow.boundary]]
patch = "ymax"
type = "no_slip"
[flow.driving]
)" + driving +
         R"(
[run]
steps = 1
)" + extra;
}

flow::FlowCase read_case(const std::string& name, const std::string& text) {
  const auto path = test::scratch_dir(name) / "case.toml";
  std::ofstream(path) << text;
  return flow::read_flow_case(path.string());
}

struct Channel {
  flow::FlowCase c;
  flow::FlowDomain d;
  std::optional<flow::DrivingForce> drive;
  std::unique_ptr<flow::IncompressibleFlow> solver;
  explicit Channel(flow::FlowCase cc) : c(std::move(cc)) {
    flow::build_flow_domain(d, c.mesh, Communicator::self());
    drive.emplace(c.driving, d.geometry, c.flow, Communicator::self());
    c.flow.frame = drive->frame();
    solver = std::make_unique<flow::IncompressibleFlow>(d.geometry, c.flow);
  }
  // One step as vehaero-flow takes it: the step's length first, then its force.
  void step(flow::FlowState& st) {
    const Real dt = solver->next_dt(st);
    drive->before_step(st, dt);
    solver->advance(st, dt);
  }
  const std::vector<Vec3>& points() const { return d.folded->points; }
};

}  // namespace

TEST_CASE(
    "periodic channel with a mean pressure gradient: the exact Poiseuille profile is the discrete steady "
    "state",
    "[les_benchmarks][channel]") {
  // dp/dx = -0.2 Pa/m, rho = 1: g = 0.2 m/s^2, u(y) = g (h^2 - y^2) / (2 nu) = 1 - y^2.
  Channel ch(read_case("poiseuille_gradient", channel_case("mean_pressure_gradient = [-0.2, 0, 0]")));
  REQUIRE(ch.d.folded);
  REQUIRE(ch.d.geometry.num_nodes == 3 * 13 * 3);  // folded: 3 x (12 + 1) x 3 nodes
  REQUIRE(ch.c.driving.mode == flow::DrivingSpec::Mode::acceleration);
  const auto exact = [](const Vec3& x) { return Vec3(1 - x[1] * x[1], 0, 0); };
  // Started from the exact profile: the median-dual Laplacian integrates a parabola exactly (its
  // difference quotients are the derivative at the dual faces, the edge midpoints, also on a graded
  // spacing), so the profile stays to round-off and the solver tolerance. Without the force it
  // would decay by exp(-(pi/2)^2 nu t) = 40 % over these 400 steps (t = 5.1); an inexact operator
  // would move it towards its own steady state.
  auto st = ch.solver->make_state(exact);
  for (int k = 0; k < 400; ++k) ch.step(st);
  CHECK(ch.drive->acceleration() == Vec3(0.2, 0, 0));
  CHECK(st.time > 5.0);
  const auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.velocity);
  Real err = 0;
  for (Index n = 0; n < ch.d.geometry.num_nodes; ++n) {
    const Vec3 e = exact(ch.points()[static_cast<std::size_t>(n)]);
    for (int c = 0; c < 3; ++c) err = std::max(err, std::abs(u(n, c) - e[c]));
  }
  CHECK(std::isfinite(err));
  CHECK(err < 1e-9);  // measured 6e-15 (round-off; the pressure rtol is 1e-12)

  // From rest it reaches the same profile (the slowest mode decays as exp(-0.247 t): t = 80 leaves
  // 3e-9 of it).
  auto rest = ch.solver->make_state([](const Vec3&) { return Vec3::Zero(); });
  while (rest.time < 80) ch.step(rest);
  const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), rest.velocity);
  Real err_rest = 0;
  for (Index n = 0; n < ch.d.geometry.num_nodes; ++n)
    err_rest = std::max(err_rest, std::abs(v(n, 0) - exact(ch.points()[static_cast<std::size_t>(n)])[0]));
  CHECK(err_rest < 1e-7);
}

TEST_CASE(
    "periodic channel at a constant mass flow: the bulk velocity is held and the force settles at the "
    "Poiseuille value",
    "[les_benchmarks][channel]") {
  Channel ch(read_case("poiseuille_mass_flow", channel_case("bulk_velocity = 0.5\ndirection = [2, 0, 0]")));
  REQUIRE(ch.c.driving.mode == flow::DrivingSpec::Mode::bulk_velocity);
  REQUIRE(ch.c.driving.direction == Vec3(1, 0, 0));  // normalised
  // Started from a plug flow (bulk velocity 0.5 on the interior nodes, but the wall nodes hold 0):
  // the first step lifts the bulk to the target, then the wall friction decelerates the plug into
  // the parabola while the controller keeps the bulk velocity.
  auto st = ch.solver->make_state([](const Vec3&) { return Vec3(0.5, 0, 0); });
  Real worst = 0, worst_late = 0, bulk = 0;
  for (int k = 0; st.time < 80; ++k) {
    ch.step(st);
    bulk = ch.drive->bulk_velocity(st.velocity);
    const Real miss = std::abs(bulk - 0.5);
    if (k >= 1) worst = std::max(worst, miss);
    if (st.time > 5) worst_late = std::max(worst_late, miss);
  }
  INFO("largest miss " << worst << ", after t = 5 " << worst_late);
  CHECK(std::isfinite(worst));
  // Dead-beat: each step misses by the change of the wall deceleration over one step; measured
  // 4.5e-4 (0.09 %) at the start of the transient (the plug's wall shear falls fastest then)
  // and 2.2e-9 after t = 5, once the profile has developed.
  CHECK(worst < 1e-3);
  CHECK(worst_late < 1e-8);
  CHECK(std::abs(bulk - 0.5) < 1e-12);
  // Steady: u = g (1 - y^2) / (2 nu), whose discrete bulk velocity (dual-volume weights) is
  // g / (2 nu) <1 - y^2>; so g = 2 nu 0.5 / <1 - y^2>.
  Real weighted = 0, volume = 0;
  const auto vol = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ch.d.geometry.volume);
  for (Index n = 0; n < ch.d.geometry.num_nodes; ++n) {
    const Real y = ch.points()[static_cast<std::size_t>(n)][1];
    weighted += vol(n) * (1 - y * y);
    volume += vol(n);
  }
  const Real g = 2 * 0.1 * 0.5 / (weighted / volume);
  CHECK(std::abs(g - 3 * 0.1 * 0.5) < 0.02 * 0.15);  // near the continuous 3 nu U_b / h^2
  CHECK(std::abs(ch.drive->acceleration()[0] - g) < 1e-6 * g);
  CHECK(ch.drive->acceleration()[1] == 0);
  const auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.velocity);
  Real err = 0;
  for (Index n = 0; n < ch.d.geometry.num_nodes; ++n) {
    const Real y = ch.points()[static_cast<std::size_t>(n)][1];
    err = std::max(err, std::abs(u(n, 0) - g / (2 * 0.1) * (1 - y * y)));
  }
  CHECK(err < 1e-6);
}

TEST_CASE("driving force and statistics keys: located errors", "[les_benchmarks][errors]") {
  const auto message = [](const std::string& name, const std::string& text) {
    try {
      read_case(name, text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(message("drive_both", channel_case("bulk_velocity = 1.0\nmean_pressure_gradient = [-1, 0, 0]")),
             ContainsSubstring("exactly one of 'mean_pressure_gradient' and 'bulk_velocity'"));
  CHECK_THAT(message("drive_dir", channel_case("bulk_velocity = 1.0\ndirection = [0, 0, 0]")),
             ContainsSubstring("direction") && ContainsSubstring("must not be zero"));
  CHECK_THAT(message("stats_axis", channel_case("bulk_velocity = 1.0",
                                                "[output.statistics]\naxis = \"r\"\n"
                                                "profiles = \"p.csv\"\n")),
             ContainsSubstring("axis"));
  CHECK_THAT(
      message("stats_empty", channel_case("bulk_velocity = 1.0", "[output.statistics]\naxis = \"y\"\n")),
      ContainsSubstring("give 'energy' or 'profiles'"));
  CHECK_THAT(message("tg_table", channel_case("bulk_velocity = 1.0", "taylor_green = { velocity = 1.0 }\n")),
             ContainsSubstring("initial_field = \"taylor_green\""));
  // A driving force without periodic pairs: a box with free-slip walls all round.
  std::string closed = "[mesh]\ngenerator = \"box\"\n[flow]\n";
  for (const char* patch : {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"})
    closed += std::string("[[flow.boundary]]\npatch = \"") + patch + "\"\ntype = \"free_slip\"\n";
  closed += "[flow.driving]\nbulk_velocity = 1.0\n[run]\nsteps = 1\n";
  CHECK_THAT(message("drive_closed", closed), ContainsSubstring("needs a periodic mesh"));
}

TEST_CASE("kinetic-energy budget on a periodic box: -dE/dt = 2 nu <S:S> + 2 <nu_SGS S:S>",
          "[les_benchmarks][energy]") {
  // Taylor-Green at Re = 10 on 16^3 nodes, central convection (no upwind share): the only losses
  // are the molecular and subgrid stresses, so the energy lost per step equals the dissipation
  // rates the statistics report (the trapezoidal mean of the step's two ends), up to the spatial
  // discretisation: the scheme dissipates through its compact Laplacian, whose symbol is k^2 (1 -
  // (k h)^2 / 12), while 2 nu <S:S> uses least-squares gradients, k^2 (1 - (k h)^2 / 3): 4 % apart
  // at k h = 2 pi / 16.
  for (const bool smagorinsky : {false, true}) {
    const std::string text = std::string(R"([mesh]
generator = "box"
cells = [16, 16, 16]
lengths = [6.283185307179586, 6.283185307179586, 6.283185307179586]
[flow]
kinematic_viscosity = 0.1
upwind_fraction = 0.0
[flow.time_step]
courant = 0.2
[flow.pressure]
rtol = 1e-10
[[flow.periodic]]
patches = ["xmin", "xmax"]
translation = [6.283185307179586, 0, 0]
[[flow.periodic]]
patches = ["ymin", "ymax"]
translation = [0, 6.283185307179586, 0]
[[flow.periodic]]
patches = ["zmin", "zmax"]
translation = [0, 0, 6.283185307179586]
[run]
steps = 1
initial_field = "taylor_green"
)") + (smagorinsky ? "[les]\nmodel = \"smagorinsky\"\ncoefficient = 0.6\nwall_damping = \"none\"\n" : "");
    flow::FlowCase c = read_case(smagorinsky ? "budget_smag" : "budget", text);
    flow::FlowDomain d;
    flow::build_flow_domain(d, c.mesh, Communicator::self());
    flow::IncompressibleFlow solver(d.geometry, c.flow);
    if (smagorinsky) solver.set_wall_geometry(d.global, *d.folded);
    flow::FlowIntegrator integrals(d.geometry);
    auto st = solver.make_state([](const Vec3& x) {
      return Vec3(std::sin(x[0]) * std::cos(x[1]) * std::cos(x[2]),
                  -std::cos(x[0]) * std::sin(x[1]) * std::cos(x[2]), 0);
    });
    const fv::ScalarField none;
    auto at = [&]() {
      return integrals.evaluate(st.velocity, smagorinsky ? solver.subgrid_viscosity() : none, 0.1,
                                Communicator::self());
    };
    solver.advance(st);  // the first (Euler) step also brings the pressure into balance
    flow::FlowIntegrals before = at();
    Real worst = 0, sgs_share = 0;
    for (int k = 0; k < 20; ++k) {
      const auto r = solver.advance(st);
      const flow::FlowIntegrals after = at();
      const Real loss = -(after.kinetic_energy - before.kinetic_energy) / r.dt;
      const Real rate = 0.5 * (before.dissipation + before.subgrid_dissipation + after.dissipation +
                               after.subgrid_dissipation);
      worst = std::max(worst, std::abs(loss / rate - 1));
      sgs_share = after.subgrid_dissipation / (after.dissipation + after.subgrid_dissipation);
      before = after;
    }
    INFO("smagorinsky " << smagorinsky << ": worst |loss / rate - 1| " << worst << ", subgrid share "
                        << sgs_share);
    CHECK(std::isfinite(worst));
    // Measured 0.059 (laminar) and 0.035 (Smagorinsky): the order of the 4 % above. A budget that
    // missed the subgrid term would be off by its share (0.27), a factor 2 in the rates by 50 %.
    CHECK(worst < 0.08);
    if (smagorinsky) CHECK(sgs_share > 0.15);  // the model carries a real part of the budget
  }
}
