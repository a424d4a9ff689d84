// The fv operators on a partitioned mesh (run on 1 and 2 ranks): at owned nodes they must give
// the values of the serial operators on the global mesh, with one halo update of the input
// field and of any gradient an operator reads at the edge's far end.
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <cmath>

#include "error_norms.hpp"
#include "fv_test_meshes.hpp"
#include "vehaero/fv/halo.hpp"
#include "vehaero/fv/operators.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/halo_exchange.hpp"
#include "vehaero/mesh/partition.hpp"

using namespace vehaero;
using test::host;

TEST_CASE("fv operators on a distributed mesh match the serial ones at owned nodes", "[fv][mpi]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
  Communicator comm = Communicator::world();
  const auto global = test::make_test_box(elements, 6, 0.2);
  const auto part = mesh::partition_nodes(mesh::build_dual_geometry(global.mesh), comm.size());
  const auto dm = mesh::distribute(global.mesh, part, comm);
  const mesh::HaloExchange exchange(dm);
  const fv::FieldHalo halo(&exchange);
  const auto local = fv::make_geometry(dm.mesh.points, dm.geometry, dm.num_owned);
  REQUIRE(local.num_owned == dm.num_owned);
  CHECK(comm.sum(static_cast<long long>(dm.num_owned)) == global.geom.num_nodes);
  if (comm.size() > 1) CHECK(comm.min(static_cast<double>(dm.num_ghosts())) > 0);

  auto f = [](const Vec3& x) { return std::sin(2 * x[0]) * std::cos(x[1]) + x[2] * x[0]; };
  auto gam = [](const Vec3& x) { return 1 + x[1]; };
  auto field = [&](const fv::Geometry& g, const std::vector<Vec3>& points, auto fn) {
    auto v = fv::make_scalar("f", g.num_nodes);
    auto h = host(v);
    for (Index n = 0; n < g.num_nodes; ++n) h(n) = fn(points[static_cast<std::size_t>(n)]);
    Kokkos::deep_copy(v, h);
    return v;
  };
  // Serial reference on the global mesh (every rank computes it).
  const auto& G = global.geom;
  auto phi_g = field(G, global.mesh.points, f), gam_g = field(G, global.mesh.points, gam);
  auto grad_g = fv::make_vector("grad", G.num_nodes), gg_g = fv::make_vector("gg", G.num_nodes);
  auto lap_g = fv::make_scalar("lap", G.num_nodes);
  fv::least_squares_gradient(G, phi_g, grad_g);
  fv::green_gauss_gradient(G, phi_g, gg_g);
  fv::laplacian(G, gam_g, phi_g, grad_g, lap_g);

  // Distributed: only owned values are set; the halo fills the ghosts.
  auto phi = fv::make_scalar("phi", local.num_nodes), gamma = fv::make_scalar("gamma", local.num_nodes);
  {
    auto hp = host(phi), hg = host(gamma);
    for (Index n = 0; n < local.num_owned; ++n) {
      hp(n) = f(dm.mesh.points[static_cast<std::size_t>(n)]);
      hg(n) = gam(dm.mesh.points[static_cast<std::size_t>(n)]);
    }
    Kokkos::deep_copy(phi, hp);
    Kokkos::deep_copy(gamma, hg);
  }
  halo.update(phi);
  halo.update(gamma);
  auto grad = fv::make_vector("grad", local.num_nodes), gg = fv::make_vector("gg", local.num_nodes);
  auto lap = fv::make_scalar("lap", local.num_nodes);
  fv::least_squares_gradient(local, phi, grad);
  fv::green_gauss_gradient(local, phi, gg);
  halo.update(grad);  // the Laplacian's correction reads the gradient at both edge ends
  fv::laplacian(local, gamma, phi, grad, lap);

  const auto hgr = host(grad), hgg = host(gg);
  const auto hl = host(lap);
  const auto hgr_g = host(grad_g), hgg_g = host(gg_g);
  const auto hl_g = host(lap_g);
  Real err = 0;
  for (Index n = 0; n < local.num_owned; ++n) {
    const auto k = static_cast<Index>(dm.local_to_global[static_cast<std::size_t>(n)]);
    for (int d = 0; d < 3; ++d) {
      err = vehaero::test::max_finite(err, std::abs(hgr(n, d) - hgr_g(k, d)));
      err = vehaero::test::max_finite(err, std::abs(hgg(n, d) - hgg_g(k, d)));
    }
    err = vehaero::test::max_finite(err, std::abs(hl(n) - hl_g(k)));
  }
  // Same formulas, sums in another order: round-off of O(1) gradients and O(h) integrated
  // Laplacians.
  CHECK(comm.max(err) < 1e-11);
}
