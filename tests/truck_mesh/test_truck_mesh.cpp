// Checks of the truck-in-duct generator against what is known exactly: the paper's dimensions,
// the fluid volume (duct minus truck), the area vector of every patch, conformity of the
// tetrahedral split, and the scaling of the node count with the size parameter.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>

#include <Eigen/Geometry>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "test_support.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/io/cgns.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/quality.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"

#include "error_message.hpp"
#include "error_norms.hpp"

using vehaero::test::error_of;

using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using namespace vehaero;
using namespace vehaero::mesh;

namespace {

TruckInDuctOptions options_with(Real size, TruckMeshElements elements) {
  TruckInDuctOptions o;
  o.spacing.size = size;
  o.elements = elements;
  return o;
}

// Closed-box surface area.
Real surface_area(const AxisAlignedBox& b) {
  const Vec3 s = b.size();
  return 2.0 * (s.x() * s.y() + s.y() * s.z() + s.z() * s.x());
}

// Area vector of a planar boundary face by the fan from its first node (exact for planar faces).
Vec3 face_area(const Mesh& m, Index f) {
  const NodeList n = m.boundary_face(f);
  Vec3 a = Vec3::Zero();
  for (int i = 1; i + 1 < n.size; ++i)
    a += 0.5 * (m.points[n[i]] - m.points[n[0]]).cross(m.points[n[i + 1]] - m.points[n[0]]);
  return a;
}

}  // namespace

TEST_CASE("truck and duct have the paper's dimensions in the fluid frame", "[mesh][truck]") {
  const TruckInDuct t = make_truck_in_duct(options_with(0.4, TruckMeshElements::hexa));
  // Section 2.3.1: duct 124.5 x 126.0 x 32.0 m; truck 12.0 x 2.54 x 3.75 m, 29 m behind the inlet.
  const Vec3 duct = t.domain.size();
  CHECK_THAT(duct.x(), WithinAbs(124.5, 1e-12));
  CHECK_THAT(duct.y(), WithinAbs(126.0, 1e-12));
  CHECK_THAT(duct.z(), WithinAbs(32.0, 1e-12));
  const Vec3 truck = t.truck.size();
  CHECK_THAT(truck.x(), WithinAbs(12.0, 1e-12));
  CHECK_THAT(truck.y(), WithinAbs(2.54, 1e-12));
  CHECK_THAT(truck.z(), WithinAbs(3.75, 1e-12));
  CHECK_THAT(t.domain.hi.x() - t.truck.hi.x(), WithinAbs(29.0, 1e-12));  // inlet at x max
  // Origin at the CG: 4.3 m behind the front, 1.1 m above the road, on the centre line.
  CHECK_THAT(t.truck.hi.x(), WithinAbs(4.3, 1e-12));
  CHECK_THAT(t.domain.lo.z(), WithinAbs(-1.1, 1e-12));
  CHECK_THAT(t.truck.lo.z() - t.domain.lo.z(), WithinAbs(0.5, 1e-12));
  CHECK_THAT(t.domain.lo.y() + t.domain.hi.y(), WithinAbs(0.0, 1e-12));
  CHECK_THAT(t.truck.lo.y() + t.truck.hi.y(), WithinAbs(0.0, 1e-12));
  // The vehicle patch's nodes span exactly the truck's bounding box.
  const Mesh& m = t.mesh;
  const int vehicle = m.find_patch("vehicle");
  REQUIRE(vehicle >= 0);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (Index f = 0; f < m.num_boundary_faces(); ++f)
    if (m.face_patch[f] == vehicle)
      for (Index n : m.boundary_face(f)) {
        lo = lo.cwiseMin(m.points[n]);
        hi = hi.cwiseMax(m.points[n]);
      }
  CHECK((lo - t.truck.lo).norm() < 1e-12);
  CHECK((hi - t.truck.hi).norm() < 1e-12);
  // Patches exactly as documented, in that order.
  const std::vector<std::string> expected = {"inlet", "outlet", "side_windward", "side_leeward",
                                             "top",   "bottom", "vehicle"};
  CHECK(m.patch_names == expected);
}

TEST_CASE("every node is used and every element has positive volume", "[mesh][truck]") {
  for (auto kind : {TruckMeshElements::hexa, TruckMeshElements::tetra, TruckMeshElements::mixed}) {
    const TruckInDuct t = make_truck_in_duct(options_with(0.4, kind));
    const Mesh& m = t.mesh;
    std::vector<char> used(m.num_nodes(), 0);
    for (Index n : m.element_nodes) used[n] = 1;
    CHECK(std::count(used.begin(), used.end(), 0) == 0);
    const auto counts = m.count_by_type();
    auto count_of = [&](ElementType type) { return counts[static_cast<int>(type)]; };
    if (kind == TruckMeshElements::mixed) {
      // Tetrahedra dominate, with hexahedra and the pyramids of the transition layer.
      CHECK(count_of(ElementType::pyramid5) > 0);
      CHECK(count_of(ElementType::hexa8) > 0);
      CHECK(count_of(ElementType::prism6) == 0);
      CHECK(count_of(ElementType::tetra4) > m.num_elements() / 2);
    } else {
      const ElementType type = kind == TruckMeshElements::hexa ? ElementType::hexa8 : ElementType::tetra4;
      CHECK(count_of(type) == m.num_elements());
    }
    Real vmin = 1e300, vsum = 0;
    for (Index e = 0; e < m.num_elements(); ++e) {
      const Real v = element_volume(m, e);
      vmin = std::min(vmin, v);
      vsum += v;
    }
    CHECK(vmin > 0);
    // Round-off only: about 1e5 elements summed in double precision.
    CHECK_THAT(vsum, WithinRel(t.fluid_volume, 1e-12));
    CHECK_THAT(t.fluid_volume,
               WithinRel(124.5 * 126.0 * 32.0 - (2.3 * 2.54 * 3.0 + 9.4 * 2.54 * 3.75), 1e-14));
  }
}

TEST_CASE("dual volumes sum to the duct minus the truck and patch areas are exact", "[mesh][truck][dual]") {
  for (auto kind : {TruckMeshElements::hexa, TruckMeshElements::tetra, TruckMeshElements::mixed}) {
    const TruckInDuct t = make_truck_in_duct(options_with(0.5, kind));
    const DualGeometry g = build_dual_geometry(t.mesh);
    REQUIRE(g.num_nodes() == t.mesh.num_nodes());
    // Independent consistency checks (orientation, face matching, closure) of the quality module.
    const MeshQualityReport quality = assess_mesh(t.mesh, &g);
    INFO(quality.summary());
    CHECK(quality.ok());
    // The dual cells tile the fluid exactly; the only error is round-off of the sum.
    CHECK_THAT(total_volume(g), WithinRel(t.fluid_volume, 1e-12));
    CHECK(*std::min_element(g.volume.begin(), g.volume.end()) > 0);

    // Analytic outward area vectors: the duct faces are planes of known area; the truck surface is
    // closed, so its area vectors sum to zero.
    const Real L = 124.5, W = 126.0, H = 32.0;
    const std::map<std::string, Vec3> exact = {{"inlet", Vec3(W * H, 0, 0)},
                                               {"outlet", Vec3(-W * H, 0, 0)},
                                               {"side_windward", Vec3(0, -L * H, 0)},
                                               {"side_leeward", Vec3(0, L * H, 0)},
                                               {"top", Vec3(0, 0, L * W)},
                                               {"bottom", Vec3(0, 0, -L * W)},
                                               {"vehicle", Vec3::Zero()}};
    REQUIRE(g.patches.size() == 7);
    for (const auto& p : g.patches) {
      Vec3 sum = Vec3::Zero();
      Real magnitude = 0;
      for (const Vec3& a : p.area) {
        sum += a;
        magnitude += a.norm();
      }
      INFO(p.name << " area sum " << sum.transpose());
      // 1e-12 of the summed magnitudes: round-off of a sum of that many terms of that size.
      CHECK((sum - exact.at(p.name)).norm() <= 1e-12 * magnitude);
    }
    // The vehicle faces cover the surfaces of the cab and the container (disjoint boxes).
    Real vehicle_area = 0;
    for (Index f = 0; f < t.mesh.num_boundary_faces(); ++f)
      if (t.mesh.face_patch[f] == t.mesh.find_patch("vehicle")) vehicle_area += face_area(t.mesh, f).norm();
    CHECK_THAT(vehicle_area, WithinRel(surface_area(t.cab) + surface_area(t.container), 1e-12));

    // Each dual cell is closed: its outward area vectors sum to zero.
    std::vector<Real> scale;
    const auto closure = dual_cell_closure(g, &scale);
    Real worst = 0;
    for (Index i = 0; i < g.num_nodes(); ++i)
      worst = vehaero::test::max_finite(worst, closure[i].norm() / scale[i]);
    CHECK(worst < 1e-13);
  }
}

TEST_CASE("the tetrahedral and mixed meshes are conforming", "[mesh][truck]") {
  for (auto kind : {TruckMeshElements::tetra, TruckMeshElements::mixed}) {
    const TruckInDuct t = make_truck_in_duct(options_with(0.4, kind));
    const Mesh& m = t.mesh;
    // Every element face (triangle or quad, by its node set) is shared by exactly two elements,
    // except the boundary faces, which belong to one; with a non-conforming split some cell face
    // would carry two different diagonals (or a quad against two triangles) and appear once
    // without being a boundary face.
    using Key = std::array<Index, 4>;  // sorted nodes, -1 first for a triangle
    auto key_of = [](const Index* n, int size) {
      Key k = {-1, -1, -1, -1};
      for (int i = 0; i < size; ++i) k[4 - size + i] = n[i];
      std::sort(k.begin(), k.end());
      return k;
    };
    std::map<Key, int> count;
    for (Index e = 0; e < m.num_elements(); ++e) {
      const NodeList n = m.element(e);
      const ElementTopology& topo = topology(m.element_type(e));
      for (int f = 0; f < topo.num_faces; ++f) {
        Index nodes[4];
        for (int i = 0; i < topo.faces[f].size; ++i) nodes[i] = n[topo.faces[f].nodes[i]];
        ++count[key_of(nodes, topo.faces[f].size)];
      }
    }
    std::map<Key, int> boundary;
    for (Index f = 0; f < m.num_boundary_faces(); ++f) {
      const NodeList n = m.boundary_face(f);
      ++boundary[key_of(n.data, n.size)];
    }
    long once = 0, twice = 0, other = 0, boundary_mismatch = 0;
    for (const auto& [key, c] : count) {
      if (c == 1) {
        ++once;
        if (boundary.count(key) != 1) ++boundary_mismatch;
      } else if (c == 2) {
        ++twice;
        if (boundary.count(key)) ++boundary_mismatch;
      } else {
        ++other;
      }
    }
    CHECK(other == 0);
    CHECK(boundary_mismatch == 0);
    CHECK(once == static_cast<long>(boundary.size()));
    CHECK(once == m.num_boundary_faces());
    CHECK(twice > 0);
  }
}

TEST_CASE("node count follows the size parameter", "[mesh][truck]") {
  TruckInDuctOptions o;
  const Index n1 = count_truck_in_duct_nodes(o);
  // The documented default: a coarse mesh of 50-100 k nodes.
  CHECK(n1 >= 50000);
  CHECK(n1 <= 100000);
  o.spacing.size = 2.0;
  const Index n2 = count_truck_in_duct_nodes(o);
  // Cells per direction grow in proportion to size, so nodes grow about as size^3 = 8 (the
  // +1 nodes per line and the rounding of cell counts keep it a bit below).
  const double ratio = double(n2) / double(n1);
  INFO("n(1) = " << n1 << ", n(2) = " << n2);
  CHECK(ratio > 6.0);
  CHECK(ratio < 9.0);
  // The count predicted without building the mesh is the count built.
  o.spacing.size = 0.7;
  CHECK(count_truck_in_duct_nodes(o) == make_truck_in_duct(o).mesh.num_nodes());
  o.elements = TruckMeshElements::mixed;  // adds a centre node per transition cell
  CHECK(count_truck_in_duct_nodes(o) == make_truck_in_duct(o).mesh.num_nodes());
  o.elements = TruckMeshElements::hexa;
  CHECK(count_truck_in_duct_nodes(o) == make_truck_in_duct(o).mesh.num_nodes());

  // A target node count gives the smallest size that reaches it.
  const Index target = 200000;
  const Real s = size_for_target_nodes(o, target);
  o.spacing.size = s;
  CHECK(count_truck_in_duct_nodes(o) >= target);
  o.spacing.size = s * (1 - 1e-4);
  CHECK(count_truck_in_duct_nodes(o) < target);
}

TEST_CASE("grid lines lie on every truck face and grade away from it", "[mesh][truck]") {
  TruckInDuctOptions o;
  const TruckInDuct t = make_truck_in_duct(o);
  const Real faces[3][5] = {
      {t.container.lo.x(), t.container.hi.x(), t.cab.lo.x(), t.cab.hi.x(), t.cab.hi.x()},
      {t.truck.lo.y(), t.truck.hi.y(), t.truck.lo.y(), t.truck.hi.y(), t.truck.hi.y()},
      {t.domain.lo.z(), t.truck.lo.z(), t.cab.hi.z(), t.container.hi.z(), t.domain.hi.z()}};
  for (int a = 0; a < 3; ++a) {
    const auto& lines = t.grid_lines[a];
    CHECK(std::is_sorted(lines.begin(), lines.end()));
    CHECK(lines.front() == t.domain.lo[a]);
    CHECK(lines.back() == t.domain.hi[a]);
    for (Real f : faces[a])
      CHECK(std::any_of(lines.begin(), lines.end(), [&](Real x) { return std::abs(x - f) < 1e-12; }));
    // Near spacing at most 0.4 m over the refinement box; neighbouring cells differ by at most the growth
    // ratio, give or take the rescaling of a run and the jump at the
    // junction of a uniform sub-interval with a graded run.
    Real max_jump = 1;
    for (std::size_t i = 1; i + 1 < lines.size(); ++i) {
      const Real d0 = lines[i] - lines[i - 1], d1 = lines[i + 1] - lines[i];
      max_jump = vehaero::test::max_finite(max_jump, std::max(d0 / d1, d1 / d0));
      // The refinement box: the truck widened by the margins, down to the road in z.
      const TruckMeshSpacing& sp = o.spacing;
      const Vec3 near_lo(t.truck.lo.x() - sp.margin_behind, t.truck.lo.y() - sp.margin_side, t.domain.lo.z());
      const Vec3 near_hi(t.truck.hi.x() + sp.margin_ahead, t.truck.hi.y() + sp.margin_side,
                         t.truck.hi.z() + sp.margin_above);
      if (lines[i + 1] <= near_hi[a] + 1e-12 && lines[i - 1] >= near_lo[a] - 1e-12) CHECK(d0 <= 0.4 + 1e-12);
      CHECK(d0 <= 8.0 * 1.3);
    }
    INFO("axis " << a);
    CHECK(max_jump < 2.0);
  }
}

TEST_CASE("case-file options are read and bad ones are named", "[mesh][truck][case]") {
  auto cf = CaseFile::from_string(R"(
[mesh]
size = 0.8
elements = "hexa"
[mesh.truck]
cab_length = 2.5
[mesh.spacing]
near = 0.5
)",
                                  "mesh.toml");
  const auto o = read_truck_in_duct_options(cf.root().table("mesh"));
  CHECK(o.spacing.size == 0.8);
  CHECK(o.elements == TruckMeshElements::hexa);
  CHECK(o.truck.cab_length == 2.5);
  CHECK(o.spacing.near_spacing == 0.5);
  CHECK(o.truck.length == 12.0);
  CHECK_NOTHROW(cf.check_no_unknown_keys());

  auto mixed = CaseFile::from_string("[mesh]\nelements = \"mixed\"\nhex_layers = 3\n", "mixed.toml");
  const auto om = read_truck_in_duct_options(mixed.root().table("mesh"));
  CHECK(om.elements == TruckMeshElements::mixed);
  CHECK(om.hex_layers == 3);

  auto bad = CaseFile::from_string("[mesh]\n[mesh.truck]\ncab_length = 11.9\n", "bad.toml");
  CHECK_THAT(error_of([&] { read_truck_in_duct_options(bad.root().table("mesh")); }),
             ContainsSubstring("bad.toml:3") && ContainsSubstring("cab_length"));
  auto typo = CaseFile::from_string("[mesh]\nsizee = 2\n", "typo.toml");
  read_truck_in_duct_options(typo.root().table("mesh"));
  CHECK_THAT(error_of([&] { typo.check_no_unknown_keys(); }), ContainsSubstring("sizee"));
  auto kind = CaseFile::from_string("[mesh]\nelements = \"prism\"\n", "kind.toml");
  CHECK_THAT(error_of([&] { read_truck_in_duct_options(kind.root().table("mesh")); }),
             ContainsSubstring("elements"));

  auto margin = CaseFile::from_string("[mesh]\n[mesh.spacing]\nmargin_ahead = 30.0\n", "margin.toml");
  CHECK_THAT(error_of([&] { read_truck_in_duct_options(margin.root().table("mesh")); }),
             ContainsSubstring("margin.toml:3") && ContainsSubstring("margin_ahead"));

  TruckInDuctOptions o2;
  o2.truck.cab_height = 4.0;
  CHECK_THAT(error_of([&] { validate(o2); }), ContainsSubstring("truck.cab_height"));
}

TEST_CASE("the truck mesh survives a CGNS round trip with its patches", "[mesh][truck][io]") {
  const TruckInDuct t = make_truck_in_duct(options_with(0.3, TruckMeshElements::tetra));
  const auto path = (vehaero::test::scratch_dir("truck_mesh_cgns") / "truck.cgns").string();
  io::write_cgns_mesh(path, t.mesh);
  const Mesh back = io::read_cgns_mesh(path);
  CHECK(back.num_nodes() == t.mesh.num_nodes());
  CHECK(back.num_elements() == t.mesh.num_elements());
  CHECK(back.num_boundary_faces() == t.mesh.num_boundary_faces());
  CHECK(back.element_nodes == t.mesh.element_nodes);
  REQUIRE(back.num_patches() == t.mesh.num_patches());
  for (const std::string& name : t.mesh.patch_names) {
    const int p = back.find_patch(name);
    REQUIRE(p >= 0);
    const auto faces = std::count(back.face_patch.begin(), back.face_patch.end(), p);
    CHECK(faces == std::count(t.mesh.face_patch.begin(), t.mesh.face_patch.end(), t.mesh.find_patch(name)));
  }
  Real worst = 0;
  for (Index i = 0; i < t.mesh.num_nodes(); ++i)
    worst = vehaero::test::max_finite(worst, (back.points[i] - t.mesh.points[i]).norm());
  CHECK(worst == 0.0);  // doubles are stored as doubles
}
