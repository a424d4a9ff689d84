// The limited convection on a partitioned mesh (1 and 2 ranks) against the serial solver: the
// lid-driven cavity after 50 steps with upwind3_limited in half of the box (the limiter is
// computed at owned nodes and refreshed at the ghosts; the region cuts across the partition).
#include <algorithm>
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "../flow/serial_vs_partitioned.hpp"
#include "../fv/fv_test_meshes.hpp"
#include "error_norms.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/fv/operators.hpp"
#include "vehaero/fv/reconstruction.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/halo_exchange.hpp"
#include "vehaero/mesh/partition.hpp"

using namespace vehaero;
using test::host;

namespace {

// The cavity mesh is one hexahedron thick between free-slip planes: the exact discrete flow is
// two-dimensional, u(x, y, 0) = u(x, y, 0.1). Largest |u_x|, |u_y| difference between the planes.
Real plane_asymmetry(const test::TestMesh& mesh, const fv::VectorField& velocity) {
  const auto hx = host(mesh.geom.coords);
  const auto hu = host(velocity);
  std::map<std::pair<Real, Real>, std::vector<Index>> column;  // the generator's exact coordinates
  for (Index n = 0; n < mesh.geom.num_nodes; ++n) column[{hx(n, 0), hx(n, 1)}].push_back(n);
  Real worst = 0;
  for (const auto& [xy, nodes] : column) {
    REQUIRE(nodes.size() == 2);
    for (int c = 0; c < 2; ++c)
      worst = vehaero::test::max_finite(worst, std::abs(hu(nodes[0], c) - hu(nodes[1], c)));
  }
  return worst;
}

}  // namespace

TEST_CASE("limited convection on 1 and 2 ranks agrees with the serial solver", "[limiter][mpi]") {
  const auto global = test::cavity_mesh();
  flow::FlowSettings s = test::cavity_settings();
  s.convection.scheme = fv::ConvectionScheme::upwind3_limited;
  s.convection.limiter_K = 0.5;  // small: the limiter acts (psi < 1) in the lid's shear layer
  s.convection.region.min = Vec3(-1, -1, -1);
  s.convection.region.max = Vec3(2, 0.5, 1);  // y <= 0.5: across both halves of an x or y split
  const auto run = test::run_serial_and_partitioned(global, s, 50, Communicator::world());
  const auto& ref = run.serial;
  const auto hs = host(ref.velocity);
  // The lid-driven flow differs between the schemes, so agreement below tests the limited path.
  flow::FlowSettings central = s;
  central.convection = fv::ConvectionSettings{};
  flow::IncompressibleFlow other(global.geom, central);
  auto oc = other.make_state([](const Vec3&) { return Vec3::Zero(); });
  for (int k = 0; k < 50; ++k) other.advance(oc);
  const auto ho = host(oc.velocity);
  Real scheme_difference = 0;
  for (Index n = 0; n < global.geom.num_nodes; ++n)
    for (int c = 0; c < 3; ++c)
      scheme_difference = vehaero::test::max_finite(scheme_difference, std::abs(ho(n, c) - hs(n, c)));
  CHECK(scheme_difference > 1e-4);
  // ... and the limiter does act on this flow (so its ghost refresh matters).
  auto grad = fv::make_tensor("grad", global.geom.num_nodes);
  fv::least_squares_gradient(global.geom, ref.velocity, grad);
  auto psi = fv::make_vector("psi", global.geom.num_nodes);
  fv::venkatakrishnan_limiter(global.geom, ref.velocity, grad, s.convection.limiter_K, s.convection.kappa,
                              psi);
  const auto hpsi = host(psi);
  Real smallest = 1;
  for (Index n = 0; n < global.geom.num_nodes; ++n)
    for (int c = 0; c < 2; ++c) smallest = std::min(smallest, hpsi(n, c));
  UNSCOPED_INFO("scheme difference " << scheme_difference << ", smallest limiter " << smallest);
  CHECK(smallest < 0.9);
  // The 1e-8 of the lid speed; the two runs differ by the order of floating-point sums
  // and by the preconditioner (ICC vs block Jacobi + ICC), each converged to 1e-12.
  CHECK(run.max_difference < 1e-8);
}

TEST_CASE("a limited region on only one rank's part does not hang the partitioned run", "[limiter][mpi]") {
  // Regression: VelocityConvection skipped the limiter's (collective) ghost refresh on a rank with
  // no region edges, so the ranks with region edges waited for it forever (found by
  // benchmarks/bench_les_step on 2 ranks with the paper's region ahead of the truck).
  const Communicator comm = Communicator::world();
  const auto global = test::cavity_mesh();
  flow::FlowSettings s = test::cavity_settings();
  s.convection.scheme = fv::ConvectionScheme::upwind3_limited;
  s.convection.limiter_K = 0.5;
  // The lower-left corner (a region with the lid's upper-left corner is unstable, see the last
  // test case).
  s.convection.region.min = Vec3(-1, -1, -1);
  s.convection.region.max = Vec3(0.25, 0.25, 1);
  // On 2 ranks the region must really be missing from one rank's part (else this tests nothing).
  const auto part = mesh::partition_nodes(mesh::build_dual_geometry(global.mesh), comm.size());
  const auto dm = mesh::distribute(global.mesh, part, comm);
  const auto local = fv::make_geometry(dm.mesh.points, dm.geometry, dm.num_owned);
  const fv::VelocityConvection probe(local, s.convection, s.upwind_fraction);
  const auto edges = static_cast<double>(probe.edges_in_region());
  CHECK(comm.max(edges) > 0);
  if (comm.size() > 1) REQUIRE(comm.min(edges) == 0);
  const auto run = test::run_serial_and_partitioned(global, s, 20, comm);
  CHECK(run.max_difference < 1e-8);  // as above
}

TEST_CASE("limited convection in a region reaching the moving lid agrees on 1 and 2 ranks",
          "[limiter][mpi]") {
  // The open defect of docs/validation.md ("region with edges ending on the moving lid: 1 and 2
  // ranks differ by 1e-3 after 20 steps") is not in the partitioned code: the lid's nodes, edges and
  // ghosts are handled consistently (this case, 3e-16 after 50 steps). The difference came from the
  // lid's upper-left corner, where the serial run itself is unstable (the next test case).
  const Communicator comm = Communicator::world();
  const auto global = test::cavity_mesh();
  flow::FlowSettings s = test::cavity_settings();
  s.convection.scheme = fv::ConvectionScheme::upwind3_limited;
  s.convection.limiter_K = 0.5;
  s.convection.region.min = Vec3(0.2, -1, -1);
  s.convection.region.max = Vec3(0.8, 1.5, 1);  // the lid's middle part, its edges and nodes
  // The region must hold edges that end on the lid, on 2 ranks also at a lid node that is a ghost.
  const auto part = mesh::partition_nodes(mesh::build_dual_geometry(global.mesh), comm.size());
  const auto dm = mesh::distribute(global.mesh, part, comm);
  const auto local = fv::make_geometry(dm.mesh.points, dm.geometry, dm.num_owned);
  auto weight = fv::make_scalar("weight", local.num_edges);
  fv::mark_edges_in_region(local, s.convection.region, weight);
  const auto hw = host(weight);
  const auto hx = host(local.coords);
  const auto ei = host(local.edge_i), ej = host(local.edge_j);
  double lid_edges = 0, lid_ghost_edges = 0;
  for (Index e = 0; e < local.num_edges; ++e) {
    if (hw(e) == 0) continue;
    for (const Index n : {ei(e), ej(e)}) {
      if (hx(n, 1) != 1.0) continue;  // the generator puts the lid nodes at exactly y = 1
      ++lid_edges;
      if (n >= local.num_owned) ++lid_ghost_edges;
    }
  }
  CHECK(comm.max(lid_edges) > 0);
  if (comm.size() > 1) REQUIRE(comm.max(lid_ghost_edges) > 0);
  const auto run = test::run_serial_and_partitioned(global, s, 50, Communicator::world());
  CHECK(run.max_difference < 1e-8);  // as in the first test case
  // The round-off seed of a z-dependent mode stays at round-off (1e-16 measured after 50 steps).
  CHECK(plane_asymmetry(global, run.serial.velocity) < 1e-10);
}

TEST_CASE("open defect: the limiter at the lid's upper-left corner is unstable with Adams-Bashforth 2",
          "[limiter][!shouldfail]") {
  // Expected to fail until the scheme is changed (Catch2 [!shouldfail]: this test case passes while
  // an assertion fails; when it starts to hold, CTest reports it so that the tag is removed).
  //
  // Measured (serial, the whole box limited at K = 0.5, dt = 0.0327 from the diffusion number,
  // Courant 0.59): the difference between the planes z = 0 and z = 0.1, seeded by round-off
  // (1e-14), grows by a factor -4.1..-4.9 per step at the node (0.0625, 0.9375) next to the
  // singular corner (0, 1): 6.5e-10 after 10 steps, 1.2e-3 after 20, 0.12 after 30, 0.57 after
  // 50. On 2 ranks the round-off seed differs, hence the 1-rank/2-rank differences (1.05e-3 after
  // 20 steps, 0.57 after 50; the region y <= 0.95, which still holds this node, gives 3e-13 after
  // 20 steps but 6.2e-4 after 50: slower, not absent). After 50 steps with K = 5: 1e-15; K = 2:
  // 2.3e-8; target Courant number 0.4: 8.5e-14; unlimited kappa = 1/3: 4e-16; a limiter per edge
  // instead of per node (tried): 3e-16; a region without the corner: the previous test case.
  // Cause (measured after 15 steps): v = 0.655 at that node (the lid's jump from 1 to the no-slip
  // wall) is the largest value of its neighbourhood, tied with the node behind it (z = 0.1). So on
  // the inflow edge towards (0.0625, 0.875), D2 = 0.016 with D1max = 0, and psi = 0.046 there sets
  // the node's psi; its sensitivity to D1 is 2 D2 / (eps^2 + 2 D2^2) = 60 (eps = 4.9e-3; measured
  // 58). psi also multiplies the increments of the two outflow edges, -0.17 (to the lid) and -0.13
  // (to the wall): their face values move by 10 and 8 times any rise of D1, i.e. of the node behind
  // (its difference from this node). With the outflow edges' m dt / (rho V) = 0.21 and 0.10 the
  // mode is damped too strongly for an explicit step: the factor -4.4 per step is Adams-Bashforth
  // 2 at lambda dt = -3.3 (stable only in [-1, 0]). psi = the minimum over all edges of the node
  // is Venkatakrishnan's; the faces stay within the neighbourhood's bounds, so the mode saturates.
  const auto global = test::cavity_mesh();
  flow::FlowSettings s = test::cavity_settings();
  s.convection.scheme = fv::ConvectionScheme::upwind3_limited;
  s.convection.limiter_K = 0.5;
  flow::IncompressibleFlow serial(global.geom, s);
  auto st = serial.make_state([](const Vec3&) { return Vec3::Zero(); });
  for (int k = 0; k < 30; ++k) serial.advance(st);
  const Real asymmetry = plane_asymmetry(global, st.velocity);
  UNSCOPED_INFO("difference between the planes after 30 steps: " << asymmetry);
  CHECK(asymmetry < 1e-8);
}
