// Checks of the square-cylinder generator (and through it the blocked grid with a body that runs
// through the domain) against what is known exactly: the fluid volume, every patch's area vector,
// closed dual cells, no unused nodes, the refinement spacing, and located option errors.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include <Eigen/Geometry>
#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "error_message.hpp"
#include "error_norms.hpp"
#include "test_support.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/quality.hpp"
#include "vehaero/mesh/square_cylinder.hpp"

using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinRel;
using vehaero::test::error_of;
using namespace vehaero;
using namespace vehaero::mesh;

TEST_CASE("square cylinder mesh: volume, patch areas, closure", "[mesh][square_cylinder]") {
  const auto elements = GENERATE(GridCellElements::hexa, GridCellElements::tetra);
  const Index span_cells = GENERATE(Index(1), Index(3));
  CAPTURE(static_cast<int>(elements), span_cells);
  SquareCylinderOptions o;
  o.side = 0.5;
  o.upstream = 4;
  o.downstream = 8;
  o.width = 6;
  o.span = 1.5;
  o.span_cells = span_cells;
  o.near_spacing = 0.25;
  o.max_spacing = 1.0;
  o.growth_ratio = 1.3;
  o.elements = elements;
  const SquareCylinder c = make_square_cylinder(o);
  const Real D = 0.5;
  CHECK_THAT(c.fluid_volume, WithinRel((12 * D) * (6 * D) * (1.5 * D) - D * D * 1.5 * D, 1e-14));
  CHECK_THAT(c.frontal_area, WithinRel(D * 1.5 * D, 1e-14));
  CHECK_NOTHROW(check_mesh(c.mesh));  // throws naming the element/face on a bad element

  // Every node is used by an element (the nodes inside the cylinder are dropped, including those
  // on the front and back planes).
  std::vector<char> used(static_cast<std::size_t>(c.mesh.num_nodes()), 0);
  for (Index e = 0; e < c.mesh.num_elements(); ++e)
    for (Index n : c.mesh.element(e)) used[static_cast<std::size_t>(n)] = 1;
  CHECK(std::count(used.begin(), used.end(), 0) == 0);

  const DualGeometry g = build_dual_geometry(c.mesh);
  Real volume = 0;
  for (Index i = 0; i < g.num_nodes(); ++i) volume += g.volume[i];
  CHECK_THAT(volume, WithinRel(c.fluid_volume, 1e-12));
  const Real L = 12 * D, W = 6 * D, S = 1.5 * D;
  // The front and back planes lose the cylinder's cross-section; the cylinder patch is open at
  // both ends (the planes), so its area vectors sum to zero and its surface is 4 D S.
  const std::map<std::string, Vec3> exact = {{"inlet", Vec3(-W * S, 0, 0)},
                                             {"outlet", Vec3(W * S, 0, 0)},
                                             {"bottom", Vec3(0, -L * S, 0)},
                                             {"top", Vec3(0, L * S, 0)},
                                             {"front", Vec3(0, 0, -(L * W - D * D))},
                                             {"back", Vec3(0, 0, L * W - D * D)},
                                             {"cylinder", Vec3::Zero()}};
  REQUIRE(g.patches.size() == 7);
  for (const auto& p : g.patches) {
    Vec3 sum = Vec3::Zero();
    Real magnitude = 0;
    for (const Vec3& a : p.area) {
      sum += a;
      magnitude += a.norm();
    }
    INFO(p.name << " area sum " << sum.transpose());
    // Round-off of a sum of that many terms of that size.
    CHECK((sum - exact.at(p.name)).norm() <= 1e-12 * std::max(magnitude, 1.0));
  }
  // The cylinder faces cover its four sides (planar faces: the fan from the first node is exact).
  Real cylinder_area = 0;
  for (Index f = 0; f < c.mesh.num_boundary_faces(); ++f) {
    if (c.mesh.face_patch[f] != c.mesh.find_patch("cylinder")) continue;
    const NodeList n = c.mesh.boundary_face(f);
    Vec3 a = Vec3::Zero();
    for (int i = 1; i + 1 < n.size; ++i)
      a += 0.5 *
           (c.mesh.points[n[i]] - c.mesh.points[n[0]]).cross(c.mesh.points[n[i + 1]] - c.mesh.points[n[0]]);
    cylinder_area += a.norm();
  }
  CHECK_THAT(cylinder_area, WithinRel(4 * D * S, 1e-12));
  std::vector<Real> scale;
  const auto closure = dual_cell_closure(g, &scale);
  Real worst = 0;
  for (Index i = 0; i < g.num_nodes(); ++i)
    worst = vehaero::test::max_finite(worst, closure[i].norm() / scale[i]);
  CHECK(worst < 1e-13);

  // The refinement box has the near spacing: the cylinder faces are grid lines and the cells
  // next to them are at most h.
  for (int a = 0; a < 2; ++a) {
    const auto& v = c.grid_lines[a];
    const auto at = std::find_if(v.begin(), v.end(), [&](Real x) { return std::abs(x + 0.5 * D) < 1e-12; });
    REQUIRE(at != v.end());
    CHECK(*(at + 1) - *at <= 0.25 * D * (1 + 1e-12));
  }
}

TEST_CASE("square cylinder options: errors name the key", "[mesh][square_cylinder]") {
  SquareCylinderOptions o;
  o.margin_side = 12;  // beyond the channel wall at width 20
  CHECK_THAT(error_of([&] { validate(o); }),
             ContainsSubstring("margin_side") && ContainsSubstring("channel walls"));
  o = SquareCylinderOptions{};
  o.span_cells = 0;
  CHECK_THAT(error_of([&] { validate(o); }), ContainsSubstring("span_cells"));

  auto good = CaseFile::from_string(
      "[mesh]\nwidth = 8.0\nspan = 4.0\nspan_cells = 8\nelements = \"tetra\"\n[mesh.spacing]\nnear = 0.1\n",
      "good.toml");
  const auto r = read_square_cylinder_options(good.root().table("mesh"));
  CHECK(r.width == 8.0);
  CHECK(r.span_cells == 8);
  CHECK(r.elements == GridCellElements::tetra);
  CHECK(r.near_spacing == 0.1);
  // A margin that leaves the channel: the message points at the file, line and key.
  auto bad = CaseFile::from_string("[mesh]\nwidth = 4.0\n[mesh.spacing]\nmargin_side = 1.8\n", "bad.toml");
  CHECK_THAT(error_of([&] { read_square_cylinder_options(bad.root().table("mesh")); }),
             ContainsSubstring("bad.toml:4") && ContainsSubstring("margin_side"));
  auto kind = CaseFile::from_string("[mesh]\nelements = \"prism\"\n", "kind.toml");
  CHECK_THAT(error_of([&] { read_square_cylinder_options(kind.root().table("mesh")); }),
             ContainsSubstring("kind.toml:2") && ContainsSubstring("prism"));
}

TEST_CASE("graded axis lines: breaks kept, wall spacing, smooth growth", "[mesh][square_cylinder]") {
  // A zone [2, 7] with a body [4, 5] whose faces want 0.02, cells growing by g = 1.1 up to h = 0.5.
  const Real h = 0.5, g = 1.1, sw = 0.02;
  const auto v = graded_axis_lines(0, 10, {{2, h}, {4, sw}, {5, sw}, {7, h}}, h, g, 1.2, 2.0);
  REQUIRE(v.size() > 2);
  CHECK(v.front() == 0);
  CHECK(v.back() == 10);
  for (Real b : {2.0, 4.0, 5.0, 7.0}) CHECK(std::count(v.begin(), v.end(), b) == 1);  // exact lines
  Real largest_ratio = 0, largest_zone_cell = 0;
  for (std::size_t i = 0; i + 1 < v.size(); ++i) {
    REQUIRE(v[i + 1] > v[i]);
    if (v[i] >= 2 && v[i + 1] <= 7) {
      largest_zone_cell = vehaero::test::max_finite(largest_zone_cell, v[i + 1] - v[i]);
      if (i + 2 < v.size() && v[i + 2] <= 7) {
        const Real r = (v[i + 2] - v[i + 1]) / (v[i + 1] - v[i]);
        largest_ratio = vehaero::test::max_finite(largest_ratio, std::max(r, 1 / r));
      }
    }
  }
  // Equal parts of the integral of dx/s put the first cell at sw (e^(g-1) - 1) / (g - 1) = 1.05 sw,
  // times the rounding of the cell count (within 1/(2n) of 1 for n cells of an interval).
  for (Real face : {4.0, 5.0}) {
    const auto at = std::find(v.begin(), v.end(), face);
    CHECK((at[1] - at[0]) / sw == Catch::Approx(1.05).margin(0.1));
    CHECK((at[0] - at[-1]) / sw == Catch::Approx(1.05).margin(0.1));
  }
  CHECK(largest_ratio <= g * 1.03);      // geometric growth, up to the rounding of the count
  CHECK(largest_zone_cell <= h * 1.05);  // capped at h
  // The outer runs start from the zone edge's spacing and grow by 1.2.
  CHECK(2 - v[std::find(v.begin(), v.end(), 2.0) - v.begin() - 1] == Catch::Approx(h * 1.2).epsilon(0.3));
  CHECK_THAT(error_of([] {
               graded_axis_lines(0, 1, {{0.5, 0.2}}, 0.1, 1.1, 1.1, 1.0);
             }),
             ContainsSubstring("spacing"));
}

TEST_CASE("square cylinder mesh graded towards the faces", "[mesh][square_cylinder]") {
  SquareCylinderOptions o;
  o.upstream = 4;
  o.downstream = 8;
  o.width = 6;
  o.span = 0.5;
  o.span_cells = 2;
  o.near_spacing = 0.2;
  o.wall_spacing = 0.02;
  o.wall_growth = 1.15;
  o.growth_ratio = 1.2;
  const SquareCylinder c = make_square_cylinder(o);
  CHECK_NOTHROW(check_mesh(c.mesh));
  const DualGeometry g = build_dual_geometry(c.mesh);
  Real volume = 0;
  for (Index i = 0; i < g.num_nodes(); ++i) volume += g.volume[i];
  CHECK_THAT(volume, WithinRel(c.fluid_volume, 1e-12));
  CHECK_THAT(c.fluid_volume, WithinRel(12.0 * 6.0 * 0.5 - 0.5, 1e-14));
  for (int a = 0; a < 2; ++a) {
    const auto& v = c.grid_lines[a];
    for (Real face : {-0.5, 0.5}) {
      const auto at = std::find_if(v.begin(), v.end(), [&](Real x) { return std::abs(x - face) < 1e-12; });
      REQUIRE(at != v.end());
      INFO("axis " << a << " face " << face);
      CHECK((at[1] - at[0]) / 0.02 == Catch::Approx(1.07).margin(0.12));  // both sides of the face
      CHECK((at[0] - at[-1]) / 0.02 == Catch::Approx(1.07).margin(0.12));
    }
  }
  auto file =
      CaseFile::from_string("[mesh]\n[mesh.spacing]\nnear = 0.1\nwall = 0.02\nwall_growth = 1.2\n", "g.toml");
  const auto r = read_square_cylinder_options(file.root().table("mesh"));
  CHECK(r.wall_spacing == 0.02);
  CHECK(r.wall_growth == 1.2);
  auto bad = CaseFile::from_string("[mesh]\n[mesh.spacing]\nnear = 0.1\nwall = 0.2\n", "w.toml");
  CHECK_THAT(error_of([&] { read_square_cylinder_options(bad.root().table("mesh")); }),
             ContainsSubstring("w.toml:4") && ContainsSubstring("wall"));
}
