// A moving-mesh run restarted from its state continues bit for bit as the uninterrupted run: the
// state carries the node positions and the last pressure correction (the solve's initial guess),
// and the geometry is recomputed from the positions with the same arithmetic. On 1 and 2 ranks.
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <cstring>

#include "error_norms.hpp"
#include "moving_box.hpp"

using namespace vehaero;

namespace {

flow::FlowSettings channel_settings() {
  flow::FlowSettings s;
  s.kinematic_viscosity = 0.02;
  s.time_step.target_courant = 0.5;  // the Courant mode: dt itself must come out the same
  s.pressure.rtol = 1e-9;
  s.boundary["xmin"] = flow::BoundaryCondition::velocity_inlet([](const Vec3& x, Real t) {
    return Vec3(1 + 0.2 * std::sin(3 * x[1]) * std::cos(4 * t), 0.1 * x[2], 0);
  });
  s.boundary["xmax"] = flow::BoundaryCondition::outlet();
  for (const char* p : {"ymin", "ymax"}) s.boundary[p] = flow::BoundaryCondition::no_slip();
  for (const char* p : {"zmin", "zmax"}) s.boundary[p] = flow::BoundaryCondition::free_slip();
  return s;
}

template <class View>
View clone(const View& v) {
  View c(v.label(), v.extent(0));
  Kokkos::deep_copy(c, v);
  return c;
}

flow::FlowState clone(const flow::FlowState& s) {
  flow::FlowState c = s;
  c.velocity = clone(s.velocity);
  c.pressure = clone(s.pressure);
  c.mass_flux = clone(s.mass_flux);
  c.boundary_mass_flux = clone(s.boundary_mass_flux);
  c.previous_rhs = clone(s.previous_rhs);
  c.pressure_correction = clone(s.pressure_correction);
  return c;
}

template <class View>
bool same_bits(const View& a, const View& b) {
  const auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), a);
  const auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b);
  return ha.size() == hb.size() && std::memcmp(ha.data(), hb.data(), ha.size() * sizeof(Real)) == 0;
}

}  // namespace

TEST_CASE("a restarted moving-mesh run equals the uninterrupted run bit for bit", "[motion][ale][mpi]") {
  const Communicator comm = Communicator::world();
  const auto s = channel_settings();
  const auto u0 = [](const Vec3&) { return Vec3(1, 0, 0); };

  test::MovingBox whole(mesh::BoxElements::tetra, {6, 4, 3}, s, comm);
  auto a = whole.flow->make_state(u0);
  for (int k = 0; k < 20; ++k) whole.flow->advance(a);

  test::MovingBox first(mesh::BoxElements::tetra, {6, 4, 3}, s, comm);
  auto b = first.flow->make_state(u0);
  for (int k = 0; k < 10; ++k) first.flow->advance(b);
  const flow::FlowState saved = clone(b);  // what a checkpoint holds

  // A fresh solver on a fresh mesh (at its reference positions) takes over the saved state.
  test::MovingBox second(mesh::BoxElements::tetra, {6, 4, 3}, s, comm);
  auto c = clone(saved);
  for (int k = 0; k < 10; ++k) second.flow->advance(c);

  REQUIRE(c.step == a.step);
  CHECK(c.time == a.time);
  CHECK(comm.min(same_bits(a.velocity, c.velocity) ? 1.0 : 0.0) == 1.0);
  CHECK(comm.min(same_bits(a.pressure, c.pressure) ? 1.0 : 0.0) == 1.0);
  CHECK(comm.min(same_bits(a.mass_flux, c.mass_flux) ? 1.0 : 0.0) == 1.0);
  CHECK(c.mesh_positions == a.mesh_positions);
  // The test can fail: the mesh did move, so a restart that lost the positions would differ.
  Real moved = 0;
  for (std::size_t n = 0; n < a.mesh_positions.size(); ++n)
    moved = vehaero::test::max_finite(moved, (a.mesh_positions[n] - whole.dm().mesh.points[n]).norm());
  CHECK(comm.max(moved) > 1e-3);
}
