#pragma once
// The lid-driven cavity of the distributed flow tests, and the comparison they share: the same
// settings run serially on the global mesh and on its partition over the communicator.
#include <algorithm>
#include <catch2/catch_test_macros.hpp>
#include <cmath>

#include "../fv/fv_test_meshes.hpp"
#include "error_norms.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/halo_exchange.hpp"
#include "vehaero/mesh/partition.hpp"

namespace vehaero::test {

/// 17 x 17 nodes, one hexahedron thick, 1 x 1 x 0.1.
inline TestMesh cavity_mesh() {
  return make_test_box(mesh::BoxElements::hexa, 0, 0.0, 11, Vec3(1, 1, 0.1), {16, 16, 1});
}

/// Re = 100: lid ymax at (1, 0, 0), no-slip sides, free-slip front and back; tolerance mode at
/// rtol 1e-12 so that serial and partitioned runs can agree to 1e-8.
inline flow::FlowSettings cavity_settings() {
  flow::FlowSettings s;
  s.kinematic_viscosity = 0.01;
  s.pressure.rtol = 1e-12;
  s.time_step.target_courant = 0.8;
  s.boundary["ymax"] = flow::BoundaryCondition::moving_wall(Vec3(1, 0, 0));
  for (const char* wall : {"xmin", "xmax", "ymin"}) s.boundary[wall] = flow::BoundaryCondition::no_slip();
  s.boundary["zmin"] = flow::BoundaryCondition::free_slip();
  s.boundary["zmax"] = flow::BoundaryCondition::free_slip();
  return s;
}

struct SerialVsPartitioned {
  flow::FlowState serial;  ///< the serial run's final state (global numbering)
  Real max_difference;     ///< largest |u_partitioned - u_serial| over all ranks, ghosts included
};

/// Runs `s` from rest for `steps` steps serially on `global` and on its PT-Scotch partition over
/// `comm`; every step both must take the same time step (it comes from the global largest Courant
/// / diffusion number), conserve mass to round-off and leave the divergence small.
inline SerialVsPartitioned run_serial_and_partitioned(const TestMesh& global, const flow::FlowSettings& s,
                                                      int steps, const Communicator& comm) {
  flow::IncompressibleFlow serial(global.geom, s);
  auto ref = serial.make_state([](const Vec3&) { return Vec3::Zero(); });

  const auto part = mesh::partition_nodes(mesh::build_dual_geometry(global.mesh), comm.size());
  const auto dm = mesh::distribute(global.mesh, part, comm);
  const mesh::HaloExchange exchange(dm);
  const auto layout = flow::make_parallel_layout(dm, exchange);
  const auto local = fv::make_geometry(dm.mesh.points, dm.geometry, dm.num_owned);
  if (comm.size() > 1) REQUIRE(comm.min(static_cast<double>(dm.num_ghosts())) > 0);  // really split
  flow::IncompressibleFlow parallel(local, s, &layout);
  auto state = parallel.make_state([](const Vec3&) { return Vec3::Zero(); });

  for (int k = 0; k < steps; ++k) {
    const auto rs = serial.advance(ref);
    const auto rp = parallel.advance(state);
    REQUIRE(std::abs(rs.dt - rp.dt) <= 1e-12 * rs.dt);
    CHECK(std::abs(rp.net_outflow) < 1e-14);
    CHECK(rp.max_divergence < 1e-7);
  }
  const auto hs = host(ref.velocity), hp = host(state.velocity);
  Real err = 0;
  for (Index n = 0; n < local.num_nodes; ++n) {  // ghosts included: refreshed every step
    const auto g = static_cast<Index>(dm.local_to_global[static_cast<std::size_t>(n)]);
    for (int c = 0; c < 3; ++c) err = vehaero::test::max_finite(err, std::abs(hp(n, c) - hs(g, c)));
  }
  return {ref, comm.max(err)};
}

}  // namespace vehaero::test
