// Node renumbering (mesh/renumber.hpp): a permutation that keeps the mesh's geometry, a reverse
// Cuthill–McKee ordering that narrows the band of a scrambled mesh, and clear errors.
#include <algorithm>
#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <numeric>
#include <random>

#include "error_norms.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/renumber.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"

using namespace vehaero;
using Catch::Matchers::ContainsSubstring;

namespace {

mesh::Mesh box(mesh::BoxElements elements) {
  mesh::BoxSpec spec;
  spec.cells = {9, 7, 5};
  spec.lengths = Vec3(1.0, 0.8, 0.6);
  spec.elements = elements;
  return mesh::make_box(spec);
}

std::vector<Index> shuffled(Index n, unsigned seed) {
  std::vector<Index> p(static_cast<std::size_t>(n));
  std::iota(p.begin(), p.end(), 0);
  std::shuffle(p.begin(), p.end(), std::mt19937(seed));
  return p;
}

bool is_permutation_of_nodes(const std::vector<Index>& p, Index n) {
  std::vector<Index> s = p;
  std::sort(s.begin(), s.end());
  for (Index k = 0; k < n; ++k)
    if (s[static_cast<std::size_t>(k)] != k) return false;
  return static_cast<Index>(s.size()) == n;
}

}  // namespace

TEST_CASE("renumbering moves the nodes and keeps the dual geometry node by node", "[mesh][renumber]") {
  for (auto elements : {mesh::BoxElements::hexa, mesh::BoxElements::tetra, mesh::BoxElements::mixed}) {
    CAPTURE(mesh::name(elements));
    const mesh::Mesh original = box(elements);
    mesh::Mesh renumbered = original;
    const auto p = shuffled(original.num_nodes(), 3);
    mesh::renumber_nodes(renumbered, p);
    const auto a = mesh::build_dual_geometry(original), b = mesh::build_dual_geometry(renumbered);
    REQUIRE(a.num_edges() == b.num_edges());
    for (Index n = 0; n < original.num_nodes(); ++n) {
      const auto k = static_cast<std::size_t>(p[static_cast<std::size_t>(n)]);
      CHECK(renumbered.points[k] == original.points[static_cast<std::size_t>(n)]);
      CHECK(b.volume[k] == Catch::Approx(a.volume[static_cast<std::size_t>(n)]).epsilon(1e-13));
    }
    // Every edge's area vector, found under its new end numbers (oriented from the smaller).
    Real worst = 0;
    for (Index e = 0; e < a.num_edges(); ++e) {
      const auto& ed = a.edges[static_cast<std::size_t>(e)];
      const Index i = p[static_cast<std::size_t>(ed[0])], j = p[static_cast<std::size_t>(ed[1])];
      const Index f = mesh::find_edge(b.edges, i, j);
      REQUIRE(f >= 0);
      const Vec3 area =
          i < j ? b.edge_area[static_cast<std::size_t>(f)] : Vec3(-b.edge_area[static_cast<std::size_t>(f)]);
      worst = vehaero::test::max_finite(worst, (area - a.edge_area[static_cast<std::size_t>(e)]).norm());
    }
    CHECK(worst < 1e-14);
    // The patches keep their faces and their nodes' new numbers.
    REQUIRE(renumbered.face_patch == original.face_patch);
    for (std::size_t k = 0; k < original.face_nodes.size(); ++k)
      CHECK(renumbered.face_nodes[k] == p[static_cast<std::size_t>(original.face_nodes[k])]);
  }
}

TEST_CASE("reverse Cuthill-McKee narrows the band of a scrambled mesh", "[mesh][renumber]") {
  for (auto elements : {mesh::BoxElements::hexa, mesh::BoxElements::tetra}) {
    CAPTURE(mesh::name(elements));
    mesh::Mesh m = box(elements);
    // The generator's lexicographic numbering has half-bandwidth about one layer of nodes,
    // 10 x 8 + 11 (x fastest): RCM's level sets are comparable layers.
    const Index lexicographic = mesh::node_bandwidth(m);
    mesh::renumber_nodes(m, shuffled(m.num_nodes(), 5));
    const Index scrambled = mesh::node_bandwidth(m);
    const auto p = mesh::reverse_cuthill_mckee(m);
    REQUIRE(is_permutation_of_nodes(p, m.num_nodes()));
    mesh::renumber_nodes(m, p);
    const Index rcm = mesh::node_bandwidth(m);
    CAPTURE(lexicographic, scrambled, rcm);
    CHECK(scrambled > m.num_nodes() * 9 / 10);  // a random numbering spans the mesh
    CHECK(rcm <= lexicographic);
    CHECK(rcm < scrambled / 5);
  }
}

TEST_CASE("reverse Cuthill-McKee numbers every component of a disconnected mesh", "[mesh][renumber]") {
  // Two boxes side by side with no shared node: two components, both numbered, each contiguous.
  mesh::Mesh a = box(mesh::BoxElements::hexa), b = box(mesh::BoxElements::tetra);
  const Index na = a.num_nodes();
  for (const auto& x : b.points) a.add_point(x + Vec3(5, 0, 0));
  for (Index e = 0; e < b.num_elements(); ++e) {
    std::vector<Index> nodes(b.element(e).begin(), b.element(e).end());
    for (auto& n : nodes) n += na;
    a.add_element(b.element_type(e), nodes.data(), static_cast<int>(nodes.size()));
  }
  const auto p = mesh::reverse_cuthill_mckee(a);
  REQUIRE(is_permutation_of_nodes(p, a.num_nodes()));
  // Each component occupies one contiguous range of new numbers.
  const auto [lo, hi] = std::minmax_element(p.begin(), p.begin() + na);
  CHECK(*hi - *lo + 1 == na);
}

TEST_CASE("renumber_nodes refuses what is not a permutation and leaves the mesh as it was",
          "[mesh][renumber]") {
  mesh::Mesh m = box(mesh::BoxElements::hexa);
  const mesh::Mesh before = m;
  auto p = shuffled(m.num_nodes(), 7);
  auto short_p = p;
  short_p.pop_back();
  CHECK_THROWS_WITH(mesh::renumber_nodes(m, short_p), ContainsSubstring("new numbers for a mesh of"));
  auto twice = p;
  twice[4] = twice[3];
  CHECK_THROWS_WITH(mesh::renumber_nodes(m, twice),
                    ContainsSubstring("node 4 would become") && ContainsSubstring("taken twice"));
  auto outside = p;
  outside[2] = m.num_nodes();
  CHECK_THROWS_WITH(mesh::renumber_nodes(m, outside), ContainsSubstring("node 2 would become"));
  mesh::Mesh broken = m;
  broken.element_nodes[5] = m.num_nodes() + 3;
  CHECK_THROWS_WITH(mesh::renumber_nodes(broken, p), ContainsSubstring("an element refers to node"));
  CHECK(m.points == before.points);
  CHECK(m.element_nodes == before.element_nodes);
  CHECK(m.face_nodes == before.face_nodes);
}

TEST_CASE("reverse Cuthill-McKee on the truck mesh: the mean edge span falls", "[mesh][renumber]") {
  mesh::TruckInDuctOptions options;
  options.spacing.size = mesh::size_for_target_nodes(options, 20000);
  mesh::Mesh m = mesh::make_truck_in_duct(options).mesh;
  auto mean_span = [](const mesh::Mesh& mm) {
    double s = 0;
    const auto edges = mesh::build_edges(mm);
    for (const auto& e : edges) s += e[1] - e[0];
    return s / static_cast<double>(edges.size());
  };
  const double before = mean_span(m);
  mesh::renumber_nodes(m, mesh::reverse_cuthill_mckee(m));
  const double after = mean_span(m);
  CAPTURE(before, after);
  // Measured here: 695 -> 230; on the 1 M-node mesh 9767 -> 4255.
  CHECK(after < 0.5 * before);
}
