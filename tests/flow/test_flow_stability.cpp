// Stability of the incompressible solver on stretched tetrahedral meshes with free-slip walls: the
// truck-in-duct case whose run grew without bound before FlowSettings::skew_flux_memory
// (docs/validation.md, "Fixed: instability on the tetrahedral truck-in-duct mesh").
#include <algorithm>
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "../fv/fv_test_meshes.hpp"
#include "error_norms.hpp"
#include "test_support.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/fv/geometry.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"

using namespace vehaero;
using flow::BoundaryCondition;
using flow::FlowSettings;
using flow::IncompressibleFlow;

namespace {

const Vec3 kInflow(-25.1, 0, 0);  // the paper's head wind [m/s]

struct TruckCase {
  mesh::TruckInDuct truck;
  fv::Geometry geometry;
};

TruckCase make_truck_case(Real size) {
  mesh::TruckInDuctOptions options;
  options.elements = mesh::TruckMeshElements::tetra;
  options.spacing.size = size;
  TruckCase c;
  c.truck = mesh::make_truck_in_duct(options);
  c.geometry = fv::make_geometry(c.truck.mesh.points, mesh::build_dual_geometry(c.truck.mesh));
  return c;
}

// The benchmark's settings (bench_flow_step): air, Courant 0.5, 200 fixed ICCG iterations, free-slip
// duct walls and road, no-slip truck.
FlowSettings truck_settings() {
  FlowSettings s;
  s.density = 1.2;
  s.kinematic_viscosity = 1.5e-5;
  s.time_step.target_courant = 0.5;
  s.pressure.mode = flow::PressureSolverSettings::Mode::fixed_iterations;
  s.pressure.iterations = 200;
  s.boundary["inlet"] = BoundaryCondition::velocity_inlet([](const Vec3&, Real) { return kInflow; });
  s.boundary["outlet"] = BoundaryCondition::outlet(0.0);
  for (const char* side : {"side_windward", "side_leeward", "top", "bottom"})
    s.boundary[side] = BoundaryCondition::free_slip();
  s.boundary["vehicle"] = BoundaryCondition::no_slip();
  return s;
}

Real max_speed(const fv::VectorField& u) {
  const auto h = test::host(u);
  Real m = 0;
  for (Index n = 0; n < static_cast<Index>(h.extent(0)); ++n) {
    const Real s = std::sqrt(h(n, 0) * h(n, 0) + h(n, 1) * h(n, 1) + h(n, 2) * h(n, 2));
    if (!(s <= m)) m = s;  // a NaN wins
  }
  return m;
}

// Largest max |u| over `steps` steps from the uniform stream.
Real worst_speed(const TruckCase& c, const FlowSettings& s, int steps) {
  IncompressibleFlow solver(c.geometry, s);
  auto state = solver.make_state([](const Vec3&) { return kInflow; });
  Real worst = 0;
  for (int k = 0; k < steps; ++k) {
    solver.advance(state);
    worst = vehaero::test::max_finite(worst, max_speed(state.velocity));
    if (!(worst < 1e6)) break;  // diverged: no need to run on
  }
  return worst;
}

}  // namespace

TEST_CASE("the truck in a duct on coarse stretched tetrahedra stays bounded", "[flow][stability]") {
  // Size 0.25: 2.4 k nodes, cells up to 32 m x 32 m across but 0.8 m along x at the truck front,
  // a third of the edges with sin(theta) > 0.95 between dual face and edge. Without the flux memory
  // (skew_flux_memory = 0; measured) max |u| passes 4e4 m/s by step 50 with no non-orthogonal
  // corrector (the sign-flipping mode) and 200 m/s by step 150 with one (the monotonic mode, from
  // step ~120); with it the flow around the truck stays at 37-45 m/s (measured). The bound
  // 2.5 x 25.1 m/s allows for the speed-up at the truck's edges (about 1.8 x the inflow) and
  // nothing like the growth.
  const auto c = make_truck_case(0.25);
  const int correctors = GENERATE(0, 1);
  CAPTURE(correctors);
  auto s = truck_settings();
  s.nonorthogonal_correctors = correctors;
  const Real worst = worst_speed(c, s, correctors == 0 ? 60 : 160);
  CAPTURE(worst);
  CHECK(worst < 2.5 * kInflow.norm());
}

TEST_CASE("the flux memory vanishes on orthogonal meshes and is validated", "[flow][stability]") {
  // On an orthogonal (hexahedral) truck mesh every dual face is parallel to its edge: sin(theta)
  // is round-off (below the 1e-6 cut-off) and the memory setting changes nothing, bit for bit.
  mesh::TruckInDuctOptions options;
  options.elements = mesh::TruckMeshElements::hexa;
  options.spacing.size = 0.25;
  const auto truck = mesh::make_truck_in_duct(options);
  const auto geometry = fv::make_geometry(truck.mesh.points, mesh::build_dual_geometry(truck.mesh));
  auto with = truck_settings();
  auto without = with;
  without.skew_flux_memory = 0;
  IncompressibleFlow a(geometry, with), b(geometry, without);
  auto sa = a.make_state([](const Vec3&) { return kInflow; });
  auto sb = b.make_state([](const Vec3&) { return kInflow; });
  for (int k = 0; k < 5; ++k) {
    a.advance(sa);
    b.advance(sb);
  }
  const auto ua = test::host(sa.velocity), ub = test::host(sb.velocity);
  Real diff = 0;
  for (Index n = 0; n < geometry.num_nodes; ++n)
    for (int d = 0; d < 3; ++d) diff = vehaero::test::max_finite(diff, std::abs(ua(n, d) - ub(n, d)));
  CHECK(diff == 0);

  auto bad = truck_settings();
  bad.skew_flux_memory = 1.5;
  CHECK_THROWS_WITH(IncompressibleFlow(geometry, bad),
                    Catch::Matchers::ContainsSubstring("skew_flux_memory"));
}

TEST_CASE("diagnostic: the truck in a duct on tetrahedra, long run", "[.diagnostic]") {
  // Not part of the suite (minutes): the validation run of docs/validation.md,
  //   VEHAERO_TRUCK_SIZE=0.5 VEHAERO_TRUCK_STEPS=300 test_flow_stability "[.diagnostic]"
  // (optional: VEHAERO_SKEW_FLUX_MEMORY, VEHAERO_CORRECTORS, VEHAERO_PRESSURE_RTOL)
  const char* size = std::getenv("VEHAERO_TRUCK_SIZE");
  const char* steps_text = std::getenv("VEHAERO_TRUCK_STEPS");
  const char* memory = std::getenv("VEHAERO_SKEW_FLUX_MEMORY");
  const char* correctors = std::getenv("VEHAERO_CORRECTORS");
  const auto c = make_truck_case(size ? std::atof(size) : 0.5);
  auto s = truck_settings();
  if (memory) s.skew_flux_memory = std::atof(memory);
  if (correctors) s.nonorthogonal_correctors = std::atoi(correctors);
  if (const char* rtol = std::getenv("VEHAERO_PRESSURE_RTOL")) {  // else the benchmark's 200 iterations
    s.pressure.mode = flow::PressureSolverSettings::Mode::relative_tolerance;
    s.pressure.rtol = std::atof(rtol);
  }
  IncompressibleFlow solver(c.geometry, s);
  auto state = solver.make_state([](const Vec3&) { return kInflow; });
  const int steps = steps_text ? std::atoi(steps_text) : 300;
  long iterations = 0;
  Real worst = 0;
  for (int k = 1; k <= steps; ++k) {
    const auto r = solver.advance(state);
    iterations += r.pressure.iterations;
    const Real speed = max_speed(state.velocity);
    worst = vehaero::test::max_finite(worst, speed);
    if (k % 25 == 0 || k == steps)
      std::printf("step %d t %.4f dt %.3e max|u| %.2f m/s, CG iterations %d, residual %.2e, div %.2e\n", k,
                  r.time, r.dt, speed, r.pressure.iterations, r.pressure.relative_residual, r.max_divergence);
  }
  std::printf("%d nodes, %d steps: largest max|u| %.2f m/s, %ld CG iterations in all\n",
              static_cast<int>(c.geometry.num_nodes), steps, worst, iterations);
  CHECK(std::isfinite(worst));
}
