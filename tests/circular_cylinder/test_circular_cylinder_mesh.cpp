// Checks of the circular-cylinder O-grid against what is exact for a polygonal annulus: the fluid
// volume, the patches' area vectors, closed dual cells with positive volumes, the node and face
// counts, the radial spacing, and option errors that name their key.
#include <algorithm>
#include <cmath>
#include <string>

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "error_message.hpp"
#include "error_norms.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/mesh/circular_cylinder.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/quality.hpp"

using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinRel;
using vehaero::test::error_of;
using namespace vehaero;
using namespace vehaero::mesh;

namespace {
constexpr Real kPi = 3.14159265358979323846;
}

TEST_CASE("circular cylinder mesh: counts, volume, patch areas, closure", "[mesh][circular_cylinder]") {
  const Index span_cells = GENERATE(Index(1), Index(2));
  const Index around = GENERATE(Index(16), Index(64));
  CAPTURE(span_cells, around);
  CircularCylinderOptions o;
  o.diameter = 0.5;
  o.outer_radius = 6;
  o.span = 0.8;
  o.span_cells = span_cells;
  o.cells_around = around;
  o.wall_spacing = 0.05;
  o.growth_ratio = 1.2;
  const CircularCylinder c = make_circular_cylinder(o);
  const Real D = 0.5, a = 0.5 * D, R = 6 * D, S = 0.8 * D;
  const Index N = around, rings = static_cast<Index>(c.radii.size());
  REQUIRE(c.cells_around == N);
  REQUIRE(rings >= 3);

  // Counts: N nodes per ring, rings x planes rings; one hexahedron per (ring gap, angle, z cell).
  CHECK(c.mesh.num_nodes() == N * rings * (span_cells + 1));
  CHECK(c.mesh.num_elements() == N * (rings - 1) * span_cells);
  CHECK(c.mesh.count_by_type()[static_cast<int>(ElementType::hexa8)] == c.mesh.num_elements());
  CHECK(c.mesh.num_boundary_faces() == 2 * N * span_cells + 2 * N * (rings - 1));
  REQUIRE(c.mesh.patch_names == std::vector<std::string>{"cylinder", "farfield", "front", "back"});

  // The whole quality check (no inverted or degenerate element, every face matched, closed dual
  // cells to 1e-10 of their area, positive dual volumes).
  const DualGeometry g = build_dual_geometry(c.mesh);
  const MeshQualityReport report = assess_mesh(c.mesh, &g);
  INFO(report.summary());
  CHECK(report.ok());
  CHECK(report.count_of(MeshProblemKind::nonpositive_dual_volume) == 0);
  CHECK(report.count_of(MeshProblemKind::open_dual_cell) == 0);
  Real smallest = 1e300;
  for (Real v : g.volume) smallest = std::min(smallest, v);
  CHECK(smallest > 0);  // false for NaN too

  // Volume: the polygonal annulus, exactly (every element face is planar, so the dual is exact);
  // measured 2e-14 (round-off of a sum of up to 5e3 terms), checked to 1e-13. Against the circles' pi (R^2 -
  // a^2) it is smaller by sin(2 pi/N) / (2 pi/N).
  const Real polygon = 0.5 * Real(N) * std::sin(2 * kPi / Real(N));
  Real volume = 0;
  for (Real v : g.volume) volume += v;
  CHECK_THAT(c.fluid_volume, WithinRel(polygon * (R * R - a * a) * S, 1e-14));
  CHECK_THAT(volume, WithinRel(c.fluid_volume, 1e-13));
  const Real circle = kPi * (R * R - a * a) * S;
  const Real x = 2 * kPi / Real(N);
  CHECK_THAT(volume / circle, WithinRel(std::sin(x) / x, 1e-13));
  CHECK(volume < circle);

  // Patches. Each boundary quad is a flat rectangle and gives a quarter of its area to each corner,
  // so a cylinder (or far-field) node carries two quarters whose normals differ by 2 pi / N: the
  // magnitudes add up to the polygon's perimeter x span x cos(pi / N), and the vectors to zero (a
  // closed polygon). They point out of the fluid: into the cylinder, away from it at the far field.
  const Real wall_perimeter = 2 * Real(N) * a * std::sin(kPi / Real(N));
  const Real far_perimeter = 2 * Real(N) * R * std::sin(kPi / Real(N));
  CHECK_THAT(c.wall_perimeter, WithinRel(wall_perimeter, 1e-14));
  REQUIRE(g.patches.size() == 4);
  for (const auto& p : g.patches) {
    Vec3 sum = Vec3::Zero();
    Real magnitude = 0;
    bool outward = true;
    for (std::size_t n = 0; n < p.nodes.size(); ++n) {
      const Vec3& area = p.area[n];
      sum += area;
      magnitude += area.norm();
      const Vec3& point = c.mesh.points[static_cast<std::size_t>(p.nodes[n])];
      if (p.name == "cylinder") outward = outward && area.dot(Vec3(point.x(), point.y(), 0)) < 0;
      if (p.name == "farfield") outward = outward && area.dot(Vec3(point.x(), point.y(), 0)) > 0;
      if (p.name == "front") outward = outward && area.z() < 0;
      if (p.name == "back") outward = outward && area.z() > 0;
    }
    INFO(p.name << ": sum " << sum.transpose() << ", magnitude " << magnitude);
    CHECK(outward);
    const Real slab = polygon * (R * R - a * a);
    if (p.name == "cylinder" || p.name == "farfield") {
      // Measured 1e-16 and 2e-15: round-off of sums of 2 N (span_cells + 1) terms.
      CHECK(sum.norm() <= 1e-14 * magnitude);
      const Real perimeter = p.name == "cylinder" ? wall_perimeter : far_perimeter;
      CHECK_THAT(magnitude, WithinRel(perimeter * S * std::cos(kPi / Real(N)), 1e-14));
      CHECK(p.nodes.size() == static_cast<std::size_t>(N * (span_cells + 1)));
    } else {
      CHECK((sum - Vec3(0, 0, p.name == "front" ? -slab : slab)).norm() <= 1e-13 * slab);
      CHECK(p.nodes.size() == static_cast<std::size_t>(N * rings));
    }
  }

  // Nodes on the polygons: the cylinder ring at radius a, the far field at R, angle 0 on +x.
  CHECK(c.radii.front() == a);
  CHECK(c.radii.back() == R);
  CHECK(c.mesh.points[0].isApprox(Vec3(a, 0, 0)));
  CHECK(c.mesh.points[static_cast<std::size_t>((rings - 1) * N)].isApprox(Vec3(R, 0, 0)));
}

TEST_CASE("circular cylinder radii: wall cell, growth, square cells, exact far field",
          "[mesh][circular_cylinder]") {
  CircularCylinderOptions o;  // the defaults: D = 1, R = 25 D, N = 128, wall D/50, growth 1.1
  const Real size = GENERATE(1.0, 2.0);
  CAPTURE(size);
  o.size = size;
  const auto r = circular_cylinder_radii(o);
  const Index N = circular_cylinder_cells_around(o);
  CHECK(N == static_cast<Index>(128 * size));
  const Real dtheta = 2 * kPi / Real(N), g = std::pow(1.1, 1 / size), h0 = 0.02 / size;
  REQUIRE(r.size() > 10);
  CHECK(r.front() == 0.5);
  CHECK(r.back() == 25.0);
  // The bend towards R changes the wall cell by a relative ~(last cell)(wall cell)/R^2: measured
  // 3.3e-6 (size 1) and 1.6e-6 (size 2).
  CHECK_THAT(r[1] - r[0], WithinRel(h0, 1e-5));
  Real worst_growth = 0, worst_aspect = 0;
  for (std::size_t i = 0; i + 2 < r.size(); ++i) {
    REQUIRE(r[i + 1] > r[i]);
    const Real ratio = (r[i + 2] - r[i + 1]) / (r[i + 1] - r[i]);
    worst_growth = vehaero::test::max_finite(worst_growth, ratio);
    // Radial size over the circumferential size at the cell's inner radius.
    worst_aspect = vehaero::test::max_finite(worst_aspect, (r[i + 1] - r[i]) / (r[i] * dtheta));
  }
  // Growth at most g, plus the bend's change of a ratio, at worst (last cell / R) ~ dtheta (here
  // the overshoot is small and the measured worst is g (1 + 1e-5)).
  CHECK(worst_growth <= g * (1 + dtheta));
  CHECK(worst_growth >= 1.0);  // never shrinking
  // Cells become square and stay so (radial size = inner radius x dtheta, bent a little: measured
  // 1.0039 for both sizes).
  CHECK(worst_aspect <= 1 + 0.5 * dtheta);
  CHECK(worst_aspect > 0.9);
}

TEST_CASE("circular cylinder options: errors name the key", "[mesh][circular_cylinder]") {
  CircularCylinderOptions o;
  o.cells_around = 30;  // not a multiple of 4
  CHECK_THAT(error_of([&] { validate(o); }),
             ContainsSubstring("cells_around") && ContainsSubstring("multiple of 4"));
  o = CircularCylinderOptions{};
  o.growth_ratio = 1.0;
  CHECK_THAT(error_of([&] { validate(o); }), ContainsSubstring("growth_ratio"));
  o = CircularCylinderOptions{};
  o.outer_radius = 0.6;
  CHECK_THAT(error_of([&] { make_circular_cylinder(o); }), ContainsSubstring("outer_radius"));
  o = CircularCylinderOptions{};
  o.wall_spacing = std::nan("");
  CHECK_THAT(error_of([&] { validate(o); }), ContainsSubstring("wall_spacing"));
  o = CircularCylinderOptions{};
  o.outer_radius = 2.0;
  o.wall_spacing = 0.9;  // beyond half the annulus width 1.5 D
  CHECK_THAT(error_of([&] { validate(o); }),
             ContainsSubstring("wall_spacing") && ContainsSubstring("annulus"));
  o = CircularCylinderOptions{};
  o.span_cells = 0;
  CHECK_THAT(error_of([&] { validate(o); }), ContainsSubstring("span_cells"));
  o = CircularCylinderOptions{};
  o.cells_around = 100;
  o.size = 1.5;  // 150 -> 152, the nearest multiple of 4
  CHECK(circular_cylinder_cells_around(o) == 152);

  auto good = CaseFile::from_string(
      "[mesh]\ndiameter = 2.0\nouter_radius = 20.0\nspan = 0.5\ncells_around = 96\nwall_spacing = 0.025\n"
      "growth_ratio = 1.15\nsize = 0.5\nspan_cells = 2\n",
      "good.toml");
  const auto r = read_circular_cylinder_options(good.root().table("mesh"));
  CHECK(r.diameter == 2.0);
  CHECK(r.outer_radius == 20.0);
  CHECK(r.span == 0.5);
  CHECK(r.cells_around == 96);
  CHECK(r.wall_spacing == 0.025);
  CHECK(r.growth_ratio == 1.15);
  CHECK(r.size == 0.5);
  CHECK(r.span_cells == 2);
  auto bad = CaseFile::from_string("[mesh]\nouter_radius = 5.0\ncells_around = 90\n", "bad.toml");
  CHECK_THAT(error_of([&] { read_circular_cylinder_options(bad.root().table("mesh")); }),
             ContainsSubstring("bad.toml:3") && ContainsSubstring("cells_around"));
  auto range = CaseFile::from_string("[mesh]\ngrowth_ratio = 3.0\n", "range.toml");
  CHECK_THAT(error_of([&] { read_circular_cylinder_options(range.root().table("mesh")); }),
             ContainsSubstring("range.toml:2") && ContainsSubstring("growth_ratio"));
}
