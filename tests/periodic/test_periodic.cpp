// Periodic patch pairs: node matching, folding of the median dual (conservation identities), the
// finite-volume operators on the folded geometry, and the 2-D Taylor-Green vortex on a periodic
// box (second-order convergence on hexahedra and tetrahedra).
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>

#include "error_norms.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/fv/operators.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/periodic.hpp"

using namespace vehaero;
using Catch::Matchers::ContainsSubstring;
using mesh::PeriodicPair;

namespace {

constexpr Real kTwoPi = 2 * 3.14159265358979323846;

mesh::Mesh box(mesh::BoxElements elements, std::array<Index, 3> cells, Vec3 lengths) {
  mesh::BoxSpec spec;
  spec.cells = cells;
  spec.lengths = lengths;
  spec.elements = elements;
  return mesh::make_box(spec);
}

std::vector<PeriodicPair> pairs_xy(const Vec3& L) {
  return {{"xmin", "xmax", Vec3(L[0], 0, 0)}, {"ymin", "ymax", Vec3(0, L[1], 0)}};
}
std::vector<PeriodicPair> pairs_xyz(const Vec3& L) {
  auto p = pairs_xy(L);
  p.push_back({"zmin", "zmax", Vec3(0, 0, L[2])});
  return p;
}

template <class View>
auto host(const View& v) {
  return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
}

// Largest |closure| over nodes relative to the node's total face area.
Real worst_closure(const mesh::DualGeometry& dual) {
  std::vector<Real> scale;
  const auto c = mesh::dual_cell_closure(dual, &scale);
  Real worst = 0;
  for (std::size_t n = 0; n < c.size(); ++n) worst = vehaero::test::max_finite(worst, c[n].norm() / scale[n]);
  return worst;
}

}  // namespace

TEST_CASE("periodic nodes match by translation", "[periodic][match]") {
  const Vec3 L(2.0, 1.0, 0.5);
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
  auto m = box(elements, {4, 5, 3}, L);
  const auto pairs = mesh::match_periodic_nodes(m, {"xmin", "xmax", Vec3(L[0], 0, 0)});
  REQUIRE(pairs.size() == 6 * 4);
  for (const auto& [b, a] : pairs) {
    CHECK(m.points[static_cast<std::size_t>(b)][0] == L[0]);
    CHECK((m.points[static_cast<std::size_t>(b)] - m.points[static_cast<std::size_t>(a)] - Vec3(L[0], 0, 0))
              .norm() < 1e-14);
  }

  // A wrong translation names both patches and the first node without a partner.
  REQUIRE_THROWS_WITH(mesh::match_periodic_nodes(m, {"xmin", "xmax", Vec3(L[0] * 1.01, 0, 0)}),
                      ContainsSubstring("'xmin' - 'xmax'") && ContainsSubstring("has no partner"));
  REQUIRE_THROWS_WITH(mesh::match_periodic_nodes(m, {"xmin", "front", Vec3(L[0], 0, 0)}),
                      ContainsSubstring("no patch 'front'"));
  REQUIRE_THROWS_WITH(mesh::match_periodic_nodes(m, {"xmin", "xmin", Vec3(L[0], 0, 0)}),
                      ContainsSubstring("paired with itself"));
  // A partner within the tolerance (1e-6 of the spacing) is found; a node moved by 1e-3 is not.
  m.points[static_cast<std::size_t>(pairs[3][0])][1] += 1e-9;
  CHECK_NOTHROW(mesh::match_periodic_nodes(m, {"xmin", "xmax", Vec3(L[0], 0, 0)}));
  m.points[static_cast<std::size_t>(pairs[3][0])][1] += 1e-3;
  REQUIRE_THROWS_WITH(mesh::match_periodic_nodes(m, {"xmin", "xmax", Vec3(L[0], 0, 0)}),
                      ContainsSubstring(fmt::format("node {} of 'xmax'", pairs[3][0])));
}

TEST_CASE("folding keeps volume, closes every dual cell and cancels the periodic areas", "[periodic][fold]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra, mesh::BoxElements::prism,
                                 mesh::BoxElements::pyramid);
  CAPTURE(static_cast<int>(elements));
  const Vec3 L(1.0, 1.5, 0.75);
  const std::array<Index, 3> cells{4, 3, 3};
  auto m = box(elements, cells, L);
  mesh::perturb_interior_nodes(m, 0.1, 5);  // non-uniform interior: the identities are exact anyway
  const auto dual = mesh::build_dual_geometry(m);

  SECTION("no pairs: the identity") {
    const auto f = mesh::fold_periodic(m, dual, {});
    CHECK(f.num_nodes() == m.num_nodes());
    CHECK(f.dual.edges == dual.edges);
    CHECK(f.dual.volume == dual.volume);
    CHECK(f.dual.patches.size() == 6);
    for (std::size_t e = 0; e < dual.edges.size(); ++e)
      CHECK(f.edge_delta[e] == m.points[static_cast<std::size_t>(dual.edges[e][1])] -
                                   m.points[static_cast<std::size_t>(dual.edges[e][0])]);
  }

  SECTION("x and y periodic") {
    const auto f = mesh::fold_periodic(m, dual, pairs_xy(L));
    const Index lattice = (cells[0] + 1) * (cells[1] + 1) * (cells[2] + 1);
    // Every lattice node on xmax or ymax disappears; cell-centre nodes (pyramids) stay.
    CHECK(m.num_nodes() - f.num_nodes() == lattice - cells[0] * cells[1] * (cells[2] + 1));
    CHECK(std::abs(mesh::total_volume(f.dual) - L[0] * L[1] * L[2]) < 1e-12);
    // Closure of the folded cells: the dropped periodic areas cancelled exactly.
    CHECK(worst_closure(f.dual) < 1e-12);
    REQUIRE(f.dual.patches.size() == 2);
    CHECK(f.dual.patches[0].name == "zmin");
    CHECK(f.dual.patches[1].name == "zmax");
    // The explicit cancellation: per folded node, the areas of xmin + xmax (and ymin + ymax) sum
    // to zero relative to their magnitudes.
    for (const auto& [a, b] : {std::pair{0, 1}, std::pair{2, 3}}) {
      std::vector<Vec3> s(static_cast<std::size_t>(f.num_nodes()), Vec3::Zero());
      std::vector<Real> mag(s.size(), 0.0);
      for (int p : {a, b})
        for (std::size_t k = 0; k < dual.patches[static_cast<std::size_t>(p)].nodes.size(); ++k) {
          const auto n = static_cast<std::size_t>(
              f.node_map[static_cast<std::size_t>(dual.patches[static_cast<std::size_t>(p)].nodes[k])]);
          s[n] += dual.patches[static_cast<std::size_t>(p)].area[k];
          mag[n] += dual.patches[static_cast<std::size_t>(p)].area[k].norm();
        }
      for (std::size_t n = 0; n < s.size(); ++n)
        if (mag[n] > 0) CHECK(s[n].norm() < 1e-13 * mag[n]);
    }
    // The four corners of a z level are one node, represented by the one at (0, 0).
    const Index corner = (cells[0] + 1) * (cells[1] + 1) - 1;  // (nx, ny, 0)
    CHECK(f.node_map[static_cast<std::size_t>(corner)] == f.node_map[0]);
    CHECK(f.representative[static_cast<std::size_t>(f.node_map[0])] == 0);
    // Displacements are one cell long (at most a cell diagonal), never a box length.
    Real longest = 0;
    for (const auto& d : f.edge_delta) longest = vehaero::test::max_finite(longest, d.norm());
    const Vec3 h(L[0] / cells[0], L[1] / cells[1], L[2] / cells[2]);
    CHECK(longest < 1.3 * h.norm());
    // The folded edges are sorted and unique (find_edge relies on it).
    CHECK(std::is_sorted(f.dual.edges.begin(), f.dual.edges.end()));
    CHECK(std::adjacent_find(f.dual.edges.begin(), f.dual.edges.end()) == f.dual.edges.end());
    // expand() gives each unfolded node the value of its folded node.
    std::vector<Real> folded(static_cast<std::size_t>(f.num_nodes()));
    for (std::size_t n = 0; n < folded.size(); ++n) folded[n] = static_cast<Real>(n);
    const auto full = f.expand(folded);
    CHECK(full[static_cast<std::size_t>(corner)] == static_cast<Real>(f.node_map[0]));
    // The geometry builds (A . d > 0 on every folded edge, regular least-squares matrices).
    CHECK_NOTHROW(fv::make_geometry(f));
  }

  SECTION("periodic in all three directions: no boundary at all") {
    const auto f = mesh::fold_periodic(m, dual, pairs_xyz(L));
    CHECK(f.dual.patches.empty());
    CHECK(std::abs(mesh::total_volume(f.dual) - L[0] * L[1] * L[2]) < 1e-12);
    CHECK(worst_closure(f.dual) < 1e-12);
    const auto g = fv::make_geometry(f);
    CHECK(g.num_boundary == 0);
  }
}

TEST_CASE("folding refuses meshes that cannot be periodic", "[periodic][fold][errors]") {
  const Vec3 L(1.0, 1.0, 1.0);
  SECTION("two cells across a periodic direction") {
    const auto m = box(mesh::BoxElements::hexa, {2, 3, 3}, L);
    REQUIRE_THROWS_WITH(mesh::fold_periodic(m, mesh::build_dual_geometry(m), pairs_xy(L)),
                        ContainsSubstring("at least three cells"));
  }
  SECTION("one cell across a periodic direction") {
    const auto m = box(mesh::BoxElements::hexa, {3, 3, 1}, L);
    REQUIRE_THROWS_WITH(mesh::fold_periodic(m, mesh::build_dual_geometry(m), pairs_xyz(L)),
                        ContainsSubstring("at least three cells"));
  }
  SECTION("sides meshed differently (hexahedra at xmin, tetrahedra at xmax)") {
    const auto m = box(mesh::BoxElements::mixed, {4, 3, 3}, L);
    REQUIRE_THROWS_WITH(
        mesh::fold_periodic(m, mesh::build_dual_geometry(m), {{"xmin", "xmax", Vec3(1, 0, 0)}}),
        ContainsSubstring("do not cancel") && ContainsSubstring("'xmin' - 'xmax'"));
  }
  SECTION("a patch in two pairs, a pair listed both ways") {
    const auto m = box(mesh::BoxElements::hexa, {3, 3, 3}, L);
    const auto dual = mesh::build_dual_geometry(m);
    REQUIRE_THROWS_WITH(
        mesh::fold_periodic(m, dual, {{"xmin", "xmax", Vec3(1, 0, 0)}, {"xmax", "xmin", Vec3(-1, 0, 0)}}),
        ContainsSubstring("more than one pair"));
  }
}

TEST_CASE("operators on a periodic geometry: conservation and second-order Laplacian", "[periodic][fv]") {
  // Triply periodic box [0, 2 pi]^3, phi = sin x cos y + cos z: every boundary-free identity holds
  // (sum of the Laplacian and of the divergence of any edge flux = 0), and the Laplacian, with the
  // least-squares gradients in its non-orthogonal correction, converges at second order at every
  // node, including the nodes on the former periodic sides (they see a full, symmetric stencil).
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
  CAPTURE(static_cast<int>(elements));
  const Vec3 L(kTwoPi, kTwoPi, kTwoPi);
  std::vector<Real> errors, gradient_errors;
  for (Index n : {8, 16, 32}) {
    const auto m = box(elements, {n, n, n}, L);
    const auto f = mesh::fold_periodic(m, mesh::build_dual_geometry(m), pairs_xyz(L));
    const auto g = fv::make_geometry(f);
    auto phi = fv::make_scalar("phi", g.num_nodes);
    auto gamma = fv::make_scalar("gamma", g.num_nodes);
    Kokkos::deep_copy(gamma, 1.0);
    auto hp = Kokkos::create_mirror_view(phi);
    for (Index k = 0; k < g.num_nodes; ++k) {
      const Vec3& x = f.points[static_cast<std::size_t>(k)];
      hp(k) = std::sin(x[0]) * std::cos(x[1]) + std::cos(x[2]);
    }
    Kokkos::deep_copy(phi, hp);
    auto grad = fv::make_vector("grad", g.num_nodes);
    auto lap = fv::make_scalar("lap", g.num_nodes);
    fv::least_squares_gradient(g, phi, grad);
    fv::laplacian(g, gamma, phi, grad, lap);
    const auto hl = host(lap);
    const auto hg = host(grad);
    Real total = 0, scale = 0, err = 0, gerr = 0;
    for (Index k = 0; k < g.num_nodes; ++k) {
      const Vec3& x = f.points[static_cast<std::size_t>(k)];
      const Real vol = f.dual.volume[static_cast<std::size_t>(k)];
      const Real exact = -2 * std::sin(x[0]) * std::cos(x[1]) - std::cos(x[2]);
      total += hl(k);
      scale += std::abs(hl(k));
      err = vehaero::test::max_finite(err, std::abs(hl(k) / vol - exact));
      gerr = vehaero::test::max_finite(gerr, std::abs(hg(k, 0) - std::cos(x[0]) * std::cos(x[1])));
    }
    CHECK(std::abs(total) < 1e-12 * scale);  // conservation: no boundary, so the fluxes cancel
    errors.push_back(err);
    gradient_errors.push_back(gerr);
  }
  CAPTURE(errors[0], errors[1], errors[2], gradient_errors[0], gradient_errors[1], gradient_errors[2]);
  // Maximum norm over all nodes: second order between the two finer meshes, for the Laplacian
  // and for the least-squares gradient.
  CHECK(std::log2(errors[1] / errors[2]) > 1.8);
  CHECK(std::log2(gradient_errors[1] / gradient_errors[2]) > 1.8);
}

namespace {

struct TaylorGreenRun {
  Real error = 0;
  long steps = 0;
};

// 2-D Taylor-Green vortex on [0, 2 pi]^2, periodic in x and y, run to t_end; L2 velocity error.
// z is either one cell thick between free-slip planes (periodic and boundary patches together:
// the free-slip entries of the folded corners are merged) or three cells and periodic too (a
// triply periodic box holding a 2-D flow, no boundary at all).
TaylorGreenRun taylor_green(mesh::BoxElements elements, Index n, bool periodic_z) {
  const Real nu = 0.1, rho = 1.0, t_end = 1.0;
  auto exact_u = [=](const Vec3& x, Real t) {
    const Real f = std::exp(-2 * nu * t);
    return Vec3(-std::cos(x[0]) * std::sin(x[1]) * f, std::sin(x[0]) * std::cos(x[1]) * f, 0);
  };
  auto exact_p = [=](const Vec3& x, Real t) {
    const Real f = std::exp(-2 * nu * t);
    return -rho / 4 * (std::cos(2 * x[0]) + std::cos(2 * x[1])) * f * f;
  };
  const Index nz = periodic_z ? 3 : 1;  // three cells: the fewest a periodic direction allows
  const Vec3 L(kTwoPi, kTwoPi, nz * kTwoPi / n);
  const auto m = box(elements, {n, n, nz}, L);
  const auto folded =
      mesh::fold_periodic(m, mesh::build_dual_geometry(m), periodic_z ? pairs_xyz(L) : pairs_xy(L));
  const auto geom = fv::make_geometry(folded);
  flow::FlowSettings s;
  s.density = rho;
  s.kinematic_viscosity = nu;
  s.pressure.rtol = 1e-12;
  s.time_step.target_courant = 0.5;
  // Central convection: the paper's 5 % upwind share is a first-order term by design (numerical
  // viscosity 0.05 |u| h / 2), which would cap the observed order below 2.
  s.upwind_fraction = 0.0;
  if (!periodic_z) {
    s.boundary["zmin"] = flow::BoundaryCondition::free_slip();
    s.boundary["zmax"] = flow::BoundaryCondition::free_slip();
  }
  flow::IncompressibleFlow solver(geom, s);
  auto state = solver.make_state([&](const Vec3& x) { return exact_u(x, 0); });
  {
    auto hp = Kokkos::create_mirror_view(state.pressure);
    for (Index k = 0; k < geom.num_nodes; ++k) hp(k) = exact_p(folded.points[static_cast<std::size_t>(k)], 0);
    Kokkos::deep_copy(state.pressure, hp);
  }
  TaylorGreenRun run;
  while (state.time < t_end - 1e-12) {
    flow::StepReport r;
    if (solver.next_dt(state) > t_end - state.time) {  // land on t_end exactly
      auto fixed = s;
      fixed.time_step.mode = flow::TimeStepSettings::Mode::fixed;
      fixed.time_step.dt = t_end - state.time;
      flow::IncompressibleFlow last(geom, fixed);
      r = last.advance(state);
    } else {
      r = solver.advance(state);
    }
    // The divergence of each dual cell after the correction, at the solver tolerance (the net
    // boundary flux of a closed box is zero by construction: no check).
    CHECK(r.max_divergence < 1e-8);
    ++run.steps;
  }
  const auto hu = host(state.velocity);
  Real sum = 0, vol = 0;
  for (Index k = 0; k < geom.num_nodes; ++k) {
    const Vec3 ue = exact_u(folded.points[static_cast<std::size_t>(k)], state.time);
    Real e2 = 0;
    for (int c = 0; c < 3; ++c) e2 += (hu(k, c) - ue[c]) * (hu(k, c) - ue[c]);
    const Real v = folded.dual.volume[static_cast<std::size_t>(k)];
    sum += v * e2;
    vol += v;
  }
  run.error = std::sqrt(sum / vol);
  return run;
}

}  // namespace

TEST_CASE("Taylor-Green vortex on a periodic box converges at second order", "[periodic][taylor-green]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
  const bool periodic_z = GENERATE(false, true);
  CAPTURE(static_cast<int>(elements), periodic_z);
  std::vector<Real> errors;
  std::vector<long> steps;
  for (Index n : {16, 32, 64}) {
    const auto run = taylor_green(elements, n, periodic_z);
    errors.push_back(run.error);
    steps.push_back(run.steps);
  }
  const Real order_coarse = std::log2(errors[0] / errors[1]), order_fine = std::log2(errors[1] / errors[2]);
  CAPTURE(errors[0], errors[1], errors[2], steps[0], steps[1], steps[2], order_coarse, order_fine);
  // The criterion: observed order >= 1.8 over three meshes. The time step follows the
  // Courant and diffusion limits: on 16 x 16 cells the steps are still long (about 0.1) and their
  // O(dt^2) error adds to the spatial one, so the first order is above 2 (measured 3.8 on hexa,
  // 3.0 / 2.7 on tetra); from 32 x 32 on dt follows the diffusion limit (dt ~ h^2, 39 and 156
  // steps), so the second order is the spatial order (measured 2.10 - 2.18).
  CHECK(order_coarse >= 1.8);
  CHECK(order_fine >= 1.8);
  // At 64 x 64 cells (measured 7.9e-5 on hexa, 2.7e-4 / 2.9e-4 on tetra): below 0.1 % of the
  // initial peak speed 1.
  CHECK(errors[2] < 1e-3);
}
