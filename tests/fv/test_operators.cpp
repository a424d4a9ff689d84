// Tests of the edge-based finite-volume operators against exact solutions and conservation
// identities on hexahedral, tetrahedral and prismatic boxes, with and without perturbation.
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>
#include <utility>

#include "error_message.hpp"
#include "error_norms.hpp"
#include "fv_test_meshes.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/fv/edge_loop.hpp"
#include "vehaero/fv/operators.hpp"
#include "vehaero/mesh/gradient.hpp"

using namespace vehaero;
using test::host;
using test::make_test_box;
using test::sample;
using test::sample_vector;

namespace {

const char* name_of(mesh::BoxElements e) {
  switch (e) {
    case mesh::BoxElements::hexa:
      return "hexa";
    case mesh::BoxElements::tetra:
      return "tetra";
    case mesh::BoxElements::prism:
      return "prism";
    default:
      return "mixed";
  }
}

Real linear(const Vec3& x) {
  return 1.5 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[2];
}
const Vec3 kLinearGradient(2.0, -3.0, 0.5);

}  // namespace

TEST_CASE("least-squares gradient is exact for linear fields at every node", "[fv][gradient]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra, mesh::BoxElements::prism,
                                 mesh::BoxElements::mixed);
  const Real perturbation = GENERATE(0.0, 0.2);
  CAPTURE(name_of(elements), perturbation);
  const auto t = make_test_box(elements, 5, perturbation);
  const auto phi = sample(t, linear);
  auto grad = fv::make_vector("grad", t.geom.num_nodes);
  fv::least_squares_gradient(t.geom, phi, grad);
  const auto h = host(grad);
  Real err = 0;
  for (Index n = 0; n < t.geom.num_nodes; ++n)
    for (int d = 0; d < 3; ++d) err = vehaero::test::max_finite(err, std::abs(h(n, d) - kLinearGradient[d]));
  // The normal equations are solved by an explicit inverse of a well-conditioned 3x3 matrix:
  // round-off only (|grad| = 3.6).
  CHECK(err < 1e-12);

  // The vector form gives the same per component.
  const auto u = sample_vector(t, [](const Vec3& x) { return Vec3(linear(x), 2 * linear(x), x[2]); });
  auto gu = fv::make_tensor("gu", t.geom.num_nodes);
  fv::least_squares_gradient(t.geom, u, gu);
  const auto hu = host(gu);
  Real erru = 0;
  for (Index n = 0; n < t.geom.num_nodes; ++n)
    for (int d = 0; d < 3; ++d) {
      erru = vehaero::test::max_finite(erru, std::abs(hu(n, 0, d) - kLinearGradient[d]));
      erru = vehaero::test::max_finite(erru, std::abs(hu(n, 1, d) - 2 * kLinearGradient[d]));
      erru = vehaero::test::max_finite(erru, std::abs(hu(n, 2, d) - (d == 2 ? 1.0 : 0.0)));
    }
  CHECK(erru < 1e-12);
}

// The edge-midpoint Green-Gauss sum equals the P1 (volume-averaged element) gradient on simplices,
// so it is exact for linear fields on any tetrahedral mesh; on hexahedra and prisms it is exact
// only where the dual is symmetric (an unperturbed box): on perturbed hexahedra the dual-face
// centroids move off the edge midpoints and the error is O(perturbation), which is why the
// non-orthogonal corrections use the least-squares gradient.
TEST_CASE("Green-Gauss gradient is exact for linear fields at interior nodes", "[fv][gradient]") {
  const auto [elements, perturbation] =
      GENERATE(std::pair{mesh::BoxElements::tetra, 0.0}, std::pair{mesh::BoxElements::tetra, 0.2},
               std::pair{mesh::BoxElements::hexa, 0.0}, std::pair{mesh::BoxElements::prism, 0.0});
  CAPTURE(name_of(elements), perturbation);
  const auto t = make_test_box(elements, 5, perturbation);
  const auto phi = sample(t, linear);
  auto grad = fv::make_vector("grad", t.geom.num_nodes);
  fv::green_gauss_gradient(t.geom, phi, grad);
  const auto h = host(grad);
  Real err_interior = 0, err_boundary = 0;
  for (Index n = 0; n < t.geom.num_nodes; ++n)
    for (int d = 0; d < 3; ++d) {
      const Real e = std::abs(h(n, d) - kLinearGradient[d]);
      (t.on_boundary[static_cast<std::size_t>(n)] ? err_boundary : err_interior) =
          std::max(e, t.on_boundary[static_cast<std::size_t>(n)] ? err_boundary : err_interior);
    }
  CHECK(err_interior < 1e-12);
}

TEST_CASE("divergence of edge fluxes is conservative and exact for linear velocity", "[fv][divergence]") {
  const auto [elements, perturbation] =
      GENERATE(std::pair{mesh::BoxElements::tetra, 0.2}, std::pair{mesh::BoxElements::hexa, 0.2},
               std::pair{mesh::BoxElements::hexa, 0.0}, std::pair{mesh::BoxElements::mixed, 0.1});
  CAPTURE(name_of(elements), perturbation);
  const auto t = make_test_box(elements, 6, perturbation);
  // div u = 2 + 3 + 1 = 6.
  const auto u =
      sample_vector(t, [](const Vec3& x) { return Vec3(2 * x[0] + x[1], 3 * x[1] - x[2], x[2] + x[0]); });
  auto fe = fv::make_scalar("fe", t.geom.num_edges);
  auto fb = fv::make_scalar("fb", t.geom.num_boundary);
  auto div = fv::make_scalar("div", t.geom.num_nodes);
  fv::edge_flux_of(t.geom, u, 1.0, fe);
  fv::boundary_flux_of(t.geom, u, 1.0, fb);
  fv::divergence(t.geom, fe, fb, div);
  // Conservation: the edge fluxes cancel in pairs, leaving the boundary outflow (round-off of
  // a sum of O(1) terms).
  CHECK(std::abs(fv::sum(div) - fv::sum(fb)) < 1e-13);
  // Gauss: the boundary outflow of a linear field through the box's flat sides is exact
  // (each side's area vectors sum to the side's area) and equals 6 * volume = 6.
  CHECK(std::abs(fv::sum(fb) - 6.0) < 1e-12);
  // At interior nodes the edge sum is V_i * trace(Green-Gauss gradient): exact where that is.
  if (elements == mesh::BoxElements::tetra || perturbation == 0.0) {
    const auto hd = host(div), hv = host(t.geom.volume);
    Real err = 0;
    for (Index n = 0; n < t.geom.num_nodes; ++n)
      if (!t.on_boundary[static_cast<std::size_t>(n)])
        err = vehaero::test::max_finite(err, std::abs(hd(n) / hv(n) - 6.0));
    CHECK(err < 1e-11);
  }
}

TEST_CASE("Laplacian with non-orthogonal correction", "[fv][laplacian]") {
  SECTION("zero for linear fields at interior nodes of perturbed meshes") {
    const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra,
                                   mesh::BoxElements::prism, mesh::BoxElements::mixed);
    CAPTURE(name_of(elements));
    const auto t = make_test_box(elements, 5, 0.2);
    const auto phi = sample(t, linear);
    auto grad = fv::make_vector("grad", t.geom.num_nodes);
    auto gamma = fv::make_scalar("gamma", t.geom.num_nodes);
    Kokkos::deep_copy(gamma, 1.0);
    auto lap = fv::make_scalar("lap", t.geom.num_nodes);
    fv::least_squares_gradient(t.geom, phi, grad);
    fv::laplacian(t.geom, gamma, phi, grad, lap);
    const auto hl = host(lap), hv = host(t.geom.volume);
    Real err = 0;
    for (Index n = 0; n < t.geom.num_nodes; ++n)
      if (!t.on_boundary[static_cast<std::size_t>(n)])
        err = vehaero::test::max_finite(err, std::abs(hl(n)) / hv(n));
    // Each face flux is exact (grad phi . A) and a closed dual cell has sum A = 0: round-off
    // of fluxes of size |grad phi| h^2 divided by h^3.
    CHECK(err < 1e-10);
    // Without the correction (the compact two-point part alone) the error is O(1) here, so the
    // check above does test the correction.
    auto zero = fv::make_vector("zero", t.geom.num_nodes);
    fv::laplacian(t.geom, gamma, phi, zero, lap);
    const auto hl0 = host(lap);
    Real err0 = 0;
    for (Index n = 0; n < t.geom.num_nodes; ++n)
      if (!t.on_boundary[static_cast<std::size_t>(n)])
        err0 = vehaero::test::max_finite(err0, std::abs(hl0(n)) / hv(n));
    CHECK(err0 > 0.1);
  }
  SECTION("a quadratic field on refined meshes") {
    const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
    CAPTURE(name_of(elements));
    // phi = x^2 + 2 y^2 + 3 z^2 + xy: Laplacian 12, with a variable diffusivity gamma = 1 + x
    // div(gamma grad phi) = gamma * 12 + dphi/dx = 12 (1 + x) + 2x + y.
    auto quad = [](const Vec3& x) { return x[0] * x[0] + 2 * x[1] * x[1] + 3 * x[2] * x[2] + x[0] * x[1]; };
    auto exact = [](const Vec3& x) { return 12 * (1 + x[0]) + 2 * x[0] + x[1]; };
    std::vector<Real> errors;
    for (Index n : {4, 8, 16}) {
      const auto t = make_test_box(elements, n, 0.0);
      const auto phi = sample(t, quad);
      const auto gamma = sample(t, [](const Vec3& x) { return 1 + x[0]; });
      auto grad = fv::make_vector("grad", t.geom.num_nodes);
      auto lap = fv::make_scalar("lap", t.geom.num_nodes);
      fv::least_squares_gradient(t.geom, phi, grad);
      fv::laplacian(t.geom, gamma, phi, grad, lap);
      const auto hl = host(lap), hv = host(t.geom.volume);
      // Nodes next to the boundary use the one-sided (first-order) least-squares gradients of
      // boundary nodes in their correction; the operator test looks at the nodes beyond them.
      std::vector<bool> near = t.on_boundary;
      const auto hi = host(t.geom.edge_i), hj = host(t.geom.edge_j);
      for (Index e = 0; e < t.geom.num_edges; ++e) {
        if (t.on_boundary[static_cast<std::size_t>(hi(e))]) near[static_cast<std::size_t>(hj(e))] = true;
        if (t.on_boundary[static_cast<std::size_t>(hj(e))]) near[static_cast<std::size_t>(hi(e))] = true;
      }
      Real err = 0;
      for (Index k = 0; k < t.geom.num_nodes; ++k)
        if (!near[static_cast<std::size_t>(k)])
          err = vehaero::test::max_finite(
              err, std::abs(hl(k) / hv(k) - exact(t.mesh.points[static_cast<std::size_t>(k)])));
      errors.push_back(err);
    }
    CAPTURE(errors[0], errors[1], errors[2]);
    // Second order on these regular meshes: halving h cuts the error by about 4 (>= 3.5
    // allows for the pre-asymptotic first refinement); or the error is round-off already.
    for (int k = 1; k < 3; ++k) CHECK((errors[k] < 1e-10 || errors[k - 1] / errors[k] > 3.5));
  }
}

TEST_CASE("convection: conservation, central exactness and the upwind blend", "[fv][convection]") {
  const auto [elements, perturbation] =
      GENERATE(std::pair{mesh::BoxElements::tetra, 0.2}, std::pair{mesh::BoxElements::hexa, 0.2},
               std::pair{mesh::BoxElements::hexa, 0.0});
  CAPTURE(name_of(elements), perturbation);
  const auto t = make_test_box(elements, 6, perturbation);
  const Vec3 c(1.0, -0.5, 0.25);
  const auto u = sample_vector(t, [&](const Vec3&) { return c; });
  auto fe = fv::make_scalar("fe", t.geom.num_edges);
  auto fb = fv::make_scalar("fb", t.geom.num_boundary);
  fv::edge_flux_of(t.geom, u, 1.0, fe);
  fv::boundary_flux_of(t.geom, u, 1.0, fb);
  const auto phi = sample(t, linear);
  const auto v = sample_vector(t, [](const Vec3& x) { return Vec3(linear(x), x[0] * x[1], 1.0); });
  auto out = fv::make_scalar("out", t.geom.num_nodes);
  auto out_c = fv::make_scalar("out_c", t.geom.num_nodes);
  auto out_u = fv::make_scalar("out_u", t.geom.num_nodes);
  auto vout = fv::make_vector("vout", t.geom.num_nodes);

  // Conservation: sum over nodes = boundary outflow of phi.
  fv::convection(t.geom, fe, fb, phi, 0.05, out);
  auto hb = host(fb);
  auto hphi = host(phi);
  auto hbn = host(t.geom.boundary_node);
  Real boundary = 0;
  for (Index b = 0; b < t.geom.num_boundary; ++b) boundary += hb(b) * hphi(hbn(b));
  CHECK(std::abs(fv::sum(out) - boundary) < 1e-12);

  // The blend is linear in the upwind fraction: conv(beta) = (1 - beta) conv(0) + beta conv(1).
  fv::convection(t.geom, fe, fb, phi, 0.0, out_c);
  fv::convection(t.geom, fe, fb, phi, 1.0, out_u);
  const auto h = host(out), hc = host(out_c), hu = host(out_u), hv = host(t.geom.volume);
  Real blend = 0, upwind_effect = 0, central = 0;
  for (Index n = 0; n < t.geom.num_nodes; ++n) {
    blend = vehaero::test::max_finite(blend, std::abs(h(n) - (0.95 * hc(n) + 0.05 * hu(n))));
    upwind_effect = vehaero::test::max_finite(upwind_effect, std::abs(hu(n) - hc(n)));
    // Central, constant velocity: (1/V) sum_j (c . A) phi_f = c . (Green-Gauss gradient).
    if (!t.on_boundary[static_cast<std::size_t>(n)] &&
        (elements == mesh::BoxElements::tetra || perturbation == 0.0))
      central = vehaero::test::max_finite(central, std::abs(hc(n) / hv(n) - c.dot(kLinearGradient)));
  }
  CHECK(blend < 1e-13);
  CHECK(upwind_effect > 1e-3);  // the upwind part does change the result (the test can fail)
  CHECK(central < 1e-11);

  // Vector form = scalar form per component; a constant component is carried as constant * div.
  fv::convection(t.geom, fe, fb, v, 0.05, vout);
  const auto hvo = host(vout);
  auto div = fv::make_scalar("div", t.geom.num_nodes);
  fv::divergence(t.geom, fe, fb, div);
  const auto hdiv = host(div);
  Real vec = 0;
  for (Index n = 0; n < t.geom.num_nodes; ++n) {
    vec = vehaero::test::max_finite(vec, std::abs(hvo(n, 0) - h(n)));
    vec = vehaero::test::max_finite(vec, std::abs(hvo(n, 2) - hdiv(n)));
  }
  CHECK(vec < 1e-14);
}

namespace {

/// The edge-loop driver against a plain edge-by-edge sum on the host: `out` is first filled with
/// `prefill` (a result to be overwritten, or one to be added to), flux(e, i, j, c) is the flux of
/// component c. Returns the largest difference relative to the largest value.
template <int N, fv::EdgeScatter S, fv::EdgeOutput mode, class Out>
Real driver_defect(const fv::Geometry& g, const Out& out, Real prefill) {
  Kokkos::deep_copy(out, prefill);
  const fv::VectorField delta = g.edge_delta;
  // A flux that differs per edge, per end and per component, so that a wrong node, sign or
  // component shows.
  auto flux_of = [](Index e, Index i, Index j, int c, Real dx) {
    return (1 + c) * dx + 1e-3 * e - 2e-3 * i + 3e-4 * j * (c + 1);
  };
  fv::scatter_edges<N, S, mode>(
      "test::driver", g, out, KOKKOS_LAMBDA(Index e, Index i, Index j, Real * f) {
        for (int c = 0; c < N; ++c) f[c] = flux_of(e, i, j, c, delta(e, c % 3));
      });
  const auto hi = host(g.edge_i), hj = host(g.edge_j);
  const auto hd = host(g.edge_delta);
  std::vector<Real> expected(static_cast<std::size_t>(g.num_nodes) * N,
                             mode == fv::EdgeOutput::add ? prefill : 0.0);
  for (Index e = 0; e < g.num_edges; ++e)
    for (int c = 0; c < N; ++c) {
      const Real f = flux_of(e, hi(e), hj(e), c, hd(e, c % 3));
      expected[static_cast<std::size_t>(hi(e)) * N + c] += f;
      expected[static_cast<std::size_t>(hj(e)) * N + c] += S == fv::EdgeScatter::antisymmetric ? -f : f;
    }
  const auto h = host(out);
  Real defect = 0, scale = 0;
  for (Index n = 0; n < g.num_nodes; ++n)
    for (int c = 0; c < N; ++c) {
      Real got = 0;
      if constexpr (Out::rank == 1)
        got = h(n);
      else if constexpr (Out::rank == 2)
        got = h(n, c);
      else
        got = h(n, c / 3, c % 3);
      const Real want = expected[static_cast<std::size_t>(n) * N + c];
      defect = vehaero::test::max_finite(defect, std::abs(got - want));
      scale = vehaero::test::max_finite(scale, std::abs(want));
    }
  return defect / scale;
}

}  // namespace

TEST_CASE("edge-loop driver: every edge's flux on both ends, overwriting or adding", "[fv][edge_loop]") {
  // Perturbed tetrahedra: rows of different lengths, and nodes whose own row is empty (the last
  // node) but that receive fluxes from other rows.
  const auto t = make_test_box(mesh::BoxElements::tetra, 5, 0.2);
  const fv::Geometry& g = t.geom;
  auto scalar = fv::make_scalar("s", g.num_nodes);
  auto vector = fv::make_vector("v", g.num_nodes);
  auto tensor = fv::make_tensor("t", g.num_nodes);
  using fv::EdgeOutput;
  using fv::EdgeScatter;
  // Overwrite: what the field held before (here 1e6, far larger than any sum) must be gone.
  CHECK(driver_defect<1, EdgeScatter::antisymmetric, EdgeOutput::overwrite>(g, scalar, 1e6) < 1e-14);
  CHECK(driver_defect<3, EdgeScatter::antisymmetric, EdgeOutput::overwrite>(g, vector, 1e6) < 1e-14);
  CHECK(driver_defect<9, EdgeScatter::symmetric, EdgeOutput::overwrite>(g, tensor, -1e6) < 1e-14);
  CHECK(driver_defect<3, EdgeScatter::symmetric, EdgeOutput::overwrite>(g, vector, 1e6) < 1e-14);
  // Add: the sums land on top of what was there.
  CHECK(driver_defect<1, EdgeScatter::symmetric, EdgeOutput::add>(g, scalar, 0.5) < 1e-14);
  CHECK(driver_defect<3, EdgeScatter::antisymmetric, EdgeOutput::add>(g, vector, -2.0) < 1e-14);
  CHECK(driver_defect<9, EdgeScatter::antisymmetric, EdgeOutput::add>(g, tensor, 3.0) < 1e-14);
}

TEST_CASE("make_geometry rejects inconsistent input with a message", "[fv][geometry]") {
  auto t = make_test_box(mesh::BoxElements::hexa, 2, 0.0);
  auto dual = mesh::build_dual_geometry(t.mesh);
  auto points = t.mesh.points;
  points.pop_back();
  CHECK_THROWS_AS(fv::make_geometry(points, dual), vehaero::Error);
  auto unsorted = dual;  // the edge loops need the edges grouped by their first node
  std::swap(unsorted.edges.front(), unsorted.edges.back());
  std::swap(unsorted.edge_area.front(), unsorted.edge_area.back());
  if (!unsorted.edge_moment.empty()) std::swap(unsorted.edge_moment.front(), unsorted.edge_moment.back());
  CHECK_THAT(test::error_of([&] { fv::make_geometry(t.mesh.points, unsorted); }),
             Catch::Matchers::ContainsSubstring("must be sorted by their first node"));
  dual.edge_area[0] = -dual.edge_area[0];
  CHECK_THROWS_AS(fv::make_geometry(t.mesh.points, dual), vehaero::Error);
  CHECK_THROWS_AS(t.geom.patch_index("inlet"), vehaero::Error);
  CHECK(t.geom.patch_index("xmax") == 1);
}

TEST_CASE("Kokkos gradients match the serial reference operators of the mesh module", "[fv][gradient]") {
  // Same formulas, different code (edge-loop kernels with scatter vs plain loops): on a
  // nonlinear field and every element type they must agree to round-off.
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra, mesh::BoxElements::mixed);
  CAPTURE(name_of(elements));
  auto t = make_test_box(elements, 5, 0.2);
  const auto dual = mesh::build_dual_geometry(t.mesh);
  auto f = [](const Vec3& x) { return std::sin(3 * x[0]) * std::exp(x[1]) + x[2] * x[2] * x[0]; };
  std::vector<Real> phi_host;
  for (const auto& x : t.mesh.points) phi_host.push_back(f(x));
  const auto phi = sample(t, f);
  auto grad = fv::make_vector("grad", t.geom.num_nodes);

  const auto gg_ref = mesh::green_gauss_gradient(dual, phi_host);
  fv::green_gauss_gradient(t.geom, phi, grad);
  auto h = host(grad);
  Real err = 0;
  for (Index n = 0; n < t.geom.num_nodes; ++n)
    for (int d = 0; d < 3; ++d)
      err = vehaero::test::max_finite(err, std::abs(h(n, d) - gg_ref[static_cast<std::size_t>(n)][d]));
  CHECK(err < 1e-11);

  const mesh::LeastSquaresGradient ls_ref(t.mesh.points, dual.edges);
  const auto ls = ls_ref(phi_host);
  fv::least_squares_gradient(t.geom, phi, grad);
  h = host(grad);
  err = 0;
  for (Index n = 0; n < t.geom.num_nodes; ++n)
    for (int d = 0; d < 3; ++d)
      err = vehaero::test::max_finite(err, std::abs(h(n, d) - ls[static_cast<std::size_t>(n)][d]));
  CHECK(err < 1e-11);
}
