// A uniform flow on a deforming mesh stays uniform (the free-stream test of an ALE scheme): with
// the convection by the flux relative to the mesh written as -sum F (u_f - u_i) - u_i div(mdot)
// (flow/momentum_terms.hpp) and the grid fluxes from the exact swept volumes, a uniform u and a
// constant p are a discrete solution whatever the motion. On 1 and 2 ranks.
#include <catch2/catch_test_macros.hpp>
#include <cmath>

#include "error_norms.hpp"
#include "moving_box.hpp"

using namespace vehaero;

namespace {

struct Deviation {
  Real velocity = 0;  // max |u - U| / |U|
  Real pressure = 0;  // (max p - min p) / (rho |U|^2)
};

Deviation free_stream(mesh::BoxElements elements, std::array<Index, 3> cells, int steps) {
  const Communicator comm = Communicator::world();
  const Vec3 U(0.7, -0.4, 0.25);
  flow::FlowSettings s;
  s.kinematic_viscosity = 0.01;
  s.time_step.mode = flow::TimeStepSettings::Mode::fixed;
  s.time_step.dt = 0.004;  // 75 steps per period of the motion; Courant ~ 0.1 .. 0.3
  s.pressure.rtol = 1e-12;
  for (const char* p : {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"})
    s.boundary[p] = flow::BoundaryCondition::velocity_inlet([U](const Vec3&, Real) { return U; });
  test::MovingBox box(elements, cells, s, comm);
  auto st = box.flow->make_state([U](const Vec3&) { return U; });
  Deviation worst;
  for (int k = 0; k < steps; ++k) {
    box.flow->advance(st);
    const auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.velocity);
    const auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.pressure);
    Real du = 0, pmin = 1e300, pmax = -1e300;
    for (Index n = 0; n < box.geometry().num_nodes; ++n) {
      // A NaN fails these: fmax would drop it, so compare by hand.
      const Real d = (Vec3(hu(n, 0), hu(n, 1), hu(n, 2)) - U).norm();
      du = !(d <= du) ? d : du;
      pmin = std::min(pmin, hp(n));
      pmax = vehaero::test::max_finite(pmax, hp(n));
      if (std::isnan(hp(n))) pmax = std::numeric_limits<Real>::infinity();
    }
    worst.velocity = vehaero::test::max_finite(worst.velocity, comm.max(du) / U.norm());
    worst.pressure =
        vehaero::test::max_finite(worst.pressure, (comm.max(pmax) - comm.min(pmin)) / U.squaredNorm());
  }
  return worst;
}

}  // namespace

// The bound 1e-12 over 100 steps. What is left is round-off of the velocity sums (u is
// ~1, the swept volumes ~1e-4 of a cell) and the pressure solve of a right-hand side at round-off.
TEST_CASE("free stream on a deforming mesh stays uniform: hexahedra", "[motion][ale][mpi]") {
  const auto d = free_stream(mesh::BoxElements::hexa, {6, 5, 4}, 100);
  CHECK(d.velocity <= 1e-12);
  CHECK(d.pressure <= 1e-12);
}

TEST_CASE("free stream on a deforming mesh stays uniform: tetrahedra", "[motion][ale][mpi]") {
  const auto d = free_stream(mesh::BoxElements::tetra, {5, 4, 4}, 100);
  CHECK(d.velocity <= 1e-12);
  CHECK(d.pressure <= 1e-12);
}

TEST_CASE("free stream on a deforming mesh stays uniform: mixed elements", "[motion][ale][mpi]") {
  const auto d = free_stream(mesh::BoxElements::mixed, {8, 4, 3}, 100);
  CHECK(d.velocity <= 1e-12);
  CHECK(d.pressure <= 1e-12);
}
