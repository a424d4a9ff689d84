// The box generator: element and face counts, grading, conformity (checked by the quality checks),
// the mixed layout's four element types, bad specs, and the node perturbation.
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>

#include "mesh_test_helpers.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/mesh/quality.hpp"

using namespace vehaero;
using namespace vehaero::mesh;
using namespace vehaero::mesh::test;
using Catch::Matchers::ContainsSubstring;

TEST_CASE("box element and boundary-face counts", "[mesh][box]") {
  const BoxElements kind =
      GENERATE(BoxElements::hexa, BoxElements::tetra, BoxElements::prism, BoxElements::pyramid);
  const BoxSpec spec = test_box(kind);  // 5 x 4 x 3 cells
  const Mesh mesh = make_box(spec);
  const Index cells = 5 * 4 * 3;
  const auto counts = mesh.count_by_type();
  std::array<Index, 6> faces{};
  for (int p : mesh.face_patch) ++faces[p];
  CHECK(mesh.num_nodes() == 6 * 5 * 4 + (kind == BoxElements::pyramid ? cells : 0));
  REQUIRE(mesh.patch_names == std::vector<std::string>{"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"});
  if (kind == BoxElements::hexa) {
    CHECK(counts[static_cast<int>(ElementType::hexa8)] == cells);
    CHECK(faces == std::array<Index, 6>{12, 12, 15, 15, 20, 20});
  } else if (kind == BoxElements::tetra) {
    CHECK(counts[static_cast<int>(ElementType::tetra4)] == 6 * cells);
    CHECK(faces == std::array<Index, 6>{24, 24, 30, 30, 40, 40});
  } else if (kind == BoxElements::pyramid) {
    CHECK(counts[static_cast<int>(ElementType::pyramid5)] == 6 * cells);
    CHECK(faces == std::array<Index, 6>{12, 12, 15, 15, 20, 20});
  } else {
    CHECK(counts[static_cast<int>(ElementType::prism6)] == 2 * cells);
    CHECK(faces == std::array<Index, 6>{12, 12, 15, 15, 40, 40});  // z sides are triangles
  }
  CHECK_NOTHROW(check_mesh(mesh, build_dual_geometry(mesh)));
}

TEST_CASE("mixed box: all four element types, conforming", "[mesh][box]") {
  BoxSpec spec;
  spec.cells = {8, 3, 2};
  spec.elements = BoxElements::mixed;
  const Mesh mesh = make_box(spec);
  const auto counts = mesh.count_by_type();
  // Slabs of 2 columns: hexa, prism, pyramid (6 per cell; in the last column one of the 6 is split
  // into 2 tetrahedra), tetra. Each column has 3 x 2 = 6 cells.
  CHECK(counts[static_cast<int>(ElementType::hexa8)] == 12);
  CHECK(counts[static_cast<int>(ElementType::prism6)] == 24);
  CHECK(counts[static_cast<int>(ElementType::pyramid5)] == 6 * 6 + 6 * 5);
  CHECK(counts[static_cast<int>(ElementType::tetra4)] == 6 * 2 + 12 * 6);
  CHECK(mesh.num_nodes() == 9 * 4 * 3 + 12);  // lattice plus one centre per pyramid cell
  // Conformity: no open face, no face used thrice, every boundary face found, dual cells closed.
  const MeshQualityReport report = assess_mesh(mesh, nullptr);
  INFO(report.summary());
  CHECK(report.ok());
  CHECK_THROWS_WITH(make_box(BoxSpec{{3, 2, 2}, Vec3(1, 1, 1), Vec3::Zero(), {1, 1, 1}, BoxElements::mixed}),
                    ContainsSubstring("mixed layout needs at least 4 cells along x"));
}

TEST_CASE("graded axes follow a geometric progression", "[mesh][box]") {
  const std::vector<Real> x = graded_axis(6, -1.0, 3.0, 4.0);
  REQUIRE(x.size() == 7);
  CHECK(x.front() == -1.0);
  CHECK(x.back() == 2.0);
  const Real r = std::pow(4.0, 1.0 / 5.0);
  for (int i = 1; i < 6; ++i) CHECK(std::abs((x[i + 1] - x[i]) / (x[i] - x[i - 1]) - r) < 1e-12);
  CHECK(std::abs((x[6] - x[5]) / (x[1] - x[0]) - 4.0) < 1e-12);
  const std::vector<Real> u = graded_axis(4, 0.0, 2.0, 1.0);
  CHECK(u == std::vector<Real>{0.0, 0.5, 1.0, 1.5, 2.0});
}

TEST_CASE("clustered axes: tanh stretching at both ends, first cell as asked, symmetric", "[mesh][box]") {
  // A channel's wall-normal axis: 48 cells over [-1, 1], first cell 1/180 (y+ = 1 at Re_tau 180).
  const Index n = GENERATE(Index{3}, Index{7}, Index{48});
  const Real first = GENERATE(1.0 / 180.0, 0.02);
  CAPTURE(n, first);
  const Real origin = -1.0, length = 2.0;
  const std::vector<Real> y = clustered_axis(n, origin, length, first);
  REQUIRE(y.size() == static_cast<std::size_t>(n) + 1);
  CHECK(y.front() == origin);
  CHECK(y.back() == origin + length);
  // First and last cell as asked (the stretching is solved by bisection to round-off).
  CHECK(std::abs((y[1] - y[0]) - first) < 1e-13);
  CHECK(std::abs((y[n] - y[n - 1]) - first) < 1e-13);
  // Symmetric: offsets from the two ends add up to the length (mirrored by construction, so the
  // remainder is the round-off of origin + s).
  for (Index i = 0; i <= n; ++i) CHECK(std::abs((y[i] - origin) + (y[n - i] - origin) - length) < 1e-15);
  // Every node where the textbook form (L / 2) (1 + tanh(g (2i/n - 1)) / tanh g) puts it, with g
  // found independently here (long double bisection on the textbook form's first cell).
  using LD = long double;
  const auto offset = [&](LD g, Index i) {
    return LD(0.5) * (1 + std::tanh(g * (LD(2) * i / n - 1)) / std::tanh(g));
  };
  LD lo = 1e-6L, hi = 50.0L;
  for (int it = 0; it < 200; ++it) {
    const LD mid = (lo + hi) / 2;
    (offset(mid, 1) * length > first ? lo : hi) = mid;
  }
  for (Index i = 0; i <= n; ++i)
    CHECK(std::abs(y[i] - static_cast<Real>(origin + length * offset((lo + hi) / 2, i))) < 1e-13);
  // Monotone, cells growing towards the centre.
  for (Index i = 1; 2 * i < n; ++i) CHECK(y[i + 1] - y[i] > y[i] - y[i - 1]);

  // Through the box generator, with its quality checks.
  BoxSpec spec;
  spec.cells = {2, n, 2};
  spec.lengths = Vec3(1.0, length, 1.0);
  spec.origin = Vec3(0.0, origin, 0.0);
  spec.end_cell_size = {0.0, first, 0.0};
  spec.elements = GENERATE(BoxElements::hexa, BoxElements::tetra);
  const Mesh mesh = make_box(spec);
  for (Index j = 0; j <= n; ++j) CHECK(mesh.points[static_cast<std::size_t>(3 * j)].y() == y[j]);
  CHECK(assess_mesh(mesh, nullptr).ok());
}

TEST_CASE("clustered axes refuse what they cannot make", "[mesh][box]") {
  CHECK_THROWS_WITH(clustered_axis(2, 0.0, 1.0, 0.1),
                    ContainsSubstring("needs at least 3 cells along the axis, got 2"));
  CHECK_THROWS_WITH(clustered_axis(4, 0.0, 1.0, 0.25),
                    ContainsSubstring("end_cell_size must lie in (0, length / cells) = (0, 0.25), got 0.25"));
  CHECK_THROWS_WITH(clustered_axis(4, 0.0, 1.0, 0.0), ContainsSubstring("end_cell_size must lie in"));
  BoxSpec spec;
  spec.grading = {1, 2, 1};
  spec.end_cell_size = {0, 0.1, 0};
  CHECK_THROWS_WITH(make_box(spec),
                    ContainsSubstring("axis y has both a grading (2) and an end_cell_size (0.1)"));
}

TEST_CASE("bad box specs are refused with the reason", "[mesh][box]") {
  BoxSpec spec;
  spec.cells = {3, 0, 2};
  CHECK_THROWS_WITH(make_box(spec), ContainsSubstring("need at least one cell along each axis, got 0"));
  spec.cells = {3, 3, 3};
  spec.lengths = Vec3(1, -2, 1);
  CHECK_THROWS_WITH(make_box(spec), ContainsSubstring("lengths must be positive, got -2"));
  spec.lengths = Vec3(1, 1, 1);
  spec.grading = {1, 1, 0};
  CHECK_THROWS_WITH(make_box(spec),
                    ContainsSubstring("grading (last / first cell size) must be positive, got 0"));
}

TEST_CASE("perturb_interior_nodes moves interior nodes only, within bounds, reproducibly", "[mesh][box]") {
  const Mesh base = make_box(test_box(BoxElements::tetra));
  Mesh a = base, b = base, c = base;
  perturb_interior_nodes(a, 0.2, 1);
  perturb_interior_nodes(b, 0.2, 1);
  perturb_interior_nodes(c, 0.2, 2);
  CHECK(a.points == b.points);
  CHECK(a.points != c.points);
  const std::vector<char> interior = interior_nodes(base);
  // Shortest edge at each node of the unperturbed mesh.
  std::vector<Real> h(base.num_nodes(), 1e300);
  const DualGeometry dual = build_dual_geometry(base);
  for (const auto& e : dual.edges) {
    const Real len = (base.points[e[0]] - base.points[e[1]]).norm();
    h[e[0]] = std::min(h[e[0]], len);
    h[e[1]] = std::min(h[e[1]], len);
  }
  int moved = 0;
  for (Index i = 0; i < base.num_nodes(); ++i) {
    const Vec3 d = a.points[i] - base.points[i];
    if (!interior[i]) {
      REQUIRE(d.norm() == 0.0);
    } else {
      REQUIRE(d.cwiseAbs().maxCoeff() <= 0.2 * h[i]);
      moved += d.norm() > 0;
    }
  }
  CHECK(moved == 4 * 3 * 2);
  CHECK_THROWS_WITH(perturb_interior_nodes(a, -0.1, 1), ContainsSubstring("fraction must be >= 0"));
}
