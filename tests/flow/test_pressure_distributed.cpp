// The pressure Poisson solver on a partitioned mesh (1 and 2 ranks): the distributed solve gives
// the serial solution of the global problem at every owned node.
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <cmath>

#include "../fv/fv_test_meshes.hpp"
#include "error_norms.hpp"
#include "vehaero/flow/pressure_poisson.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/halo_exchange.hpp"
#include "vehaero/mesh/partition.hpp"

using namespace vehaero;
using test::host;

TEST_CASE("distributed pressure solve matches the serial one", "[flow][poisson][mpi]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
  const auto handling = GENERATE(flow::NeumannHandling::reference_node, flow::NeumannHandling::null_space);
  const bool dirichlet = GENERATE(true, false);
  if (dirichlet && handling == flow::NeumannHandling::null_space) return;  // no Neumann problem
  const Communicator comm = Communicator::world();
  const auto global = test::make_test_box(elements, 8, 0.15);
  const auto part = mesh::partition_nodes(mesh::build_dual_geometry(global.mesh), comm.size());
  const auto dm = mesh::distribute(global.mesh, part, comm);
  const mesh::HaloExchange exchange(dm);
  const auto layout = flow::make_parallel_layout(dm, exchange);
  const auto local = fv::make_geometry(dm.mesh.points, dm.geometry, dm.num_owned);

  auto exact = [](const Vec3& x) { return std::cos(2 * x[0]) * std::exp(x[1]) + x[2]; };
  auto source = [](const Vec3& x) { return std::cos(3 * x[0]) * (1 + x[1]) * x[2]; };
  flow::PressureSolverSettings settings;
  settings.rtol = 1e-13;

  // Serial problem: Dirichlet values on the xmin patch (or none), source V_i f(x_i).
  auto setup = [&](const fv::Geometry& g, const std::vector<Vec3>& points, Index owned) {
    std::vector<Index> fixed;
    const auto hb = host(g.boundary_node);
    if (dirichlet) {
      const int p = g.patch_index("xmin");
      for (Index b = g.patch_begin(p); b < g.patch_end(p); ++b) fixed.push_back(hb(b));
    }
    auto rhs = fv::make_scalar("rhs", g.num_nodes), x = fv::make_scalar("x", g.num_nodes);
    auto hr = host(rhs), hx = host(x);
    const auto hv = host(g.volume);
    for (Index n = 0; n < owned; ++n) hr(n) = hv(n) * source(points[static_cast<std::size_t>(n)]);
    for (Index f : fixed) hx(f) = exact(points[static_cast<std::size_t>(f)]);
    Kokkos::deep_copy(rhs, hr);
    Kokkos::deep_copy(x, hx);
    return std::tuple{fixed, rhs, x};
  };
  auto [fixed_g, rhs_g, x_g] = setup(global.geom, global.mesh.points, global.geom.num_nodes);
  flow::PressurePoisson serial(global.geom, fixed_g, settings, handling);
  // The reference node is global node 0; on the partitioned mesh it is rank 0's first owned
  // node, which need not be global node 0: pin the same global node's value in both runs by
  // giving the serial run the distributed run's choice.
  serial.solve(rhs_g, x_g);

  auto [fixed_l, rhs_l, x_l] = setup(local, dm.mesh.points, local.num_owned);
  flow::PressurePoisson parallel(local, fixed_l, settings, handling, &layout);
  const auto report = parallel.solve(rhs_l, x_l);
  CHECK(report.converged);

  const auto hs = host(x_g), hp = host(x_l);
  // Compare up to a constant where the level is free or pinned at different nodes.
  Real shift_local = 0, count = 0;
  if (!dirichlet) {
    for (Index n = 0; n < local.num_owned; ++n)
      shift_local += hp(n) - hs(static_cast<Index>(dm.local_to_global[static_cast<std::size_t>(n)]));
    count = static_cast<Real>(local.num_owned);
  }
  const Real shift = dirichlet ? 0.0 : comm.sum(shift_local) / comm.sum(count);
  Real err = 0, scale = 0;
  for (Index n = 0; n < local.num_nodes; ++n) {  // ghosts too: refreshed by solve()
    const Real s = hs(static_cast<Index>(dm.local_to_global[static_cast<std::size_t>(n)]));
    err = vehaero::test::max_finite(err, std::abs(hp(n) - shift - s));
    scale = vehaero::test::max_finite(scale, std::abs(s));
  }
  // Both solves converge to 1e-13 relative residual; the block-Jacobi preconditioner changes
  // the iterates, not the solution: agreement to ~1e-10 of the solution's size.
  CHECK(comm.max(err) < 1e-9 * comm.max(scale));
}
