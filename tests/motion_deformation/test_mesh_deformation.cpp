// Mesh deformation for yaw (motion/mesh_deformation.hpp) on the truck-in-duct mesh: the vehicle
// turns rigidly, the far-field walls do not move, the top and bottom nodes stay in their planes,
// no volume turns non-positive; key frames reproduce the sampled deformation exactly at the frames
// and within the chord bound r (w h)^2 / 8 between them.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "error_message.hpp"
#include "error_norms.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"
#include "vehaero/motion/mesh_deformation.hpp"

using Catch::Matchers::ContainsSubstring;
using vehaero::test::error_of;
using namespace vehaero;
using namespace vehaero::motion;

namespace {

constexpr Real kDeg = 3.14159265358979323846 / 180.0;

const char* layout_name(mesh::TruckMeshElements e) {
  return e == mesh::TruckMeshElements::hexa    ? "hexa"
         : e == mesh::TruckMeshElements::tetra ? "tetra"
                                               : "mixed";
}

// Small truck meshes (a few thousand nodes), built once per layout.
const mesh::TruckInDuct& truck(mesh::TruckMeshElements elements) {
  static std::map<mesh::TruckMeshElements, mesh::TruckInDuct> cache;
  auto it = cache.find(elements);
  if (it == cache.end()) {
    mesh::TruckInDuctOptions o;
    o.spacing.size = 0.5;
    o.elements = elements;
    o.hex_layers = 2;
    it = cache.emplace(elements, mesh::make_truck_in_duct(o)).first;
  }
  return it->second;
}

std::vector<Index> patch_nodes(const mesh::Mesh& m, const std::string& name) {
  const int p = m.find_patch(name);
  REQUIRE(p >= 0);
  std::set<Index> nodes;
  for (Index f = 0; f < m.num_boundary_faces(); ++f)
    if (m.face_patch[f] == p)
      for (Index v : m.boundary_face(f)) nodes.insert(v);
  return {nodes.begin(), nodes.end()};
}

Vec3 rotated(const Vec3& x, Real angle) {
  return Eigen::AngleAxisd(angle, Vec3::UnitZ()) * x;  // centre at the origin (the truck's CG)
}

Real horizontal_radius(const Vec3& x) {
  return std::hypot(x.x(), x.y());
}

}  // namespace

TEST_CASE("the ramp is 1 inside r_inner, 0 outside r_outer, monotone and C^1", "[motion]") {
  const Real ri = 2, ro = 10;
  CHECK(BlendedYawRotation::weight(0, ri, ro) == 1.0);
  CHECK(BlendedYawRotation::weight(ri, ri, ro) == 1.0);
  CHECK(BlendedYawRotation::weight(ro, ri, ro) == 0.0);
  CHECK(BlendedYawRotation::weight(1e3, ri, ro) == 0.0);
  Real previous = 1;
  for (int i = 1; i < 1000; ++i) {
    const Real w = BlendedYawRotation::weight(ri + (ro - ri) * i / 1000.0, ri, ro);
    CHECK(w <= previous);
    CHECK(w > 0);
    previous = w;
  }
  // Slopes at the ends vanish: one-sided differences are O(eps) there (the value is O(eps^2) off 1
  // or 0); 1e-4 relative to the ramp's mean slope 1 / (ro - ri) would catch a kink of that size.
  const Real eps = 1e-6;
  CHECK(std::abs(1 - BlendedYawRotation::weight(ri + eps, ri, ro)) / eps < 1e-4 / (ro - ri));
  CHECK(std::abs(BlendedYawRotation::weight(ro - eps, ri, ro)) / eps < 1e-4 / (ro - ri));
}

TEST_CASE("blended yaw rotation of the truck mesh: rigid vehicle, fixed walls, valid volumes", "[motion]") {
  const auto elements =
      GENERATE(mesh::TruckMeshElements::hexa, mesh::TruckMeshElements::tetra, mesh::TruckMeshElements::mixed);
  const mesh::TruckInDuct& t = truck(elements);
  const mesh::Mesh& m = t.mesh;
  const BlendedYawRotation blend(m);
  INFO(layout_name(elements) << ": r_vehicle " << blend.r_vehicle() << ", r_inner " << blend.r_inner()
                             << ", r_outer " << blend.r_outer());
  // The automatic rule of BlendedYawOptions on the default truck: farthest corner of the truck
  // (7.7 m behind the CG, 1.27 m to the side), the inlet 33.3 m ahead of the CG.
  CHECK(std::abs(blend.r_vehicle() - std::hypot(7.7, 1.27)) < 1e-12);
  CHECK(std::abs(blend.r_inner() - 1.1 * std::hypot(7.7, 1.27)) < 1e-12);
  CHECK(std::abs(blend.r_outer() - (blend.r_inner() + 0.95 * (33.3 - blend.r_inner()))) < 1e-9);

  const std::vector<Index> vehicle = patch_nodes(m, "vehicle");
  std::vector<Index> walls;  // inlet, outlet and side walls
  for (const char* name : {"inlet", "outlet", "side_windward", "side_leeward"})
    for (Index v : patch_nodes(m, name)) walls.push_back(v);
  std::vector<Index> planes = patch_nodes(m, "top");
  for (Index v : patch_nodes(m, "bottom")) planes.push_back(v);
  REQUIRE(vehicle.size() > 100);

  const MovedMeshQuality q0 = assess_moved_mesh(m);
  std::vector<Vec3> x;
  for (const Real deg : {0.0, 5.0, -5.0, 10.0, -10.0, 15.0, -15.0}) {
    const Real psi = deg * kDeg;
    INFO("yaw " << deg << " degrees");
    blend.positions(Attitude{psi}, x);
    REQUIRE(x.size() == m.points.size());

    // The vehicle turns exactly rigidly: each node where the exact rotation puts it, to round-off
    // (|x| <= 8 m, a rotation costs a few ulps: 1e-14 m; 1e-13 m leaves a factor ~10).
    Real rigid_error = 0;
    for (Index v : vehicle)
      rigid_error = vehaero::test::max_finite(rigid_error, (x[v] - rotated(m.points[v], psi)).norm());
    CHECK(rigid_error < 1e-13);
    // And so distances between vehicle nodes are preserved (to the same round-off).
    Real distance_error = 0;
    for (std::size_t i = 0; i < vehicle.size(); i += 7)
      for (std::size_t j = i + 1; j < vehicle.size(); j += 13)
        distance_error = vehaero::test::max_finite(
            distance_error, std::abs((x[vehicle[i]] - x[vehicle[j]]).norm() -
                                     (m.points[vehicle[i]] - m.points[vehicle[j]]).norm()));
    CHECK(distance_error < 1e-13);

    // Far-field walls: not moved at all (w = 0 there, the node is copied).
    Index moved_walls = 0;
    for (Index v : walls) moved_walls += x[v] == m.points[v] ? 0 : 1;
    CHECK(moved_walls == 0);
    // No node changes z (the rotation is about the vertical axis): top and bottom slide in plane.
    Index z_changed = 0, planes_z_changed = 0;
    for (Index i = 0; i < m.num_nodes(); ++i) z_changed += x[i].z() == m.points[i].z() ? 0 : 1;
    for (Index v : planes) planes_z_changed += x[v].z() == m.points[v].z() ? 0 : 1;
    CHECK(z_changed == 0);
    CHECK(planes_z_changed == 0);
    // Nodes really move where expected (otherwise the checks above would pass for no motion).
    if (deg != 0) CHECK((x[vehicle[0]] - m.points[vehicle[0]]).norm() > 0.5 * std::abs(psi));

    const MovedMeshQuality q = assess_moved_mesh(m, x);
    fmt::print(
        "blended  {:<5} yaw {:>5.1f}: min dual volume {:.6e} m^3 (0 deg: {:.6e}), min element volume {:.6e}, "
        "worst angle {:.2f} deg (0 deg: {:.2f})\n",
        layout_name(elements), deg, q.min_dual_volume, q0.min_dual_volume, q.min_element_volume,
        q.worst_angle_deg, q0.worst_angle_deg);
    CHECK(q.nonpositive_dual_volumes == 0);
    CHECK(q.nonpositive_element_volumes == 0);
    CHECK(q.min_dual_volume > 0);
    CHECK(q.min_element_volume > 0);
    // The rigid core holds the smallest cells, so the smallest dual volume is that of 0 degrees to
    // round-off (the ramp's cells are far larger); 1e-9 relative leaves room for summation order.
    CHECK(std::abs(q.min_dual_volume - q0.min_dual_volume) <= 1e-9 * q0.min_dual_volume);
    // The shear of the ramp, at most gamma = 1.5 |psi| / ln(r_outer / r_inner), bounds the growth
    // of the worst angle (a sheared element's angle grows by at most atan(gamma)); on cells that
    // span [r1, r2] of the ramp the difference quotient is taken at r2, up to r2 / r1 = 1.25 more
    // on this coarse mesh (measured: hexa at 15 degrees 16.8 against atan(gamma) = 16.6).
    const Real gamma = 1.5 * std::abs(psi) / std::log(blend.r_outer() / blend.r_inner());
    CHECK(q.worst_angle_deg <= q0.worst_angle_deg + 1.25 * std::atan(gamma) / kDeg);
    CHECK(std::isfinite(q.worst_angle_deg));
  }
}

TEST_CASE("blended yaw rotation velocity is the derivative of the positions", "[motion]") {
  const mesh::Mesh& m = truck(mesh::TruckMeshElements::hexa).mesh;
  const BlendedYawRotation blend(m);
  const Real psi = 7 * kDeg, rate = 0.3, dt = 1e-6;
  std::vector<Vec3> v, xp, xm;
  blend.velocities(Attitude{psi}, Attitude{rate}, v);
  blend.positions(Attitude{psi + rate * dt}, xp);
  blend.positions(Attitude{psi - rate * dt}, xm);
  Real err = 0, vmax = 0;
  for (Index i = 0; i < m.num_nodes(); ++i) {
    err = vehaero::test::max_finite(err, ((xp[i] - xm[i]) / (2 * dt) - v[i]).norm());
    vmax = vehaero::test::max_finite(vmax, v[i].norm());
  }
  // Central difference: truncation ~ r rate^3 dt^2 (1e-12), round-off ~ eps |x| / dt ~ 1e-8 m/s.
  CHECK(err < 1e-7);
  CHECK(vmax > 0.3 * 7.0);  // the truck's rear corner, 7.8 m from the axis, at 0.3 rad/s
}

TEST_CASE("key frames reproduce the deformation at the frames and stay within r (w h)^2 / 8 between them",
          "[motion]") {
  const auto elements =
      GENERATE(mesh::TruckMeshElements::hexa, mesh::TruckMeshElements::tetra, mesh::TruckMeshElements::mixed);
  const mesh::Mesh& m = truck(elements).mesh;
  const BlendedYawRotation blend(m);
  const KeyFrames frames(blend);
  INFO(layout_name(elements));
  REQUIRE(frames.yaws().size() == 13);  // -15 .. 15 degrees every 2.5
  CHECK(frames.yaws().front() == -15 * kDeg);
  CHECK(frames.yaws().back() == 15 * kDeg);
  CHECK(frames.memory_bytes() == 13 * sizeof(Vec3) * static_cast<std::size_t>(m.num_nodes()));

  // At every frame attitude: the sampled deformation, bit for bit.
  std::vector<Vec3> x, exact;
  for (Real yaw : frames.yaws()) {
    frames.positions(Attitude{yaw}, x);
    blend.positions(Attitude{yaw}, exact);
    Index different = 0;
    for (Index i = 0; i < m.num_nodes(); ++i) different += x[i] == exact[i] ? 0 : 1;
    CHECK(different == 0);
  }

  // Between frames: node i at radius r turns by w h per frame interval, and the chord is off the
  // arc by r (1 - cos(w h / 2)) <= r (w h)^2 / 8 at mid-interval, and by t (1 - t) r (w h)^2 / 2
  // (1 + O(h^2)) elsewhere; the factor (1 + h^2) covers the O(h^2), 1e-13 m the round-off.
  const std::vector<Index> vehicle = patch_nodes(m, "vehicle");
  const Real h = frames.yaws()[1] - frames.yaws()[0];
  // Per node, the largest radius r and angle factor w whose chord error can reach it: its own, and
  // for a pyramid apex (placed at its neighbours' centroid, mixed layout) those of its neighbours.
  std::vector<Real> w_max = blend.weights(), r_max(m.points.size());
  for (Index i = 0; i < m.num_nodes(); ++i) r_max[i] = horizontal_radius(m.points[i]);
  for (Index e = 0; e < m.num_elements(); ++e)
    if (m.element_type(e) == mesh::ElementType::pyramid5) {
      const Index apex = m.element(e)[4];
      for (Index v : m.element(e)) {
        w_max[apex] = vehaero::test::max_finite(w_max[apex], blend.weights()[v]);
        r_max[apex] = vehaero::test::max_finite(r_max[apex], horizontal_radius(m.points[v]));
      }
    }
  for (const Real deg : {-13.75, -6.0, 1.25, 3.3, 8.75, 14.9}) {
    const Real yaw = deg * kDeg;
    INFO("yaw " << deg << " degrees");
    const Real k = std::floor((yaw - frames.yaws()[0]) / h);
    const Real s = (yaw - frames.yaws()[0]) / h - k;  // fraction of the frame interval
    frames.positions(Attitude{yaw}, x);
    blend.positions(Attitude{yaw}, exact);
    Real worst_ratio = 0, vehicle_error = 0;
    for (Index i = 0; i < m.num_nodes(); ++i) {
      const Real delta = w_max[i] * h;
      const Real bound = s * (1 - s) * r_max[i] * delta * delta / 2 * (1 + h * h) + 1e-13;
      const Real error = (x[i] - exact[i]).norm();
      worst_ratio = vehaero::test::max_finite(worst_ratio, std::isnan(error) ? 1e300 : error / bound);
    }
    CHECK(worst_ratio <= 1.0);
    for (Index v : vehicle)
      vehicle_error = vehaero::test::max_finite(vehicle_error, (x[v] - exact[v]).norm());
    // The bound is attained at the vehicle's farthest node (to O(h^2)): the check is not loose.
    const Real vehicle_bound = s * (1 - s) * blend.r_vehicle() * h * h / 2;
    CHECK(vehicle_error <= vehicle_bound * (1 + h * h) + 1e-13);
    CHECK(vehicle_error >= vehicle_bound * (1 - h * h));
    // The header's number: at mid-interval at most 1.9 mm on the truck's surface.
    CHECK(vehicle_error <= 1.9e-3);
    // Between frames the vehicle is rigid to within twice the bound (both ends of a distance).
    Real distance_error = 0;
    for (std::size_t a = 0; a < vehicle.size(); a += 5)
      for (std::size_t b = a + 1; b < vehicle.size(); b += 11)
        distance_error = vehaero::test::max_finite(
            distance_error, std::abs((x[vehicle[a]] - x[vehicle[b]]).norm() -
                                     (m.points[vehicle[a]] - m.points[vehicle[b]]).norm()));
    CHECK(distance_error <= 2 * (vehicle_bound * (1 + h * h) + 1e-13));
    // The interpolated mesh is valid too.
    const MovedMeshQuality q = assess_moved_mesh(m, x);
    CHECK(q.nonpositive_dual_volumes == 0);
    CHECK(q.nonpositive_element_volumes == 0);
  }
}

TEST_CASE("key frames: the interpolation error at the vehicle for frame spacings", "[motion]") {
  // The measurement behind the default spacing (KeyFrameOptions): largest vehicle-node error at
  // mid-interval against r_vehicle h^2 / 8, and the memory of the frames.
  const mesh::Mesh& m = truck(mesh::TruckMeshElements::hexa).mesh;
  const BlendedYawRotation blend(m);
  const std::vector<Index> vehicle = patch_nodes(m, "vehicle");
  std::vector<Vec3> x, exact;
  for (const Real spacing_deg : {1.0, 2.5, 5.0, 7.5}) {
    KeyFrameOptions o;
    o.yaw_spacing = spacing_deg * kDeg;
    const KeyFrames frames(blend, o);
    const Real h = frames.yaws()[1] - frames.yaws()[0];
    const Real yaw = frames.yaws()[frames.yaws().size() / 2] + 0.5 * h;
    frames.positions(Attitude{yaw}, x);
    blend.positions(Attitude{yaw}, exact);
    Real error = 0;
    for (Index v : vehicle) error = vehaero::test::max_finite(error, (x[v] - exact[v]).norm());
    const Real bound = blend.r_vehicle() * h * h / 8;
    fmt::print(
        "key frames every {:.1f} deg: {} frames, {:.0f} B per node, vehicle error at mid-interval "
        "{:.3e} m, r h^2 / 8 = {:.3e} m\n",
        spacing_deg, frames.yaws().size(),
        static_cast<double>(frames.memory_bytes()) / static_cast<double>(m.num_nodes()), error, bound);
    // 1 - cos(h/2) against h^2/8: the same to a relative h^2/48.
    CHECK(std::abs(error - bound) <= bound * h * h / 24 + 1e-13);
  }
}

TEST_CASE("key frames of a subset of the nodes are the full frames at those nodes", "[motion]") {
  const mesh::Mesh& m = truck(mesh::TruckMeshElements::tetra).mesh;
  const BlendedYawRotation blend(m);
  const KeyFrames all(blend);
  std::vector<Index> mine;
  for (Index i = m.num_nodes() - 1; i >= 0; i -= 3) mine.push_back(i);
  const KeyFrames part(blend, mine);
  REQUIRE(part.num_nodes() == static_cast<Index>(mine.size()));
  std::vector<Vec3> xa, xp, va, vp;
  const Attitude yaw{4.2 * kDeg}, rate{0.1};
  all.positions(yaw, xa);
  part.positions(yaw, xp);
  all.velocities(yaw, rate, va);
  part.velocities(yaw, rate, vp);
  Index different = 0;
  for (std::size_t i = 0; i < mine.size(); ++i)
    different +=
        (xp[i] == xa[mine[i]] && vp[i] == va[mine[i]] && part.reference()[i] == m.points[mine[i]]) ? 0 : 1;
  CHECK(different == 0);
  CHECK_THROWS_WITH(KeyFrames(blend, std::vector<Index>{m.num_nodes()}), ContainsSubstring("is not one of"));
}

TEST_CASE("key-frame velocity is the slope of the interpolated positions", "[motion]") {
  const mesh::Mesh& m = truck(mesh::TruckMeshElements::mixed).mesh;
  const KeyFrames frames{BlendedYawRotation(m)};
  const Real yaw = 3.7 * kDeg, rate = -0.2, dt = 1e-4;
  std::vector<Vec3> v, xp, xm;
  frames.velocities(Attitude{yaw}, Attitude{rate}, v);
  frames.positions(Attitude{yaw + rate * dt}, xp);
  frames.positions(Attitude{yaw - rate * dt}, xm);
  Real err = 0, vmax = 0;
  for (Index i = 0; i < m.num_nodes(); ++i) {
    err = vehaero::test::max_finite(err, ((xp[i] - xm[i]) / (2 * dt) - v[i]).norm());
    vmax = vehaero::test::max_finite(vmax, v[i].norm());
  }
  // Linear within the interval: exact up to round-off eps |x| / dt ~ 1e-10 m/s.
  CHECK(err < 1e-9);
  CHECK(vmax > 0.2 * 7.0);
}

TEST_CASE("key frames refuse an attitude outside their range, naming attitude and range", "[motion]") {
  const mesh::Mesh& m = truck(mesh::TruckMeshElements::hexa).mesh;
  const KeyFrames frames{BlendedYawRotation(m)};
  std::vector<Vec3> x;
  CHECK(error_of([&] { frames.positions(Attitude{80 * kDeg}, x); }) ==
        "yaw 80° is outside the key frames' range [-15°, 15°]");
  CHECK(error_of([&] { frames.velocities(Attitude{-15.5 * kDeg}, Attitude{1}, x); }) ==
        "yaw -15.5° is outside the key frames' range [-15°, 15°]");
  CHECK(error_of([&] { frames.positions(Attitude{std::nan("")}, x); }) ==
        "yaw nan° is outside the key frames' range [-15°, 15°]");
  // The ends themselves are inside.
  CHECK_NOTHROW(frames.positions(Attitude{15 * kDeg}, x));
  CHECK_NOTHROW(frames.positions(Attitude{-15 * kDeg}, x));

  KeyFrameOptions narrow;
  narrow.yaw_min = -2 * kDeg;
  narrow.yaw_max = 6 * kDeg;
  narrow.yaw_spacing = 3 * kDeg;  // not a divisor of the range: 3 intervals of 8/3 degrees
  const std::vector<Real> yaws = key_frame_yaws(narrow);
  REQUIRE(yaws.size() == 4);
  CHECK(yaws.back() == 6 * kDeg);
  CHECK(error_of([&] { check_in_range(narrow, Attitude{10 * kDeg}); }) ==
        "yaw 10° is outside the key frames' range [-2°, 6°]");
  narrow.yaw_spacing = 0;
  CHECK_THROWS_WITH(key_frame_yaws(narrow), ContainsSubstring("not positive"));
}

TEST_CASE("blended yaw rotation refuses a ramp that does not fit", "[motion]") {
  const mesh::Mesh& m = truck(mesh::TruckMeshElements::hexa).mesh;
  BlendedYawOptions o;
  o.r_outer = 40;  // beyond the inlet, 33.3 m ahead of the CG
  CHECK_THAT(error_of([&] { BlendedYawRotation(m, o); }),
             ContainsSubstring("would reach the outer boundary") && ContainsSubstring("'inlet'") &&
                 ContainsSubstring("r_outer 40 m"));
  o = {};
  o.r_inner = 5;  // inside the truck's rear corners
  CHECK_THAT(error_of([&] { BlendedYawRotation(m, o); }),
             ContainsSubstring("r_inner 5 m does not enclose patch 'vehicle'"));
  o = {};
  o.r_inner = 20;
  o.r_outer = 15;
  CHECK_THAT(error_of([&] { BlendedYawRotation(m, o); }), ContainsSubstring("must exceed r_inner"));
  o = {};
  o.vehicle_patch = "truck";
  CHECK_THAT(error_of([&] { BlendedYawRotation(m, o); }), ContainsSubstring("no patch 'truck'"));
  // A valid override is taken as given.
  o = {};
  o.r_inner = 10;
  o.r_outer = 30;
  const BlendedYawRotation b(m, o);
  CHECK(b.r_inner() == 10);
  CHECK(b.r_outer() == 30);
}

TEST_CASE("quality of a moved mesh: non-orthogonality and non-positive volumes", "[motion]") {
  mesh::BoxSpec spec;
  spec.cells = {3, 3, 3};
  mesh::Mesh box = mesh::make_box(spec);
  const MovedMeshQuality q = assess_moved_mesh(box);
  // Uniform hexahedra: dual faces are square and normal to their edges, dual volumes (1/3)^3 / 8 at
  // the corners.
  CHECK(q.worst_angle_deg < 1e-10);
  CHECK(std::abs(q.min_dual_volume - 1.0 / 216) < 1e-15);
  CHECK(std::abs(q.min_element_volume - 1.0 / 27) < 1e-15);
  CHECK(q.nonpositive_dual_volumes == 0);
  CHECK(q.nonpositive_element_volumes == 0);
  // Shear the box by 30 degrees in x along z: every edge along z tilts by 30 degrees against its
  // dual face's normal... the faces are not exactly sheared, so check only that the angle grows.
  std::vector<Vec3> sheared = box.points;
  for (Vec3& x : sheared) x.x() += std::tan(30 * kDeg) * x.z();
  const MovedMeshQuality qs = assess_moved_mesh(box, sheared);
  CHECK(qs.worst_angle_deg > 10);
  CHECK(qs.nonpositive_element_volumes == 0);
  // Throw an interior node through its neighbours: elements invert and are counted.
  std::vector<Vec3> tangled = box.points;
  const Index interior = 1 + 4 * (1 + 4 * 1);  // lattice node (1, 1, 1)
  tangled[interior] = Vec3(0.9, 0.9, 0.9);
  const MovedMeshQuality qt = assess_moved_mesh(box, tangled);
  CHECK(qt.nonpositive_element_volumes > 0);
  CHECK(qt.min_element_volume < 0);
  CHECK(qt.worst_angle_deg > 90);
  // NaN coordinates are counted as non-positive, not skipped.
  std::vector<Vec3> nan_points = box.points;
  nan_points[interior].x() = std::nan("");
  const MovedMeshQuality qn = assess_moved_mesh(box, nan_points);
  CHECK(qn.nonpositive_element_volumes > 0);
  CHECK(qn.nonpositive_dual_volumes > 0);
  CHECK(std::isnan(qn.worst_angle_deg));
  CHECK_THROWS_WITH(assess_moved_mesh(box, std::vector<Vec3>(3)), ContainsSubstring("3 points"));
}

TEST_CASE("[motion] case-file table", "[motion]") {
  const CaseFile cf = CaseFile::from_string(
      "[motion]\nyaw_min = -5.0\nyaw_max = 10.0\nyaw_spacing = 1.0\n"
      "r_inner = 9.0\nr_outer = 25.0\n",
      "m.toml");
  const MotionOptions o = read_motion_options(cf.root().table("motion"));
  cf.check_no_unknown_keys();
  CHECK(std::abs(o.key_frames.yaw_min + 5 * kDeg) < 1e-15);
  CHECK(std::abs(o.key_frames.yaw_max - 10 * kDeg) < 1e-15);
  CHECK(std::abs(o.key_frames.yaw_spacing - 1 * kDeg) < 1e-15);
  CHECK(o.blend.r_inner == 9.0);
  CHECK(o.blend.r_outer == 25.0);

  const CaseFile bad = CaseFile::from_string("[motion]\nyaw_min = 5.0\nyaw_max = 1.0\n", "b.toml");
  CHECK_THAT(error_of([&] { read_motion_options(bad.root().table("motion")); }),
             ContainsSubstring("b.toml:3") && ContainsSubstring("yaw_max"));
  const CaseFile unknown = CaseFile::from_string("[motion]\nyaw_spasing = 5.0\n", "u.toml");
  read_motion_options(unknown.root().table("motion"));
  CHECK_THAT(error_of([&] { unknown.check_no_unknown_keys(); }), ContainsSubstring("yaw_spasing"));
}
