// Wall distance (les/wall_distance.hpp): exact point-to-triangle distance, the BVH search against
// brute force, analytic distances to a plane and a box, MPI gathering, and a timing run.
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "error_norms.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/log.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/les/wall_distance.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/partition.hpp"

using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using vehaero::Error;
using vehaero::Index;
using vehaero::Real;
using vehaero::Vec3;
using namespace vehaero::les;
namespace mesh = vehaero::mesh;

namespace {

struct Random {
  std::uint64_t state;
  Real next() {  // uniform in [0, 1)
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<Real>(z >> 11) / 9007199254740992.0;
  }
  Vec3 in_box(const Vec3& lo, const Vec3& hi) {
    return {lo.x() + (hi.x() - lo.x()) * next(), lo.y() + (hi.y() - lo.y()) * next(),
            lo.z() + (hi.z() - lo.z()) * next()};
  }
};

// Brute force: every triangle, the same exact point-triangle distance.
Real brute_force(const WallTriangles& t, const Vec3& p) {
  Real best = std::numeric_limits<Real>::infinity();
  for (Index k = 0; k < t.num_triangles(); ++k)
    best = std::min(
        best, (closest_point_on_triangle(p, t.vertex(k, 0), t.vertex(k, 1), t.vertex(k, 2)) - p).norm());
  return best;
}

// Exact distance from p to the surface of the box [lo, hi]: outside, the norm of the per-axis
// excess (face, edge or corner region); inside, the nearest face.
Real box_surface_distance(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 excess = (lo - p).cwiseMax(p - hi).cwiseMax(Vec3::Zero());
  if (excess.squaredNorm() > 0.0) return excess.norm();
  return std::min((p - lo).minCoeff(), (hi - p).minCoeff());
}

// A closed sphere-like surface: an octahedron, each triangle split into 4 `levels` times, the
// nodes pushed onto the sphere of radius r.
WallTriangles sphere(int levels, Real r) {
  std::vector<std::array<Vec3, 3>> tris;
  const Vec3 v[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                       {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const auto& t : f) tris.push_back({v[t[0]], v[t[1]], v[t[2]]});
  for (int l = 0; l < levels; ++l) {
    std::vector<std::array<Vec3, 3>> finer;
    for (const auto& t : tris) {
      const Vec3 ab = (t[0] + t[1]).normalized(), bc = (t[1] + t[2]).normalized(),
                 ca = (t[2] + t[0]).normalized();
      finer.push_back({t[0], ab, ca});
      finer.push_back({ab, t[1], bc});
      finer.push_back({ca, bc, t[2]});
      finer.push_back({ab, bc, ca});
    }
    tris.swap(finer);
  }
  WallTriangles out;
  for (const auto& t : tris) {
    for (const auto& p : t) out.vertices.push_back(r * p);
    out.triangle_face.push_back(out.num_faces());
    out.face_rank.push_back(0);
    out.face_local.push_back(out.num_faces());
    out.face_boundary_face.push_back(out.num_faces());
    out.face_global.push_back(-1);
  }
  return out;
}

}  // namespace

TEST_CASE("closest point on a triangle: every Voronoi region and the projection property",
          "[les][walldist]") {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 1, 0);
  auto closest = [&](const Vec3& p) { return closest_point_on_triangle(p, a, b, c); };
  CHECK((closest({0.5, 0.25, 3.0}) - Vec3(0.5, 0.25, 0.0)).norm() == 0.0);  // face
  CHECK((closest({-1.0, -1.0, 1.0}) - a).norm() == 0.0);                    // vertex a
  CHECK((closest({3.0, -0.5, 0.0}) - b).norm() == 0.0);                     // vertex b
  CHECK((closest({-0.5, 2.0, 0.0}) - c).norm() == 0.0);                     // vertex c
  CHECK((closest({1.0, -2.0, 1.0}) - Vec3(1.0, 0.0, 0.0)).norm() < 1e-15);  // edge ab
  CHECK((closest({-3.0, 0.5, 0.0}) - Vec3(0.0, 0.5, 0.0)).norm() < 1e-15);  // edge ca
  // Edge bc: the foot of the perpendicular from p = (2, 1, 0) on the line x + 2y = 2 is (1.6, 0.2).
  CHECK((closest({2.0, 1.0, 0.0}) - Vec3(1.6, 0.2, 0.0)).norm() < 1e-15);

  // For random triangles and points, q is the projection onto the convex triangle iff q is in it and
  // (p - q).(v - q) <= 0 for its three vertices.
  Random rng{11};
  for (int k = 0; k < 2000; ++k) {
    const Vec3 lo(-1, -1, -1), hi(1, 1, 1);
    const Vec3 ta = rng.in_box(lo, hi), tb = rng.in_box(lo, hi), tc = rng.in_box(lo, hi);
    const Vec3 p = rng.in_box(2 * lo, 2 * hi);
    const Vec3 q = closest_point_on_triangle(p, ta, tb, tc);
    const Vec3 n = (tb - ta).cross(tc - ta);
    CHECK(std::abs((q - ta).dot(n)) <= 1e-12 * n.norm());  // in the plane
    for (const Vec3* v : {&ta, &tb, &tc}) CHECK((p - q).dot(*v - q) <= 1e-12);
    // In the triangle: the barycentric coordinates are >= 0.
    const Real area = n.norm();
    CHECK((tb - q).cross(tc - q).dot(n) >= -1e-12 * area);
    CHECK((tc - q).cross(ta - q).dot(n) >= -1e-12 * area);
    CHECK((ta - q).cross(tb - q).dot(n) >= -1e-12 * area);
  }
  // A degenerate (collinear) triangle is its edges.
  CHECK((closest_point_on_triangle({1.0, 1.0, 0.0}, a, b, Vec3(1.0, 0.0, 0.0)) - Vec3(1.0, 0.0, 0.0)).norm() <
        1e-15);
  CHECK((closest_point_on_triangle({3.0, 1.0, 0.0}, a, a, a) - a).norm() == 0.0);
}

TEST_CASE("distance to a plane wall: every node's distance is its height", "[les][walldist]") {
  for (auto elements : {mesh::BoxElements::hexa, mesh::BoxElements::tetra, mesh::BoxElements::mixed}) {
    mesh::BoxSpec spec;
    spec.cells = {6, 5, 7};
    spec.lengths = {2.0, 1.5, 1.0};
    spec.grading = {1.0, 1.0, 3.0};
    spec.elements = elements;
    const mesh::Mesh m = mesh::make_box(spec);
    const auto d = wall_distance(m, {"zmin"});
    for (Index i = 0; i < m.num_nodes(); ++i) CHECK_THAT(d[i], WithinAbs(m.points[i].z(), 1e-15));
    // Two walls: the nearer one.
    const auto d2 = wall_distance(m, {"zmin", "zmax"});
    for (Index i = 0; i < m.num_nodes(); ++i)
      CHECK_THAT(d2[i], WithinAbs(std::min(m.points[i].z(), 1.0 - m.points[i].z()), 1e-15));
  }
}

TEST_CASE("distance to the surface of a box: faces, edges and corners, inside and outside",
          "[les][walldist]") {
  mesh::BoxSpec spec;
  spec.cells = {8, 5, 6};
  spec.lengths = {2.0, 1.0, 1.5};
  spec.origin = {-1.0, 0.5, 0.0};
  spec.grading = {2.0, 0.5, 1.0};
  spec.elements = mesh::BoxElements::mixed;
  const mesh::Mesh m = mesh::make_box(spec);
  const WallDistance search(extract_wall_triangles(m, {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"}));
  const Vec3 lo = spec.origin, hi = spec.origin + spec.lengths;
  Random rng{5};
  int outside = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 p = rng.in_box(lo - Vec3::Constant(1.0), hi + Vec3::Constant(1.0));
    outside += (p.array() < lo.array()).any() || (p.array() > hi.array()).any();
    // Rounding of the coordinates and of the graded lattice: a few ulps of the box size.
    CHECK_THAT(search.nearest(p).distance, WithinAbs(box_surface_distance(p, lo, hi), 1e-14));
  }
  CHECK(outside > 10000);  // most points are in the face, edge and corner regions outside
  // The named patch must exist.
  CHECK_THAT(std::string([&] {
               try {
                 (void)extract_wall_triangles(m, {"truck"});
               } catch (const Error& e) {
                 return std::string(e.what());
               }
               return std::string();
             }()),
             ContainsSubstring("no patch 'truck'") && ContainsSubstring("xmin"));
}

TEST_CASE("sphere-like closed surface: BVH search identical to brute force", "[les][walldist]") {
  const Real r = 1.3;
  const WallTriangles tris = sphere(4, r);  // 2048 triangles
  REQUIRE(tris.num_triangles() == 2048);
  const WallDistance search(tris);
  Random rng{9};
  std::vector<Vec3> points;
  for (int k = 0; k < 3000; ++k) points.push_back(rng.in_box(Vec3::Constant(-3.0), Vec3::Constant(3.0)));
  // Points very close to the surface and at the centre (every triangle at nearly the same distance).
  for (int k = 0; k < 200; ++k)
    points.push_back(r * (1.0 + 1e-3 * (rng.next() - 0.5)) *
                     rng.in_box(Vec3::Constant(-1), Vec3::Constant(1)).normalized());
  points.push_back(Vec3::Zero());
  std::vector<Real> d(points.size());
  std::vector<Index> tri(points.size());
  search.compute(points.data(), static_cast<Index>(points.size()), d.data(), tri.data());
  // The chord error of the tessellation: triangles lie inside the sphere by at most r (1 - cos(angle)).
  const Real sag = 5e-3 * r;  // measured: up to 3.3e-3 r at level 4 (octahedron triangles are uneven)
  for (std::size_t k = 0; k < points.size(); ++k) {
    CHECK(d[k] == brute_force(tris, points[k]));  // the same minimum, bit for bit
    const Vec3& p = points[k];
    const Vec3 q =
        closest_point_on_triangle(p, tris.vertex(tri[k], 0), tris.vertex(tri[k], 1), tris.vertex(tri[k], 2));
    CHECK((q - p).norm() == d[k]);
    CHECK_THAT(d[k], WithinAbs(std::abs(p.norm() - r), sag));
  }
  // A non-finite point is NaN, not a crash (regression: the empty search result was dereferenced).
  const NearestWall bad = search.nearest(Vec3(std::nan(""), 0.0, 0.0), 5);
  CHECK(std::isnan(bad.distance));
  CHECK(bad.triangle == -1);
  // No triangles: infinitely far.
  CHECK(std::isinf(WallDistance(WallTriangles{}).nearest(Vec3::Zero()).distance));
}

TEST_CASE("distributed mesh: gathered walls give the serial distances, each face once",
          "[les][walldist][mpi]") {
  const vehaero::Communicator comm = vehaero::Communicator::world();
  mesh::BoxSpec spec;
  spec.cells = {8, 6, 5};
  spec.elements = mesh::BoxElements::mixed;
  const mesh::Mesh global = mesh::make_box(spec);
  const std::vector<std::string> walls{"ymin", "zmax", "xmax"};
  const auto serial = wall_distance(global, walls);
  const auto part = mesh::partition_nodes(mesh::build_dual_geometry(global), comm.size());
  const mesh::DistributedMesh dm = mesh::distribute(global, part, comm);
  const auto local = wall_distance(dm, walls);
  REQUIRE(local.size() == static_cast<std::size_t>(dm.num_nodes()));
  for (Index i = 0; i < dm.num_nodes(); ++i)
    CHECK(local[i] == serial[static_cast<std::size_t>(dm.local_to_global[i])]);

  const WallTriangles mine = extract_wall_triangles(dm.mesh, walls, comm.rank(), &dm.face_global);
  const WallTriangles all = gather_wall_triangles(mine, comm);
  const WallTriangles reference = extract_wall_triangles(global, walls);
  CHECK(all.num_faces() == reference.num_faces());
  CHECK(all.num_triangles() == reference.num_triangles());
  // Per-face values come back to the face they belong to.
  std::vector<Real> values(static_cast<std::size_t>(mine.num_faces()));
  for (Index f = 0; f < mine.num_faces(); ++f) values[f] = static_cast<Real>(mine.face_global[f]);
  const auto gathered = gather_wall_face_values(all, values, comm);
  for (Index f = 0; f < all.num_faces(); ++f) CHECK(gathered[f] == static_cast<Real>(all.face_global[f]));
}

// Not part of the regular run (hidden tag): ~50 k wall triangles, 1 M query points in mesh order.
// Run with: test_les "[timing]"
TEST_CASE("timing: 1 M points against about 50 k triangles", "[.][timing]") {
  mesh::BoxSpec surface;
  surface.cells = {64, 64, 64};
  surface.elements = mesh::BoxElements::tetra;
  const mesh::Mesh walls = mesh::make_box(surface);
  auto t0 = std::chrono::steady_clock::now();
  const WallDistance search(extract_wall_triangles(walls, {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"}));
  auto t1 = std::chrono::steady_clock::now();
  // Query points: the nodes of a 100^3-cell lattice around the unit box (1.03 M nodes, mesh order).
  mesh::BoxSpec volume;
  volume.cells = {100, 100, 100};
  volume.lengths = {3.0, 3.0, 3.0};
  volume.origin = {-1.0, -1.0, -1.0};
  std::vector<Vec3> points;
  {
    const auto& lattice = mesh::graded_axis(100, -1.0, 3.0, 1.0);
    for (Real z : lattice)
      for (Real y : lattice)
        for (Real x : lattice) points.emplace_back(x, y, z);
  }
  auto t2 = std::chrono::steady_clock::now();
  const auto d = search.compute(points);
  auto t3 = std::chrono::steady_clock::now();
  const Real build = std::chrono::duration<Real>(t1 - t0).count(),
             query = std::chrono::duration<Real>(t3 - t2).count();
  Real max_error = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k)
    max_error = vehaero::test::max_finite(
        max_error, std::abs(d[k] - box_surface_distance(points[k], Vec3::Zero(), Vec3::Ones())));
  vehaero::log::info(
      "wall distance: {} triangles (build {:.3f} s), {} points in {:.3f} s = {:.3f} us/point, max error "
      "{:.2e}",
      search.triangles().num_triangles(), build, points.size(), query, 1e6 * query / points.size(),
      max_error);
  CHECK(max_error < 1e-14);
  // The same points in random order: no help from the previous point's hint (worst case).
  Random rng{1};
  for (std::size_t k = points.size() - 1; k > 0; --k)
    std::swap(points[k], points[static_cast<std::size_t>(rng.next() * static_cast<Real>(k + 1))]);
  auto t4 = std::chrono::steady_clock::now();
  const auto shuffled = search.compute(points);
  auto t5 = std::chrono::steady_clock::now();
  const Real random_query = std::chrono::duration<Real>(t5 - t4).count();
  vehaero::log::info("wall distance, random order: {:.3f} s = {:.3f} us/point", random_query,
                     1e6 * random_query / static_cast<Real>(points.size()));
  for (std::size_t k = 0; k < points.size(); k += 97)
    CHECK_THAT(shuffled[k], WithinAbs(box_surface_distance(points[k], Vec3::Zero(), Vec3::Ones()), 1e-14));
}
