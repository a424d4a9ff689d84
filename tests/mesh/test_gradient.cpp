// Reference gradients: least squares exact for linear fields everywhere; Green-Gauss on the median
// dual exact for linear fields at interior nodes of tetrahedral meshes, and at boundary nodes once
// the nodal boundary value is replaced by the exact mean over the node's boundary piece.
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>

#include <Eigen/Geometry>

#include "error_norms.hpp"
#include "mesh_test_helpers.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/mesh/gradient.hpp"

using namespace vehaero;
using namespace vehaero::mesh;
using namespace vehaero::mesh::test;

namespace {

const Vec3 kGrad(2.0, -1.5, 0.7);
Real linear(const Vec3& x) {
  return 3.0 + kGrad.dot(x);
}

std::vector<Real> sample(const Mesh& mesh) {
  std::vector<Real> phi(mesh.num_nodes());
  for (Index i = 0; i < mesh.num_nodes(); ++i) phi[i] = linear(mesh.points[i]);
  return phi;
}

/// Per node, the boundary term that makes Green-Gauss exact for linear fields on tetrahedra: on a
/// triangle face (a, b, c) with outward area vector S, node a's piece S / 3 carries the value
/// (6 phi_a + phi_b + phi_c) / 8 instead of phi_a. Derivation: in a tetrahedron the median-dual
/// area of edge ij is (S_i - S_j) / 12 (S_k the outward area of the face opposite k), so the edge
/// sum differs from (V_T / 4) grad phi by exactly these face terms, which cancel between the two
/// tetrahedra of an interior face (the reason interior nodes are exact) and remain at the boundary.
std::vector<Vec3> linear_exact_boundary_term(const Mesh& mesh, const std::vector<Real>& phi) {
  std::vector<Vec3> sum(mesh.num_nodes(), Vec3::Zero());
  for (Index f = 0; f < mesh.num_boundary_faces(); ++f) {
    const NodeList n = mesh.boundary_face(f);
    REQUIRE(n.size == 3);
    const Vec3 area =
        0.5 * (mesh.points[n[1]] - mesh.points[n[0]]).cross(mesh.points[n[2]] - mesh.points[n[0]]);
    for (int k = 0; k < 3; ++k)
      sum[n[k]] += (6.0 * phi[n[k]] + phi[n[(k + 1) % 3]] + phi[n[(k + 2) % 3]]) / 8.0 * (area / 3.0);
  }
  return sum;
}

}  // namespace

// Round-off: gradients are differences of values |phi| ~ 5 over spacings h ~ 0.1, so errors of a
// few 1e-14 |grad| are expected; 1e-11 is far below any discretisation error (~1e-2 here).
constexpr Real kExactTol = 1e-11;

TEST_CASE("least-squares gradient of a linear field is exact at every node", "[mesh][gradient]") {
  const BoxElements kind = GENERATE(BoxElements::hexa, BoxElements::tetra, BoxElements::prism,
                                    BoxElements::pyramid, BoxElements::mixed);
  const bool perturbed = GENERATE(false, true);
  const LsqWeighting weighting = GENERATE(LsqWeighting::unweighted, LsqWeighting::inverse_distance,
                                          LsqWeighting::inverse_distance_squared);
  Mesh mesh = make_box(test_box(kind));
  if (perturbed) perturb_interior_nodes(mesh, 0.2, 4242);
  const DualGeometry dual = build_dual_geometry(mesh);
  const LeastSquaresGradient lsq(mesh.points, dual.edges, weighting);
  const std::vector<Vec3> g = lsq(sample(mesh));
  INFO(kind_name(kind) << (perturbed ? " perturbed" : ""));
  Real worst = 0;
  for (Index i = 0; i < mesh.num_nodes(); ++i)
    worst = vehaero::test::max_finite(worst, (g[i] - kGrad).norm() / kGrad.norm());
  CHECK(worst < kExactTol);
}

TEST_CASE("least-squares gradient is not exact for a quadratic field", "[mesh][gradient]") {
  // Guards the test above against a gradient that returns the right answer for any input.
  Mesh mesh = make_box(test_box(BoxElements::hexa));
  perturb_interior_nodes(mesh, 0.2, 1);
  const DualGeometry dual = build_dual_geometry(mesh);
  std::vector<Real> phi(mesh.num_nodes());
  for (Index i = 0; i < mesh.num_nodes(); ++i) phi[i] = mesh.points[i].squaredNorm();
  const std::vector<Vec3> g = LeastSquaresGradient(mesh.points, dual.edges)(phi);
  Real worst = 0;
  for (Index i = 0; i < mesh.num_nodes(); ++i)
    worst = vehaero::test::max_finite(worst, (g[i] - 2.0 * mesh.points[i]).norm());
  CHECK(worst > 1e-3);  // first order at boundary and distorted nodes
  CHECK(worst < 1.0);   // but a gradient, not noise: O(h) with h ~ 0.3
}

TEST_CASE("least-squares gradient refuses a node whose neighbours do not span 3-D", "[mesh][gradient]") {
  const std::vector<Vec3> points{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  const std::vector<std::array<Index, 2>> edges{{0, 1}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
  CHECK_THROWS_WITH(LeastSquaresGradient(points, edges),
                    Catch::Matchers::ContainsSubstring("edge neighbours of node 0 do not span 3-D"));
}

TEST_CASE("Green-Gauss on the median dual is exact for linear fields on tetrahedral meshes",
          "[mesh][gradient]") {
  const bool perturbed = GENERATE(false, true);
  Mesh mesh = make_box(test_box(BoxElements::tetra));
  if (perturbed) perturb_interior_nodes(mesh, 0.2, 2024);
  const DualGeometry dual = build_dual_geometry(mesh);
  const std::vector<Real> phi = sample(mesh);
  const std::vector<Vec3> g = green_gauss_gradient(dual, phi);
  const std::vector<char> interior = interior_nodes(mesh);
  INFO((perturbed ? "perturbed" : "regular"));

  SECTION("interior nodes") {
    Real worst = 0;
    for (Index i = 0; i < mesh.num_nodes(); ++i)
      if (interior[i]) worst = vehaero::test::max_finite(worst, (g[i] - kGrad).norm() / kGrad.norm());
    CHECK(worst < kExactTol);
  }
  SECTION("boundary nodes: exact with the boundary value (6 phi_a + phi_b + phi_c) / 8") {
    // Neither the nodal value (the formula of green_gauss_gradient) nor the exact mean of phi over
    // the node's boundary piece makes boundary nodes exact; this weighting does.
    const std::vector<Vec3> closed_b = linear_exact_boundary_term(mesh, phi);
    std::vector<Vec3> nodal_b(mesh.num_nodes(), Vec3::Zero());
    for (const BoundaryPatchGeometry& bp : dual.patches)
      for (std::size_t s = 0; s < bp.nodes.size(); ++s) nodal_b[bp.nodes[s]] += phi[bp.nodes[s]] * bp.area[s];
    Real worst_corrected = 0, worst_plain = 0;
    for (Index i = 0; i < mesh.num_nodes(); ++i) {
      if (interior[i]) continue;
      const Vec3 corrected = g[i] + (closed_b[i] - nodal_b[i]) / dual.volume[i];
      worst_corrected = vehaero::test::max_finite(worst_corrected, (corrected - kGrad).norm() / kGrad.norm());
      worst_plain = vehaero::test::max_finite(worst_plain, (g[i] - kGrad).norm() / kGrad.norm());
    }
    CHECK(worst_corrected < kExactTol);
    CHECK(worst_plain > 0.1);  // the plain nodal boundary value is an O(1) error of the gradient
  }
  SECTION("boundary nodes on one flat side are exact for a field constant on that side") {
    // phi = x: constant on xmin and xmax, so phi_i A_b is the exact boundary integral there.
    std::vector<Real> px(mesh.num_nodes());
    for (Index i = 0; i < mesh.num_nodes(); ++i) px[i] = mesh.points[i].x();
    const std::vector<Vec3> gx = green_gauss_gradient(dual, px);
    std::vector<int> patches_at(mesh.num_nodes(), 0);
    for (const BoundaryPatchGeometry& bp : dual.patches)
      for (Index v : bp.nodes) ++patches_at[v];
    const auto on = [&](int p, Index v) {
      const auto& n = dual.patches[p].nodes;
      return std::binary_search(n.begin(), n.end(), v);
    };
    int checked = 0;
    for (Index i = 0; i < mesh.num_nodes(); ++i)
      if (patches_at[i] == 1 && (on(0, i) || on(1, i))) {
        REQUIRE((gx[i] - Vec3(1, 0, 0)).norm() < kExactTol);
        ++checked;
      }
    CHECK(checked == 2 * 3 * 2);  // (ny - 1) (nz - 1) nodes on each of xmin and xmax
  }
}

TEST_CASE("Green-Gauss on hexahedra and prisms: exact on regular boxes only", "[mesh][gradient]") {
  // Beyond tetrahedra: on the regular (graded, unperturbed) boxes the interior nodes are exact too
  // (each axis has a mirror-symmetric stencil); once the nodes are perturbed GG has an O(1) error
  // for linear fields, so least squares is the operator that is exact on general meshes.
  const BoxElements kind = GENERATE(BoxElements::hexa, BoxElements::prism);
  Mesh mesh = make_box(test_box(kind));
  const std::vector<char> interior = interior_nodes(mesh);
  const auto worst_interior = [&](const Mesh& m) {
    const DualGeometry dual = build_dual_geometry(m);
    const std::vector<Vec3> g = green_gauss_gradient(dual, sample(m));
    Real worst = 0;
    for (Index i = 0; i < m.num_nodes(); ++i)
      if (interior[i]) worst = vehaero::test::max_finite(worst, (g[i] - kGrad).norm() / kGrad.norm());
    return worst;
  };
  INFO(kind_name(kind));
  CHECK(worst_interior(mesh) < kExactTol);
  perturb_interior_nodes(mesh, 0.2, 5);
  CHECK(worst_interior(mesh) > 1e-3);  // measured ~0.09 (hexa) and ~0.08 (prism)
}
