// The LES closure and the wall model on a partitioned mesh (1 and 2 ranks) against the serial
// solver: wall distance and u_tau gathered across ranks, nu_SGS at the ghosts, the wall shear on
// the owned wall nodes.
#include <catch2/catch_test_macros.hpp>
#include <cmath>

#include "../fv/fv_test_meshes.hpp"
#include "error_norms.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/les/subgrid_model.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/halo_exchange.hpp"
#include "vehaero/mesh/partition.hpp"

using namespace vehaero;
using flow::BoundaryCondition;
using test::host;

TEST_CASE("Smagorinsky + Van Driest cavity with a wall-modelled floor on 1 and 2 ranks agrees with serial",
          "[les_flow][mpi]") {
  const Communicator comm = Communicator::world();
  // Graded in x and y: on a uniform lattice many nodes are exactly as far from two walls (the
  // centre column from xmin and xmax), and the nearest wall face, hence u_tau, then depends on the
  // order of the faces, which the partition changes.
  struct {
    mesh::Mesh mesh;
    fv::Geometry geom;
  } global;
  {
    mesh::BoxSpec spec;
    spec.cells = {16, 16, 1};
    spec.lengths = Vec3(1, 1, 0.1);
    spec.grading = {1.3, 1.2, 1.0};
    global.mesh = mesh::make_box(spec);
    global.geom = fv::make_geometry(global.mesh.points, mesh::build_dual_geometry(global.mesh));
  }
  flow::FlowSettings s;
  s.kinematic_viscosity = 1e-3;  // Re 1000: nu_SGS comparable to nu on this mesh
  s.pressure.rtol = 1e-12;
  s.time_step.target_courant = 0.8;
  s.boundary["ymax"] = BoundaryCondition::moving_wall(Vec3(1, 0, 0));
  for (const char* wall : {"xmin", "xmax"}) s.boundary[wall] = BoundaryCondition::no_slip();
  s.boundary["ymin"] = BoundaryCondition::wall_modelled();
  s.boundary["zmin"] = BoundaryCondition::free_slip();
  s.boundary["zmax"] = BoundaryCondition::free_slip();
  const auto file = CaseFile::from_string("[les]\nmodel = \"smagorinsky\"\n", "les.toml");
  s.les.model = les::make_subgrid_model(file.root().table("les"));

  flow::IncompressibleFlow serial(global.geom, s);
  serial.set_wall_geometry(global.mesh, mesh::build_dual_geometry(global.mesh));
  auto ref = serial.make_state([](const Vec3&) { return Vec3::Zero(); });

  const auto part = mesh::partition_nodes(mesh::build_dual_geometry(global.mesh), comm.size());
  const auto dm = mesh::distribute(global.mesh, part, comm);
  const mesh::HaloExchange exchange(dm);
  const auto layout = flow::make_parallel_layout(dm, exchange);
  const auto local = fv::make_geometry(dm.mesh.points, dm.geometry, dm.num_owned);
  if (comm.size() > 1) REQUIRE(comm.min(static_cast<double>(dm.num_ghosts())) > 0);
  flow::IncompressibleFlow parallel(local, s, &layout);
  parallel.set_wall_geometry(dm);
  auto state = parallel.make_state([](const Vec3&) { return Vec3::Zero(); });

  for (int k = 0; k < 40; ++k) {
    const auto rs = serial.advance(ref);
    const auto rp = parallel.advance(state);
    // The time step includes the global largest (nu + nu_SGS) diffusion number, which follows
    // the velocity field: the same to the velocities' agreement (below), not to rounding.
    REQUIRE(std::abs(rs.dt - rp.dt) <= 1e-8 * rs.dt);
  }
  const auto hs = host(ref.velocity), hp = host(state.velocity);
  const auto ns = host(serial.subgrid_viscosity()), np = host(parallel.subgrid_viscosity());
  const auto& us = serial.friction_velocity();
  const auto& up = parallel.friction_velocity();
  Real err = 0, err_nu = 0, err_ut = 0, nu_max = 0, ut_max = 0;
  for (Index n = 0; n < local.num_nodes; ++n) {  // ghosts included
    const auto g = static_cast<Index>(dm.local_to_global[static_cast<std::size_t>(n)]);
    for (int c = 0; c < 3; ++c) err = vehaero::test::max_finite(err, std::abs(hp(n, c) - hs(g, c)));
    err_nu = vehaero::test::max_finite(err_nu, std::abs(np(n) - ns(g)));
    nu_max = vehaero::test::max_finite(nu_max, ns(g));
    err_ut = vehaero::test::max_finite(
        err_ut, std::abs(up[static_cast<std::size_t>(n)] - us[static_cast<std::size_t>(g)]));
    ut_max = vehaero::test::max_finite(ut_max, us[static_cast<std::size_t>(g)]);
  }
  // The flow solver's 1e-8 of the lid speed (tests/flow): both converged to 1e-12, differing by
  // the order of sums and the preconditioner.
  CHECK(comm.max(err) < 1e-8);
  CHECK(comm.max(nu_max) > 1e-5);  // the closure is active (measured 9.6e-5 = 0.1 nu)
  CHECK(comm.max(err_nu) < 1e-8 * comm.max(nu_max));
  CHECK(comm.max(ut_max) > 1e-3);
  CHECK(comm.max(err_ut) < 1e-7 * comm.max(ut_max));
}
