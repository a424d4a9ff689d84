// Consistency of the diffusion operator (fv::laplacian) on randomly perturbed meshes: the
// dual-face moments and the Hessian correction (issue 3, Poiseuille on a perturbed mesh).
#include <algorithm>
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <cmath>
#include <cstdio>

#include "../mesh/mesh_test_helpers.hpp"
#include "error_norms.hpp"
#include "fv_test_meshes.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/fv/halo.hpp"
#include "vehaero/fv/operators.hpp"

using namespace vehaero;
using test::host;

namespace {

/// A box like test::make_test_box, with or without the dual-face moments.
test::TestMesh make_box(mesh::BoxElements elements, std::array<Index, 3> cells, Vec3 lengths,
                        Real perturbation, bool moments, std::uint64_t seed = 7) {
  mesh::BoxSpec spec;
  spec.cells = cells;
  spec.lengths = lengths;
  spec.elements = elements;
  test::TestMesh t;
  t.mesh = mesh::make_box(spec);
  if (perturbation > 0) mesh::perturb_interior_nodes(t.mesh, perturbation, seed);
  mesh::DualGeometryOptions options;
  options.edge_moments =
      moments ? mesh::DualGeometryOptions::Moments::always : mesh::DualGeometryOptions::Moments::never;
  const auto dual = mesh::build_dual_geometry(t.mesh, options);
  t.geom = fv::make_geometry(t.mesh.points, dual);
  t.on_boundary.assign(static_cast<std::size_t>(t.mesh.num_nodes()), false);
  for (const auto& p : dual.patches)
    for (Index node : p.nodes) t.on_boundary[static_cast<std::size_t>(node)] = true;
  return t;
}

// phi = 1/2 x^T H x + b . x with a full symmetric H: Laplacian trace(H) = 12.
const Mat3 kHessian = (Mat3() << 2, 1, 0.5, 1, 4, -0.3, 0.5, -0.3, 6).finished();
const Vec3 kSlope(0.3, -0.2, 0.7);
Real quadratic(const Vec3& x) {
  return 0.5 * x.dot(kHessian * x) + kSlope.dot(x);
}
Vec3 quadratic_gradient(const Vec3& x) {
  return kHessian * x + kSlope;
}

/// Largest |lap_n / V_n - exact| over the nodes where `use` is true.
Real worst_error(const test::TestMesh& t, const fv::ScalarField& lap, Real exact,
                 const std::vector<bool>& use) {
  const auto hl = host(lap), hv = host(t.geom.volume);
  Real err = 0;
  for (Index n = 0; n < t.geom.num_nodes; ++n)
    if (use[static_cast<std::size_t>(n)])
      err = vehaero::test::max_finite(err, std::abs(hl(n) / hv(n) - exact));
  return err;
}

std::vector<bool> interior(const test::TestMesh& t) {
  std::vector<bool> use(t.on_boundary.size());
  for (std::size_t n = 0; n < use.size(); ++n) use[n] = !t.on_boundary[n];
  return use;
}

}  // namespace

TEST_CASE("dual-face moments: zero on uniform boxes, exact first moments on perturbed ones",
          "[mesh][moments]") {
  SECTION("interior edges of a uniform hexahedral box: the faces are centred on the edge midpoints") {
    const auto t = make_box(mesh::BoxElements::hexa, {4, 3, 5}, Vec3(1.0, 0.6, 1.5), 0.0, true);
    mesh::DualGeometryOptions with;
    with.edge_moments = mesh::DualGeometryOptions::Moments::always;
    const auto dual = mesh::build_dual_geometry(t.mesh, with);
    REQUIRE(dual.edge_moment.size() == dual.edges.size());
    Real worst = 0;
    for (std::size_t e = 0; e < dual.edges.size(); ++e)
      if (!t.on_boundary[static_cast<std::size_t>(dual.edges[e][0])] &&
          !t.on_boundary[static_cast<std::size_t>(dual.edges[e][1])])
        worst = vehaero::test::max_finite(worst, dual.edge_moment[e].cwiseAbs().maxCoeff());
    // Round-off of moments of size area x spacing ~ 0.1 x 0.3.
    CHECK(worst < 1e-16);
  }
  SECTION("the corrected midpoint flux of a linear field is exact: divergence at interior nodes") {
    const auto elements =
        GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra, mesh::BoxElements::prism,
                 mesh::BoxElements::pyramid, mesh::BoxElements::mixed);
    CAPTURE(mesh::name(elements));
    mesh::BoxSpec spec;
    spec.cells = {4, 5, 3};
    spec.elements = elements;
    mesh::Mesh m = mesh::make_box(spec);
    mesh::perturb_interior_nodes(m, 0.25, 3);
    mesh::DualGeometryOptions always;
    always.edge_moments = mesh::DualGeometryOptions::Moments::always;
    const auto dual = mesh::build_dual_geometry(m, always);
    // u = G x + c: each flat triangle passes A_t . u(c_t) exactly, i.e. the face passes
    // A . u(x_mid) + M : G. Summed over a closed dual cell that is V trace(G) = 6 V. The full
    // (non-symmetric) moment is tested here; the Laplacian test below sees its symmetric part.
    Mat3 G;
    G << 2, 1, -1, 0.5, 3, 0.25, -2, 0.75, 1;
    const Vec3 c(0.1, -0.4, 0.3);
    std::vector<Real> div(static_cast<std::size_t>(m.num_nodes()), 0.0), plain = div;
    for (std::size_t e = 0; e < dual.edges.size(); ++e) {
      const auto [i, j] = dual.edges[e];
      const Vec3 mid = 0.5 * (m.points[static_cast<std::size_t>(i)] + m.points[static_cast<std::size_t>(j)]);
      const Real midpoint = dual.edge_area[e].dot(G * mid + c);
      const Real f = midpoint + (dual.edge_moment[e].array() * G.array()).sum();
      div[static_cast<std::size_t>(i)] += f;
      div[static_cast<std::size_t>(j)] -= f;
      plain[static_cast<std::size_t>(i)] += midpoint;
      plain[static_cast<std::size_t>(j)] -= midpoint;
    }
    const auto interior = mesh::test::interior_nodes(m);
    Real err = 0, err_plain = 0;
    for (Index n = 0; n < m.num_nodes(); ++n)
      if (interior[static_cast<std::size_t>(n)]) {
        const Real v = dual.volume[static_cast<std::size_t>(n)];
        err = vehaero::test::max_finite(err, std::abs(div[static_cast<std::size_t>(n)] / v - G.trace()));
        err_plain = vehaero::test::max_finite(err_plain,
                                              std::abs(plain[static_cast<std::size_t>(n)] / v - G.trace()));
      }
    CAPTURE(err, err_plain);
    CHECK(err < 1e-11);  // round-off of fluxes ~ h^2 over volumes ~ h^3
    // The midpoint rule alone is exact on simplices (the median dual of a tetrahedron is affine
    // exact), not on perturbed hexahedra, prisms or pyramids: there the moments carry it.
    if (elements != mesh::BoxElements::tetra) CHECK(err_plain > 1e-3);
  }
  SECTION(
      "off by default; unless_all_tetra skips tetrahedral meshes; leaving them out changes nothing else") {
    using Moments = mesh::DualGeometryOptions::Moments;
    mesh::DualGeometryOptions unless_tetra;
    unless_tetra.edge_moments = Moments::unless_all_tetra;
    mesh::BoxSpec tets;
    tets.elements = mesh::BoxElements::tetra;
    CHECK(mesh::build_dual_geometry(mesh::make_box(tets), unless_tetra).edge_moment.empty());
    mesh::BoxSpec spec;
    spec.cells = {4, 3, 3};
    spec.elements = mesh::BoxElements::mixed;  // has tetrahedra, but not only
    mesh::Mesh m = mesh::make_box(spec);
    mesh::perturb_interior_nodes(m, 0.2, 5);
    const auto a = mesh::build_dual_geometry(m, unless_tetra), b = mesh::build_dual_geometry(m);
    CHECK(a.edge_moment.size() == a.edges.size());
    CHECK(b.edge_moment.empty());  // the default
    CHECK(a.volume == b.volume);
    CHECK(a.edge_area == b.edge_area);
    CHECK_FALSE(fv::make_geometry(m.points, b).has_edge_moments());
    CHECK(fv::make_geometry(m.points, a).has_edge_moments());
  }
}

TEST_CASE("with dual-face moments the Laplacian of a quadratic is exact on perturbed meshes",
          "[fv][laplacian][moments]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra, mesh::BoxElements::prism,
                                 mesh::BoxElements::mixed);
  const Real perturbation = GENERATE(0.05, 0.2);
  CAPTURE(mesh::name(elements), perturbation);
  Real err[2];
  for (bool moments : {false, true}) {
    const auto t = make_box(elements, {5, 4, 6}, Vec3(1.0, 0.8, 1.2), perturbation, moments);
    const auto phi = test::sample(t, quadratic);
    const auto grad = test::sample_vector(t, quadratic_gradient);  // exact (linear) gradient
    // A variable diffusivity that is constant on the test's nodes would hide nothing; the
    // exactness argument needs gamma constant (gamma_f = mean is exact only for linear gamma x
    // linear flux), so gamma = 2.
    auto gamma = fv::make_scalar("gamma", t.geom.num_nodes);
    Kokkos::deep_copy(gamma, 2.0);
    auto lap = fv::make_scalar("lap", t.geom.num_nodes);
    fv::laplacian(t.geom, gamma, phi, grad, lap);
    err[moments] = worst_error(t, lap, 2 * kHessian.trace(), interior(t)) / (2 * kHessian.trace());
  }
  CAPTURE(err[0], err[1]);
  // Each face flux is the exact flux of the quadratic (the least-squares Hessian of a linear
  // gradient is exact), and the fluxes of a closed dual cell sum to its integral: round-off of
  // fluxes |grad| h^2 over volumes h^3, relative to the Laplacian.
  CHECK(err[1] < 1e-11);
  // Without the moments: exact on tetrahedra only; measured 5.7e-3 .. 3.5e-2 on the others,
  // about 0.15 x the perturbation fraction here.
  if (elements != mesh::BoxElements::tetra) CHECK(err[0] > 0.05 * perturbation);
}

TEST_CASE("Laplacian with least-squares gradients on refined perturbed hexahedra",
          "[fv][laplacian][moments]") {
  // The test_flow setting: random perturbation of 5 % of the spacing, gradients by least squares.
  // Without the moments the pointwise error does not fall under refinement (the O(1) truncation
  // error of the issue, here about 0.25 x the perturbation fraction). With them what is left
  // comes from the least-squares gradients and Hessians of a quadratic (first order on irregular
  // stencils): an O(h) gradient error times the O(perturbation) non-orthogonal part of the area
  // vectors, and an O(perturbation) Hessian error times the O(perturbation) moments, so
  // O(perturbation^2) (about 3 x 0.05^2 here, 16 x more at a 0.2 perturbation: measured in the
  // development runs). It does not fall with h either: exactness for quadratics would need
  // gradients that are exact for quadratics, which edge-neighbour least squares on hexahedra
  // (six neighbours) cannot give.
  const Real perturbation = 0.05;
  std::vector<Real> with, without;
  for (Index n : {8, 16, 24}) {
    for (bool moments : {false, true}) {
      const auto t = make_box(mesh::BoxElements::hexa, {n, n, n}, Vec3(1, 1, 1), perturbation, moments);
      const auto phi = test::sample(t, quadratic);
      auto grad = fv::make_vector("grad", t.geom.num_nodes);
      auto gamma = fv::make_scalar("gamma", t.geom.num_nodes);
      Kokkos::deep_copy(gamma, 1.0);
      auto lap = fv::make_scalar("lap", t.geom.num_nodes);
      fv::least_squares_gradient(t.geom, phi, grad);
      fv::laplacian(t.geom, gamma, phi, grad, lap);
      // Beyond the nodes next to the boundary (one-sided, first-order boundary gradients).
      std::vector<bool> use = interior(t);
      const auto hi = host(t.geom.edge_i), hj = host(t.geom.edge_j);
      for (Index e = 0; e < t.geom.num_edges; ++e) {
        if (t.on_boundary[static_cast<std::size_t>(hi(e))]) use[static_cast<std::size_t>(hj(e))] = false;
        if (t.on_boundary[static_cast<std::size_t>(hj(e))]) use[static_cast<std::size_t>(hi(e))] = false;
      }
      (moments ? with : without).push_back(worst_error(t, lap, kHessian.trace(), use) / kHessian.trace());
    }
  }
  for (std::size_t k = 0; k < with.size(); ++k) {
    CAPTURE(k, without[k], with[k]);
    std::printf("perturbed hexa, least-squares gradients, level %zu: without moments %.3e, with %.3e\n", k,
                without[k], with[k]);
    // Measured without / with: 1.15e-2 / 4.5e-3, 1.43e-2 / 7.5e-3, 1.57e-2 / 9.8e-3 (the maxima
    // grow slowly with the number of random cells sampled).
    CHECK(without[k] > 0.2 * perturbation);  // the inconsistency is really there (it does not fall)
    CHECK(with[k] < 0.7 * without[k]);
    CHECK(with[k] < 5 * perturbation * perturbation);  // O(perturbation^2)
  }
}

TEST_CASE("the Hessian correction on a partitioned geometry needs the halo", "[fv][laplacian][moments]") {
  const auto t = make_box(mesh::BoxElements::hexa, {3, 3, 3}, Vec3(1, 1, 1), 0.1, true);
  mesh::DualGeometryOptions with;
  with.edge_moments = mesh::DualGeometryOptions::Moments::always;
  const auto dual = mesh::build_dual_geometry(t.mesh, with);
  // Pretend the last node is a ghost: its Hessian could not be completed without an exchange.
  const auto g = fv::make_geometry(t.mesh.points, dual, t.geom.num_nodes - 1);
  const auto phi = test::sample(t, quadratic);
  const auto grad = test::sample_vector(t, quadratic_gradient);
  auto gamma = fv::make_scalar("gamma", g.num_nodes);
  Kokkos::deep_copy(gamma, 1.0);
  auto lap = fv::make_scalar("lap", g.num_nodes);
  CHECK_THROWS_AS(fv::laplacian(g, gamma, phi, grad, lap), Error);
  const fv::FieldHalo no_exchange;  // one rank: inactive, so still refused
  CHECK_THROWS_AS(fv::laplacian(g, gamma, phi, grad, lap, &no_exchange), Error);
}

// The laminar channel of test_flow on its perturbed mesh (5 % perturbation), with and without the
// moments; prints the largest velocity error per component (relative to the centreline speed)
// for docs/validation.md:  build/tests/fv/test_fv_diffusion "[poiseuille]" -s
TEST_CASE("Poiseuille channel on a perturbed mesh with and without the moments", "[flow][poiseuille]") {
  using flow::BoundaryCondition;
  Real u_error[2] = {0, 0}, worst[2] = {0, 0};
  for (bool moments : {false, true}) {
    const Real L = 3, H = 1, U = 1, nu = 0.1;
    const auto t = make_box(mesh::BoxElements::hexa, {24, 16, 2}, Vec3(L, H, 0.25), 0.05, moments, 11);
    auto exact = [&](const Vec3& x) { return Vec3(6 * U * x[1] * (H - x[1]) / (H * H), 0, 0); };
    flow::FlowSettings s;
    s.density = 1.2;
    s.kinematic_viscosity = nu;
    s.pressure.rtol = 1e-12;
    s.time_step.target_courant = 0.8;
    s.boundary["xmin"] = BoundaryCondition::velocity_inlet([&](const Vec3& x, Real) { return exact(x); });
    s.boundary["xmax"] = BoundaryCondition::outlet(0.0);
    s.boundary["ymin"] = BoundaryCondition::no_slip();
    s.boundary["ymax"] = BoundaryCondition::no_slip();
    s.boundary["zmin"] = BoundaryCondition::free_slip();
    s.boundary["zmax"] = BoundaryCondition::free_slip();
    flow::IncompressibleFlow solver(t.geom, s);
    auto state = solver.make_state([&](const Vec3&) { return Vec3(U, 0, 0); });
    while (state.time < 6.0) solver.advance(state);  // converged: 12.0 gives the same
    const auto hu = host(state.velocity);
    Real err[3] = {0, 0, 0};
    Index where[3] = {0, 0, 0};
    for (Index n = 0; n < t.geom.num_nodes; ++n) {
      const Vec3 x = t.mesh.points[static_cast<std::size_t>(n)];
      const Vec3 ue = exact(x);
      for (int c = 0; c < 3; ++c)
        if (std::abs(hu(n, c) - ue[c]) > err[c]) {
          err[c] = std::abs(hu(n, c) - ue[c]);
          where[c] = n;
        }
    }
    for (int c = 0; c < 3; ++c) {
      const Vec3 x = t.mesh.points[static_cast<std::size_t>(where[c])];
      std::printf("Poiseuille, moments %s: velocity component %d error %.3e at (%.3f %.3f %.3f)\n",
                  moments ? "on " : "off", c, err[c] / 1.5, x[0], x[1], x[2]);
    }
    u_error[moments] = err[0] / 1.5;
    worst[moments] = vehaero::test::max_finite({err[0], err[1], err[2]}) / 1.5;
  }
  CAPTURE(u_error[0], u_error[1], worst[0], worst[1]);
  // Measured: u 1.40e-3 -> 1.33e-3, but the largest error is in v (1.49e-3 -> 1.48e-3), which
  // the diffusion of u does not drive: it comes from the continuity and pressure coupling (the
  // mass fluxes are edge-midpoint fluxes, which the same face offsets make inconsistent; see
  // docs/validation.md). So the moments improve u only slightly and 1e-3 is not reached.
  CHECK(u_error[1] < u_error[0]);
  CHECK(worst[1] < 2e-3);
}
