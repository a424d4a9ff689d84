// The exact discrete GCL of motion::MovingDualGeometry: recomputed geometry identical to
// build_dual_geometry, swept volumes of every dual cell adding up to its volume change, rigid
// motions, and a check that the tolerance separates the exact rule from the midpoint rule.
//
// Why 1e-13 relative to V_i: both sides of V_i^{n+1} - V_i^n = net_i are sums of a few hundred
// terms (cones, swept sub-triangles), each a product of three lengths of the cell rounded to a
// few ulps of the cell size h (the cones and areas are taken relative to points inside the cell,
// corner displacements are exact differences), so the residual is a few hundred ulps of V_i at
// most; measured here it is at most 2e-15 of V_i (printed by each test), and 7e-15 on the 1 M-node
// tetrahedral truck mesh (bench_moving_dual). 1e-13 leaves a factor of 15 or more for other
// meshes and motions, yet a missing or wrong sub-triangle term is an error of order |dV| / V
// (1e-2 here) and the midpoint rule's O((d/h)^3) error reaches 1e-8 of V_i: both fail by orders
// of magnitude (the midpoint case is asserted below).
#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "error_norms.hpp"
#include "gcl_support.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"
#include "vehaero/motion/moving_dual.hpp"

using namespace vehaero;
using namespace vehaero::mesh;
using vehaero::motion::MovingDualGeometry;
using vehaero::motion::SweptVolumes;
using vehaero::test::GclResidual;
using vehaero::test::wavy_positions;

namespace {

constexpr Real kGclTolerance = 1e-13;

Mesh box_mesh(BoxElements elements) {
  BoxSpec spec;
  spec.cells = {8, 5, 4};
  spec.lengths = Vec3(2.0, 1.0, 0.75);
  spec.origin = Vec3(-0.4, 0.3, 1.1);  // off the origin: coordinates are not small multiples of h
  spec.grading = {1.5, 1.0, 0.7};
  spec.elements = elements;
  Mesh m = make_box(spec);
  perturb_interior_nodes(m, 0.2, 4242);
  return m;
}

Mesh truck_mesh(TruckMeshElements elements) {
  TruckInDuctOptions o;
  o.elements = elements;
  o.spacing.size = 0.3;  // a few thousand nodes
  return make_truck_in_duct(o).mesh;
}

struct NamedMesh {
  std::string name;
  Mesh mesh;
  Real amplitude;   ///< of the wavy motion, m
  Real wavelength;  ///< m
};

std::vector<NamedMesh> test_meshes() {
  std::vector<NamedMesh> meshes;
  for (BoxElements e : kAllBoxElements)
    meshes.push_back({"box " + std::string(name(e)), box_mesh(e), 0.01, 1.0});
  meshes.push_back({"truck hexa", truck_mesh(TruckMeshElements::hexa), 0.1, 10.0});
  meshes.push_back({"truck tetra", truck_mesh(TruckMeshElements::tetra), 0.1, 10.0});
  meshes.push_back({"truck mixed", truck_mesh(TruckMeshElements::mixed), 0.1, 10.0});
  return meshes;
}

void require_identical(const DualGeometry& a, const DualGeometry& b) {
  REQUIRE(a.volume.size() == b.volume.size());
  REQUIRE(a.edges == b.edges);
  Index volume_diff = 0, area_diff = 0, boundary_diff = 0, moment_diff = 0;
  for (std::size_t i = 0; i < a.volume.size(); ++i) volume_diff += a.volume[i] != b.volume[i];
  for (std::size_t e = 0; e < a.edges.size(); ++e) area_diff += a.edge_area[e] != b.edge_area[e];
  REQUIRE(a.edge_moment.size() == b.edge_moment.size());
  for (std::size_t e = 0; e < a.edge_moment.size(); ++e) moment_diff += a.edge_moment[e] != b.edge_moment[e];
  REQUIRE(a.patches.size() == b.patches.size());
  for (std::size_t p = 0; p < a.patches.size(); ++p) {
    REQUIRE(a.patches[p].nodes == b.patches[p].nodes);
    for (std::size_t s = 0; s < a.patches[p].area.size(); ++s)
      boundary_diff += a.patches[p].area[s] != b.patches[p].area[s];
  }
  CHECK(volume_diff == 0);
  CHECK(area_diff == 0);
  CHECK(moment_diff == 0);
  CHECK(boundary_diff == 0);
}

/// A dual with the layout of `dual` and values that are all wrong, so that a test of update()
/// cannot pass by leaving values alone.
DualGeometry scrambled(DualGeometry dual) {
  for (Real& v : dual.volume) v = -1.0;
  for (Vec3& a : dual.edge_area) a = Vec3(1, 2, 3);
  for (Mat3& m : dual.edge_moment) m = Mat3::Identity();
  for (auto& p : dual.patches)
    for (Vec3& a : p.area) a = Vec3(3, 2, 1);
  return dual;
}

// ---- an independent, brute-force evaluation of the swept volumes, with either rule ----

enum class Rule { simpson, midpoint };

/// Swept volume of the triangle whose corners at time s in [0, 1] are corners(s) (linear in s).
template <typename Corners>
Real swept_triangle(const Corners& corners, Rule rule) {
  const std::array<Vec3, 3> c0 = corners(0.0), cm = corners(0.5), c1 = corners(1.0);
  const auto area = [](const std::array<Vec3, 3>& c) -> Vec3 {
    return 0.5 * (c[1] - c[0]).cross(c[2] - c[0]);
  };
  const Vec3 dbar = ((c1[0] - c0[0]) + (c1[1] - c0[1]) + (c1[2] - c0[2])) / 3.0;
  if (rule == Rule::midpoint) return dbar.dot(area(cm));
  return dbar.dot(area(c0) + 4.0 * area(cm) + area(c1)) / 6.0;
}

SweptVolumes reference_swept(const Mesh& mesh, const DualGeometry& dual, const std::vector<Vec3>& x0,
                             const std::vector<Vec3>& x1, Rule rule) {
  SweptVolumes out;
  out.edge.assign(dual.edges.size(), 0.0);
  for (const auto& p : dual.patches) out.boundary.emplace_back(p.nodes.size(), 0.0);
  const auto at = [&](Index v, Real s) -> Vec3 { return (1.0 - s) * x0[v] + s * x1[v]; };
  const auto mean = [&](const Index* v, int count, Real s) -> Vec3 {
    Vec3 c = Vec3::Zero();
    for (int k = 0; k < count; ++k) c += at(v[k], s);
    return c / count;
  };
  for (Index e = 0; e < mesh.num_elements(); ++e) {
    const ElementTopology& t = topology(mesh.element_type(e));
    const NodeList nodes = mesh.element(e);
    for (int f = 0; f < t.num_faces; ++f) {
      const LocalFace& face = t.faces[f];
      Index fn[4];
      for (int k = 0; k < face.size; ++k) fn[k] = nodes[face.nodes[k]];
      for (int k = 0; k < face.size; ++k) {
        const Index p = fn[k], q = fn[(k + 1) % face.size];
        const Index edge = find_edge(dual.edges, p, q);
        if (edge < 0) continue;
        // (edge midpoint, element centroid, face centroid): area vector from p to q.
        const auto corners = [&](Real s) {
          return std::array<Vec3, 3>{0.5 * (at(p, s) + at(q, s)), mean(nodes.data, nodes.size, s),
                                     mean(fn, face.size, s)};
        };
        out.edge[edge] += (p < q ? 1.0 : -1.0) * swept_triangle(corners, rule);
      }
    }
  }
  const std::vector<BoundaryFaceMatch> match = match_boundary_faces(mesh);
  for (Index f = 0; f < mesh.num_boundary_faces(); ++f) {
    const LocalFace& face = topology(mesh.element_type(match[f].element)).faces[match[f].local_face];
    const NodeList nodes = mesh.element(match[f].element);
    Index fn[4];
    for (int k = 0; k < face.size; ++k) fn[k] = nodes[face.nodes[k]];
    const auto& listed = dual.patches[mesh.face_patch[f]].nodes;
    for (int k = 0; k < face.size; ++k) {
      const auto it = std::lower_bound(listed.begin(), listed.end(), fn[k]);
      if (it == listed.end() || *it != fn[k]) continue;
      const Index a = fn[k], next = fn[(k + 1) % face.size], prev = fn[(k + face.size - 1) % face.size];
      const auto first = [&](Real s) {
        return std::array<Vec3, 3>{at(a, s), 0.5 * (at(a, s) + at(next, s)), mean(fn, face.size, s)};
      };
      const auto second = [&](Real s) {
        return std::array<Vec3, 3>{at(a, s), mean(fn, face.size, s), 0.5 * (at(a, s) + at(prev, s))};
      };
      out.boundary[mesh.face_patch[f]][it - listed.begin()] +=
          swept_triangle(first, rule) + swept_triangle(second, rule);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("update at unchanged positions reproduces build_dual_geometry exactly", "[motion][gcl]") {
  for (const NamedMesh& m : test_meshes()) {
    INFO(m.name);
    for (auto moments : {DualGeometryOptions::Moments::never, DualGeometryOptions::Moments::always}) {
      DualGeometryOptions options;
      options.edge_moments = moments;
      const DualGeometry ref = build_dual_geometry(m.mesh, options);
      DualGeometry dual = scrambled(ref);
      MovingDualGeometry moving(m.mesh, ref);
      const SweptVolumes& swept = moving.update(m.mesh.points, m.mesh.points, dual);
      require_identical(dual, ref);
      Index nonzero = 0;
      for (Real s : swept.edge) nonzero += s != 0.0;
      for (const auto& b : swept.boundary)
        for (Real s : b) nonzero += s != 0.0;
      CHECK(nonzero == 0);
    }
  }
}

TEST_CASE("swept volumes add up to the volume change of every dual cell (non-rigid motion)",
          "[motion][gcl]") {
  constexpr int kSteps = 60;
  constexpr Real kDt = 0.1;  // in the motion's time unit: ~0.1 of its period per step
  for (const NamedMesh& m : test_meshes()) {
    INFO(m.name);
    Mesh moved = m.mesh;
    std::vector<Vec3> x_old = wavy_positions(m.mesh.points, 0.0, m.amplitude, m.wavelength);
    moved.points = x_old;
    DualGeometry dual = build_dual_geometry(moved);
    MovingDualGeometry moving(m.mesh, dual);
    GclResidual residual, midpoint;
    std::vector<Real> net, v_old;
    Real max_swept = 0.0;  // the largest |net_i| / V_i: how much the motion changes the cells
    for (int step = 1; step <= kSteps; ++step) {
      const std::vector<Vec3> x_new = wavy_positions(m.mesh.points, step * kDt, m.amplitude, m.wavelength);
      v_old = dual.volume;
      const SweptVolumes& swept = moving.update(x_old, x_new, dual);
      motion::net_swept_volume(dual, swept, net);
      residual.add(v_old, dual.volume, net, net.size(), kGclTolerance);
      for (std::size_t i = 0; i < net.size(); ++i)
        max_swept = vehaero::test::max_finite(max_swept, std::abs(net[i]) / dual.volume[i]);
      if (step % 20 == 1) {
        // The geometry at the new positions is the one build_dual_geometry gives, bit for bit;
        // the swept volumes are those of the brute-force Simpson evaluation, and the midpoint
        // rule on the same step violates the GCL by far more than the tolerance.
        moved.points = x_new;
        require_identical(dual, build_dual_geometry(moved));
        const SweptVolumes simpson = reference_swept(m.mesh, dual, x_old, x_new, Rule::simpson);
        Real worst = 0.0;
        for (std::size_t e = 0; e < simpson.edge.size(); ++e)
          worst = vehaero::test::max_finite(
              worst, std::abs(simpson.edge[e] - swept.edge[e]) / dual.edge_area[e].norm());
        CHECK(worst <= 1e-13 * m.amplitude);
        const SweptVolumes mid = reference_swept(m.mesh, dual, x_old, x_new, Rule::midpoint);
        motion::net_swept_volume(dual, mid, net);
        midpoint.add(v_old, dual.volume, net, net.size(), kGclTolerance);
      }
      x_old = x_new;
    }
    std::printf(
        "GCL %-12s %6d nodes, %d steps: max |dV - net| / V = %.2e (max |dV| / V = %.1e); "
        "midpoint rule: %.2e at %ld node-steps above 1e-13\n",
        m.name.c_str(), m.mesh.num_nodes(), kSteps, residual.max_relative, max_swept, midpoint.max_relative,
        midpoint.violations);
    CHECK(residual.violations == 0);
    CHECK(residual.max_relative <= kGclTolerance);
    CHECK(max_swept > 1e-4);  // the motion does change the cells
    // The test discriminates: the midpoint rule fails it at many nodes, by orders of magnitude.
    CHECK(midpoint.violations > m.mesh.num_nodes() / 10);
    CHECK(midpoint.max_relative > 1e3 * kGclTolerance);
  }
}

TEST_CASE("a rigid translation sweeps d . A per face and nothing net; a rotation keeps volumes",
          "[motion][gcl]") {
  for (const NamedMesh& m : test_meshes()) {
    INFO(m.name);
    const DualGeometry ref = build_dual_geometry(m.mesh);
    MovingDualGeometry moving(m.mesh, ref);
    std::vector<Real> scale;
    dual_cell_closure(ref, &scale);  // sum of |A| over each cell's faces

    SECTION("translation") {
      const Vec3 d = m.amplitude * Vec3(0.3, -0.5, 0.8);
      std::vector<Vec3> x_new = m.mesh.points;
      for (Vec3& x : x_new) x += d;
      DualGeometry dual = ref;
      const SweptVolumes& swept = moving.update(m.mesh.points, x_new, dual);
      Index bad_edges = 0, bad_boundary = 0, bad_net = 0, bad_volume = 0;
      for (std::size_t e = 0; e < ref.edges.size(); ++e)
        bad_edges += !(std::abs(swept.edge[e] - d.dot(ref.edge_area[e])) <=
                       1e-13 * d.norm() * ref.edge_area[e].norm());
      for (std::size_t p = 0; p < ref.patches.size(); ++p)
        for (std::size_t s = 0; s < ref.patches[p].area.size(); ++s)
          bad_boundary += !(std::abs(swept.boundary[p][s] - d.dot(ref.patches[p].area[s])) <=
                            1e-13 * d.norm() * ref.patches[p].area[s].norm());
      std::vector<Real> net;
      motion::net_swept_volume(dual, swept, net);
      for (std::size_t i = 0; i < net.size(); ++i) {
        bad_net += !(std::abs(net[i]) <= 1e-13 * d.norm() * scale[i]);
        bad_volume += !(std::abs(dual.volume[i] - ref.volume[i]) <= kGclTolerance * ref.volume[i]);
      }
      CHECK(bad_edges == 0);
      CHECK(bad_boundary == 0);
      CHECK(bad_net == 0);
      CHECK(bad_volume == 0);
    }
    SECTION("rotation") {
      // 0.05 rad per step about a tilted axis through a point off the mesh, 20 steps: node paths
      // are chords, so cells change within a step, but every step ends on a rigid image.
      const Eigen::AngleAxisd step(0.05, Vec3(0.2, -0.4, 1.0).normalized());
      const Vec3 centre = m.mesh.points[0] + Vec3(0.3, 0.2, -0.1) * m.wavelength;
      DualGeometry dual = ref;
      std::vector<Vec3> x_old = m.mesh.points, x_new(x_old.size());
      std::vector<Real> v_old, net;
      GclResidual residual;
      Index bad_volume = 0;
      for (int n = 0; n < 20; ++n) {
        for (std::size_t i = 0; i < x_old.size(); ++i) x_new[i] = centre + step * (x_old[i] - centre);
        v_old = dual.volume;
        motion::net_swept_volume(dual, moving.update(x_old, x_new, dual), net);
        residual.add(v_old, dual.volume, net, net.size(), kGclTolerance);
        for (std::size_t i = 0; i < net.size(); ++i)
          bad_volume += !(std::abs(dual.volume[i] - ref.volume[i]) <= kGclTolerance * ref.volume[i]);
        x_old = x_new;
      }
      // And the geometry did turn with the mesh (a no-op update would keep volumes too).
      const Eigen::Matrix3d turned = Eigen::AngleAxisd(20 * step.angle(), step.axis()).toRotationMatrix();
      Index bad_area = 0;
      for (std::size_t e = 0; e < ref.edges.size(); ++e)
        bad_area +=
            !((dual.edge_area[e] - turned * ref.edge_area[e]).norm() <= 1e-12 * ref.edge_area[e].norm());
      CHECK(residual.violations == 0);
      CHECK(bad_volume == 0);
      CHECK(bad_area == 0);
    }
  }
}

TEST_CASE("the GCL residual check fails on NaN and on a wrong sign", "[motion][gcl]") {
  const std::vector<Real> v_old{1.0, 2.0, 3.0}, v_new{1.1, 2.0, 3.0};
  GclResidual ok;
  ok.add(v_old, v_new, {0.1, 0.0, 0.0}, 3, kGclTolerance);
  CHECK(ok.violations == 0);
  GclResidual nan;
  nan.add(v_old, v_new, {0.1, std::nan(""), 0.0}, 3, kGclTolerance);
  CHECK(nan.violations == 1);
  CHECK(std::isnan(nan.max_relative));
  GclResidual sign;
  sign.add(v_old, v_new, {-0.1, 0.0, 0.0}, 3, kGclTolerance);
  CHECK(sign.violations == 1);
}

TEST_CASE("MovingDualGeometry rejects a dual or positions that do not fit", "[motion][gcl]") {
  const Mesh mesh = box_mesh(BoxElements::hexa);
  const DualGeometry ref = build_dual_geometry(mesh);
  DualGeometry wrong = ref;
  wrong.edges[3] = {0, mesh.num_nodes() - 1};  // not a mesh edge (and out of order)
  CHECK_THROWS_AS(MovingDualGeometry(mesh, wrong), Error);
  MovingDualGeometry moving(mesh, ref);
  DualGeometry dual = ref;
  std::vector<Vec3> fewer(mesh.points.begin(), mesh.points.end() - 1);
  CHECK_THROWS_AS(moving.update(mesh.points, fewer, dual), Error);
  dual.edge_area.pop_back();
  CHECK_THROWS_AS(moving.update(mesh.points, mesh.points, dual), Error);
}
