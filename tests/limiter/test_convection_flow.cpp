// The convection option of the flow solver: [flow.convection] from a case file (values, defaults,
// located errors) and IncompressibleFlow with the limited scheme convecting a lateral-velocity
// front (the paper's use: no overshoot of the lateral velocity ahead of the truck).
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "../fv/fv_test_meshes.hpp"
#include "error_norms.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/flow/case_settings.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/fv/operators.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/periodic.hpp"

using namespace vehaero;
using Catch::Matchers::ContainsSubstring;

namespace {

const std::vector<std::string> kPatches{"inlet", "outlet"};
const char* kBoundary = R"(
[[flow.boundary]]
patch = "inlet"
type = "velocity_inlet"
velocity = [25.1, 0, 0]
[[flow.boundary]]
patch = "outlet"
type = "outlet"
)";

flow::FlowSettings read(const std::string& flow_text) {
  auto file = CaseFile::from_string("[flow]\n" + flow_text + kBoundary, "case.toml");
  auto s = flow::read_flow_settings(file.root().table("flow"), kPatches);
  file.check_no_unknown_keys();
  return s;
}

std::string message_of(const std::string& flow_text) {
  try {
    read(flow_text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("[flow.convection] from a case file", "[limiter][case]") {
  SECTION("defaults: central + 5 % upwind") {
    const auto s = read("density = 1.2\n");
    CHECK(s.convection.scheme == fv::ConvectionScheme::central_upwind);
    CHECK(s.upwind_fraction == 0.05);
    CHECK(s.convection.limiter_K == 5.0);
  }
  SECTION("a box region") {
    const auto s = read(R"([flow.convection]
scheme = "upwind3_limited"
upwind_fraction = 0.1
limiter_K = 3.0
region = { min = [-1.0, -2.0, 0.0], max = [0.5, 2.0, 4.0] }
)");
    CHECK(s.convection.scheme == fv::ConvectionScheme::upwind3_limited);
    CHECK(s.upwind_fraction == 0.1);
    CHECK(s.convection.limiter_K == 3.0);
    CHECK(s.convection.region.min == Vec3(-1.0, -2.0, 0.0));
    CHECK(s.convection.region.max == Vec3(0.5, 2.0, 4.0));
    CHECK(s.convection.region.contains(Vec3(0, 0, 1)));
    CHECK_FALSE(s.convection.region.contains(Vec3(0.6, 0, 1)));
  }
  SECTION("everywhere") {
    const auto s = read("[flow.convection]\nscheme = \"upwind3_limited\"\nregion = \"everywhere\"\n");
    CHECK(s.convection.region.is_everywhere());
  }
  SECTION("errors name the file, line and key") {
    CHECK_THAT(message_of("[flow.convection]\nscheme = \"quick\"\n"),
               ContainsSubstring("case.toml:3") && ContainsSubstring("scheme") &&
                   ContainsSubstring("upwind3_limited"));
    CHECK_THAT(message_of("[flow.convection]\nscheme = \"upwind3_limited\"\n"),
               ContainsSubstring("case.toml:2") && ContainsSubstring("needs a region"));
    CHECK_THAT(message_of("[flow.convection]\nscheme = \"upwind3_limited\"\nregion = \"front\"\n"),
               ContainsSubstring("case.toml:4") && ContainsSubstring("'front' is not a region"));
    CHECK_THAT(message_of("[flow.convection]\nscheme = \"upwind3_limited\"\n"
                          "region = { min = [0, 0, 0], max = [1, -1, 1] }\n"),
               ContainsSubstring("case.toml:4") && ContainsSubstring("max[1] = -1 is below min[1] = 0"));
    CHECK_THAT(message_of("[flow.convection]\nscheme = \"upwind3_limited\"\n"
                          "region = { min = [0, 0], max = [1, 1, 1] }\n"),
               ContainsSubstring("case.toml:4") && ContainsSubstring("min"));
    CHECK_THAT(message_of("[flow.convection]\nlimiter_K = 0\n"),
               ContainsSubstring("case.toml:3") && ContainsSubstring("limiter_K"));
    CHECK_THAT(message_of("upwind_fraction = 0.1\n[flow.convection]\nupwind_fraction = 0.2\n"),
               ContainsSubstring("case.toml:4") && ContainsSubstring("give it once"));
    CHECK_THAT(message_of("[flow.convection]\nsheme = \"upwind3_limited\"\n"),
               ContainsSubstring("case.toml:3") && ContainsSubstring("sheme"));
  }
}

namespace {

// Periodic box of n x 3 x 3 cubes (side 1/n), inviscid, u = (1, v(x), 0): v(x - t) is an exact
// divergence-free solution with constant pressure, so the momentum equation reduces to the pure
// advection of the lateral velocity v by the unit stream.
struct FrontRun {
  Real v_min, v_max;
  std::vector<Real> v;
};

FrontRun run_front(const fv::ConvectionSettings& convection, Real upwind_fraction, Index n = 48) {
  mesh::BoxSpec spec;
  spec.cells = {n, 3, 3};
  const Real w = 3.0 / static_cast<Real>(n);
  spec.lengths = Vec3(1.0, w, w);
  const auto m = mesh::make_box(spec);
  const auto folded = mesh::fold_periodic(
      m, mesh::build_dual_geometry(m),
      {{"xmin", "xmax", Vec3(1.0, 0, 0)}, {"ymin", "ymax", Vec3(0, w, 0)}, {"zmin", "zmax", Vec3(0, 0, w)}});
  const auto geom = fv::make_geometry(folded);
  flow::FlowSettings s;
  s.density = 1.0;
  s.kinematic_viscosity = 0.0;
  s.upwind_fraction = upwind_fraction;
  s.convection = convection;
  s.time_step.mode = flow::TimeStepSettings::Mode::fixed;
  s.time_step.dt = 0.2 / static_cast<Real>(n);  // Courant 0.2 (Adams-Bashforth 2)
  s.pressure.rtol = 1e-10;
  flow::IncompressibleFlow solver(geom, s);
  // A lateral gust front: v = 0.2 on [0.2, 0.5), 0 elsewhere.
  auto state =
      solver.make_state([](const Vec3& x) { return Vec3(1, x[0] >= 0.2 && x[0] < 0.5 ? 0.2 : 0.0, 0); });
  while (state.time < 0.5 - 1e-12) {
    const auto r = solver.advance(state);
    REQUIRE(r.max_divergence < 1e-6);
  }
  const auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.velocity);
  FrontRun out{hu(0, 1), hu(0, 1), {}};
  for (Index k = 0; k < geom.num_nodes; ++k) {
    out.v_min = std::min(out.v_min, hu(k, 1));
    out.v_max = vehaero::test::max_finite(out.v_max, hu(k, 1));
    out.v.push_back(hu(k, 1));
  }
  return out;
}

}  // namespace

TEST_CASE("the flow solver convects a lateral-velocity front without overshoot in the limited region",
          "[limiter][flow]") {
  fv::ConvectionSettings central;
  fv::ConvectionSettings limited;
  limited.scheme = fv::ConvectionScheme::upwind3_limited;
  // eps^2 = (K h)^3 is in (m/s)^2: against this jump^2 = 0.04 the measured overshoot (h = 1/48,
  // Adams-Bashforth 2 at Courant 0.2) is 1.7 % of the jump at K = 2 and 0.53 % at K = 0.5;
  // central + 5 % upwind: +20 % / -25 %.
  limited.limiter_K = 0.5;
  const auto c = run_front(central, 0.05);
  const auto l = run_front(limited, 0.05);
  UNSCOPED_INFO("central + 5 % upwind: v in [" << c.v_min << ", " << c.v_max << "]; limited: [" << l.v_min
                                               << ", " << l.v_max << "]");
  const Real jump = 0.2;
  // Measured: central + 5 % upwind overshoots by 20 % and undershoots by 25 % of the jump; the
  // limited scheme by 0.47 % and 0.53 % (bounds 1 %, 2x).
  CHECK(std::max(c.v_max - jump, -c.v_min) > 0.1 * jump);
  CHECK(l.v_max - jump <= 0.01 * jump);
  CHECK(-l.v_min <= 0.01 * jump);

  // A region that holds no edge midpoint: the limited option is then the central scheme bit for bit.
  fv::ConvectionSettings nowhere = limited;
  nowhere.region.min = Vec3(5, 5, 5);
  nowhere.region.max = Vec3(6, 6, 6);
  const auto z = run_front(nowhere, 0.05);
  CHECK(z.v == c.v);
  // Invalid settings name the key.
  fv::ConvectionSettings bad = limited;
  bad.limiter_K = -1;
  CHECK_THROWS_WITH(run_front(bad, 0.05), ContainsSubstring("limiter_K"));
}

TEST_CASE("the limiter computed near the region only gives the full-limiter flux", "[limiter][region]") {
  // VelocityConvection skips the limiter away from the region's edges; the flux must be the one
  // with the limiter computed at every node, bit for bit.
  const auto t = test::make_test_box(mesh::BoxElements::tetra, 6, 0.15);
  const auto& g = t.geom;
  auto u = test::sample_vector(t, [](const Vec3& x) {
    return Vec3(1 + (x[0] > 0.4 ? 0.5 : 0.0), std::sin(5 * x[0]) * (x[2] < 0.5 ? 1 : -1), x[1]);
  });
  auto mdot = fv::make_scalar("mdot", g.num_edges), mb = fv::make_scalar("mb", g.num_boundary);
  fv::edge_flux_of(g, u, 1.0, mdot);
  fv::boundary_flux_of(g, u, 1.0, mb);
  auto grad = fv::make_tensor("grad", g.num_nodes);
  fv::least_squares_gradient(g, u, grad);
  fv::ConvectionSettings cs;
  cs.scheme = fv::ConvectionScheme::upwind3_limited;
  cs.limiter_K = 0.5;
  cs.region.min = Vec3(0.2, -1, -1);
  cs.region.max = Vec3(0.6, 2, 2);
  fv::VelocityConvection conv(g, cs, 0.05);
  REQUIRE(conv.edges_in_region() > 0);
  REQUIRE(conv.edges_in_region() < g.num_edges);
  auto fast = fv::make_vector("fast", g.num_nodes), full = fv::make_vector("full", g.num_nodes);
  conv.apply(mdot, mb, u, grad, fast);
  auto psi = fv::make_vector("psi", g.num_nodes);
  fv::venkatakrishnan_limiter(g, u, grad, cs.limiter_K, cs.kappa, psi);
  auto weight = fv::make_scalar("weight", g.num_edges);
  fv::mark_edges_in_region(g, cs.region, weight);
  fv::convection_limited(g, mdot, mb, u, grad, psi, weight, 0.05, cs.kappa, full);
  const auto hf = test::host(fast), hu = test::host(full), hp = test::host(psi);
  Real smallest = 1;
  for (Index n = 0; n < g.num_nodes; ++n)
    for (int c = 0; c < 3; ++c) {
      CHECK(hf(n, c) == hu(n, c));
      smallest = std::min(smallest, hp(n, c));
    }
  CHECK(smallest < 0.9);  // the limiter is active, so the comparison means something
}

// Cost of the limited scheme, run by hand (hidden tag):
//   build-limiter/tests/limiter/test_limiter "[.bench]"
// Prints the time of one convection evaluation (velocity, all edges in the region) and of one
// flow step of a closed box with either scheme.
TEST_CASE("cost of the limited convection", "[.bench]") {
  const Index n = 32;
  const auto t = test::make_test_box(mesh::BoxElements::tetra, n, 0.1);
  const auto& g = t.geom;
  auto u = test::sample_vector(
      t, [](const Vec3& x) { return Vec3(std::sin(3 * x[1]), std::cos(2 * x[0]), x[2]); });
  auto mdot = fv::make_scalar("mdot", g.num_edges), mb = fv::make_scalar("mb", g.num_boundary);
  fv::edge_flux_of(g, u, 1.0, mdot);
  fv::boundary_flux_of(g, u, 1.0, mb);
  auto grad = fv::make_tensor("grad", g.num_nodes);
  fv::least_squares_gradient(g, u, grad);
  auto out = fv::make_vector("out", g.num_nodes);
  auto time_of = [&](const std::function<void()>& f) {
    const int reps = 20;
    f();
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) f();
    Kokkos::fence();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
  };
  fv::ConvectionSettings central, limited;
  limited.scheme = fv::ConvectionScheme::upwind3_limited;
  fv::VelocityConvection cc(g, central, 0.05), lc(g, limited, 0.05);
  const double tc = time_of([&] { cc.apply(mdot, mb, u, grad, out); });
  const double tl = time_of([&] { lc.apply(mdot, mb, u, grad, out); });
  const double tg = time_of([&] { fv::least_squares_gradient(g, u, grad); });
  auto psi = fv::make_vector("psi", g.num_nodes);
  auto ones = fv::make_scalar("ones", g.num_edges);
  Kokkos::deep_copy(ones, 1.0);
  const double tlim = time_of([&] { fv::venkatakrishnan_limiter(g, u, grad, 5.0, 1.0 / 3.0, psi); });
  const double tflux =
      time_of([&] { fv::convection_limited(g, mdot, mb, u, grad, psi, ones, 0.05, 1.0 / 3.0, out); });
  std::printf("limiter %.3f ms, limited flux %.3f ms\n", 1e3 * tlim, 1e3 * tflux);
  std::printf("tetra %lld^3 box: %lld nodes, %lld edges\n", static_cast<long long>(n),
              static_cast<long long>(g.num_nodes), static_cast<long long>(g.num_edges));
  std::printf(
      "convection central+5%%: %.3f ms, limited everywhere: %.3f ms (x%.2f); LS velocity gradient %.3f ms\n",
      1e3 * tc, 1e3 * tl, tl / tc, 1e3 * tg);

  auto step_time = [&](const fv::ConvectionSettings& cs) {
    flow::FlowSettings s;
    s.kinematic_viscosity = 0.01;
    s.convection = cs;
    s.time_step.mode = flow::TimeStepSettings::Mode::fixed;
    s.time_step.dt = 1e-3;
    s.pressure.mode = flow::PressureSolverSettings::Mode::fixed_iterations;
    s.pressure.iterations = 50;
    s.neumann = flow::NeumannHandling::reference_node;
    for (const char* side : {"xmin", "xmax", "ymin", "zmin", "zmax"})
      s.boundary[side] = flow::BoundaryCondition::no_slip();
    s.boundary["ymax"] = flow::BoundaryCondition::moving_wall(Vec3(1, 0, 0));
    flow::IncompressibleFlow solver(g, s);
    auto st = solver.make_state([](const Vec3&) { return Vec3::Zero(); });
    solver.advance(st);
    const auto t0 = std::chrono::steady_clock::now();
    const int steps = 5;
    for (int k = 0; k < steps; ++k) solver.advance(st);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / steps;
  };
  fv::ConvectionSettings front = limited;  // a quarter of the box, like a region ahead of a body
  front.region.min = Vec3(0, 0, 0);
  front.region.max = Vec3(0.25, 1, 1);
  fv::VelocityConvection fc(g, front, 0.05);
  const double tf = time_of([&] { fc.apply(mdot, mb, u, grad, out); });
  std::printf("convection with the region x <= 0.25 (%lld of %lld edges): %.3f ms (x%.2f)\n",
              static_cast<long long>(fc.edges_in_region()), static_cast<long long>(g.num_edges), 1e3 * tf,
              tf / tc);
  const double sc = step_time(central), sl = step_time(limited), sf = step_time(front);
  std::printf("flow step with the region x <= 0.25: %.1f ms (+%.1f %%)\n", 1e3 * sf, 100 * (sf / sc - 1));
  std::printf(
      "flow step (50 fixed pressure iterations): central+5%% %.1f ms, limited everywhere %.1f ms (+%.1f "
      "%%)\n",
      1e3 * sc, 1e3 * sl, 100 * (sl / sc - 1));
  CHECK(tl > 0);
}
