// The polyMesh writer: the files read back (with a reader of the format written here, independent
// of the writer's data structures) satisfy what OpenFOAM's checkMesh checks on the topology:
// owner < neighbour in upper-triangular order, internal faces first, contiguous patch ranges, every
// face normal pointing out of its owner, every cell closed, and the cell volumes of the divergence
// theorem equal to the elements' volumes.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "error_norms.hpp"
#include "test_support.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/io/openfoam.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"

using namespace vehaero;
namespace fs = std::filesystem;
using Catch::Matchers::ContainsSubstring;

namespace {

// The text of an OpenFOAM file after its FoamFile header, with the header's class.
struct FoamText {
  std::string cls;
  std::string body;
};

FoamText read_foam(const fs::path& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  REQUIRE(text.rfind("FoamFile\n{", 0) == 0);
  const auto end = text.find("}\n");
  REQUIRE(end != std::string::npos);
  FoamText out;
  const std::string header = text.substr(0, end);
  const auto c = header.find("class");
  REQUIRE(c != std::string::npos);
  std::istringstream h(header.substr(c + 5));
  h >> out.cls;
  if (!out.cls.empty() && out.cls.back() == ';') out.cls.pop_back();
  out.body = text.substr(end + 2);
  return out;
}

// Every number of a list body, with the brackets as separators: "3\n(\n4(0 1 2 3)\n)" -> 3 4 0 1 2 3.
std::vector<double> numbers_of(const std::string& body) {
  std::string s = body;
  for (char& ch : s)
    if (ch == '(' || ch == ')') ch = ' ';
  std::istringstream in(s);
  std::vector<double> v;
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

struct PolyMesh {
  std::vector<Vec3> points;
  std::vector<std::vector<Index>> faces;
  std::vector<Index> owner, neighbour;
  struct Patch {
    std::string name, type;
    Index n_faces, start_face;
  };
  std::vector<Patch> patches;
};

PolyMesh read_polymesh(const fs::path& case_dir) {
  const auto dir = case_dir / "constant" / "polyMesh";
  PolyMesh m;
  {
    const auto f = read_foam(dir / "points");
    CHECK(f.cls == "vectorField");
    const auto v = numbers_of(f.body);
    REQUIRE(v.size() == 1 + 3 * static_cast<std::size_t>(v[0]));
    for (std::size_t i = 1; i < v.size(); i += 3) m.points.emplace_back(v[i], v[i + 1], v[i + 2]);
  }
  {
    const auto f = read_foam(dir / "faces");
    CHECK(f.cls == "faceList");
    const auto v = numbers_of(f.body);
    std::size_t i = 1;
    while (i < v.size()) {
      const auto n = static_cast<std::size_t>(v[i]);
      std::vector<Index> face;
      for (std::size_t k = 0; k < n; ++k) face.push_back(static_cast<Index>(v[i + 1 + k]));
      m.faces.push_back(face);
      i += 1 + n;
    }
    REQUIRE(m.faces.size() == static_cast<std::size_t>(v[0]));
  }
  for (auto [name, list] : {std::pair{"owner", &m.owner}, std::pair{"neighbour", &m.neighbour}}) {
    const auto f = read_foam(dir / name);
    CHECK(f.cls == "labelList");
    const auto v = numbers_of(f.body);
    REQUIRE(v.size() == 1 + static_cast<std::size_t>(v[0]));
    for (std::size_t i = 1; i < v.size(); ++i) list->push_back(static_cast<Index>(v[i]));
  }
  {
    const auto f = read_foam(dir / "boundary");
    CHECK(f.cls == "polyBoundaryMesh");
    std::istringstream in(f.body);
    std::string tok;
    std::size_t count;
    in >> count >> tok;  // "("
    for (std::size_t p = 0; p < count; ++p) {
      PolyMesh::Patch patch;
      in >> patch.name >> tok;  // "{"
      for (int k = 0; k < 3; ++k) {
        std::string key, value;
        in >> key >> value;
        value.pop_back();  // ';'
        if (key == "type") patch.type = value;
        if (key == "nFaces") patch.n_faces = std::stol(value);
        if (key == "startFace") patch.start_face = std::stol(value);
      }
      in >> tok;  // "}"
      m.patches.push_back(patch);
    }
  }
  return m;
}

Vec3 area_vector(const PolyMesh& m, const std::vector<Index>& f) {
  Vec3 s = Vec3::Zero();  // the fan from the first node: exact for planar faces
  for (std::size_t k = 1; k + 1 < f.size(); ++k)
    s += 0.5 * (m.points[f[k]] - m.points[f[0]]).cross(m.points[f[k + 1]] - m.points[f[0]]);
  return s;
}

Vec3 centre(const PolyMesh& m, const std::vector<Index>& f) {
  Vec3 c = Vec3::Zero();
  for (const Index n : f) c += m.points[static_cast<std::size_t>(n)];
  return c / static_cast<Real>(f.size());
}

std::vector<Index> sorted(std::vector<Index> v) {
  std::sort(v.begin(), v.end());
  return v;
}

// Checks the written files against `mesh`; returns the largest closure error |sum S| / sum |S|.
Real check_polymesh(const mesh::Mesh& mesh, const fs::path& dir) {
  const PolyMesh p = read_polymesh(dir);
  const auto num_faces = static_cast<Index>(p.faces.size());
  const auto num_internal = static_cast<Index>(p.neighbour.size());
  REQUIRE(p.points.size() == mesh.points.size());
  for (std::size_t i = 0; i < p.points.size(); ++i) REQUIRE(p.points[i] == mesh.points[i]);  // max_digits10
  REQUIRE(p.owner.size() == p.faces.size());

  // Internal faces: owner < neighbour, upper-triangular order.
  for (Index f = 0; f < num_internal; ++f) {
    REQUIRE(p.owner[f] < p.neighbour[f]);
    if (f > 0) REQUIRE(std::pair(p.owner[f - 1], p.neighbour[f - 1]) < std::pair(p.owner[f], p.neighbour[f]));
  }
  // Patches: in the mesh's order, contiguous, covering the boundary faces exactly.
  REQUIRE(p.patches.size() == mesh.patch_names.size());
  Index next = num_internal;
  for (std::size_t k = 0; k < p.patches.size(); ++k) {
    CHECK(p.patches[k].name == mesh.patch_names[k]);
    CHECK(p.patches[k].start_face == next);
    next += p.patches[k].n_faces;
    // The same faces as the mesh's patch.
    std::multiset<std::vector<Index>> want, have;
    for (Index f = 0; f < mesh.num_boundary_faces(); ++f)
      if (mesh.face_patch[static_cast<std::size_t>(f)] == static_cast<int>(k)) {
        const auto nodes = mesh.boundary_face(f);
        want.insert(sorted({nodes.begin(), nodes.end()}));
      }
    for (Index f = p.patches[k].start_face; f < p.patches[k].start_face + p.patches[k].n_faces; ++f)
      have.insert(sorted(p.faces[static_cast<std::size_t>(f)]));
    CHECK(want == have);
  }
  REQUIRE(next == num_faces);

  // Cells: closed, outward from the owner, volumes of the divergence theorem = element volumes.
  const auto num_cells = static_cast<std::size_t>(mesh.num_elements());
  std::vector<Vec3> closure(num_cells, Vec3::Zero()), centroid(num_cells, Vec3::Zero());
  std::vector<Real> area_sum(num_cells, 0), volume(num_cells, 0);
  std::vector<int> face_count(num_cells, 0);
  for (std::size_t e = 0; e < num_cells; ++e) {
    for (const Index n : mesh.element(static_cast<Index>(e)))
      centroid[e] += mesh.points[static_cast<std::size_t>(n)];
    centroid[e] /= mesh.element(static_cast<Index>(e)).size;
  }
  Real worst_orientation = 1;  // min over faces of S . (outward direction) / (|S| |d|)
  for (Index f = 0; f < num_faces; ++f) {
    const auto& face = p.faces[static_cast<std::size_t>(f)];
    const Vec3 s = area_vector(p, face), x = centre(p, face);
    const auto o = static_cast<std::size_t>(p.owner[static_cast<std::size_t>(f)]);
    closure[o] += s;
    area_sum[o] += s.norm();
    volume[o] += x.dot(s) / 3;
    ++face_count[o];
    const Vec3 out = f < num_internal ? Vec3(centroid[static_cast<std::size_t>(p.neighbour[f])] - centroid[o])
                                      : Vec3(x - centroid[o]);
    worst_orientation = std::min(worst_orientation, s.dot(out) / (s.norm() * out.norm()));
    if (f < num_internal) {
      const auto n = static_cast<std::size_t>(p.neighbour[f]);
      closure[n] -= s;
      area_sum[n] += s.norm();
      volume[n] -= x.dot(s) / 3;
      ++face_count[n];
    }
  }
  CHECK(worst_orientation > 0);
  Real closure_error = 0, volume_error = 0;
  for (std::size_t e = 0; e < num_cells; ++e) {
    REQUIRE(face_count[e] == mesh::topology(mesh.element_type(static_cast<Index>(e))).num_faces);
    closure_error = test::max_finite(closure_error, closure[e].norm() / area_sum[e]);
    const Real v = mesh::element_volume(mesh, static_cast<Index>(e));
    volume_error = test::max_finite(volume_error, std::abs(volume[e] - v) / v);
  }
  CAPTURE(closure_error, volume_error);
  // Planar faces here, so the fan area and the face-centre volume formula are exact: round-off of
  // sums of a few products (measured up to 5.4e-15 relative, on the truck's small cells far from
  // the origin), bound 10x that.
  CHECK(volume_error < 5e-14);
  return closure_error;
}

}  // namespace

TEST_CASE("polyMesh of boxes of every element type reads back as OpenFOAM requires", "[io][openfoam]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra, mesh::BoxElements::prism,
                                 mesh::BoxElements::pyramid, mesh::BoxElements::mixed);
  CAPTURE(static_cast<int>(elements));
  mesh::BoxSpec spec;
  spec.cells = {4, 3, 2};
  spec.lengths = Vec3(2.0, 1.5, 1.0);
  spec.grading = {1.3, 1.0, 0.8};
  spec.elements = elements;
  const auto m = mesh::make_box(spec);
  const auto dir = test::scratch_dir("openfoam_box");
  io::OpenFoamOptions options;
  options.patch_types["ymin"] = "wall";
  io::write_openfoam_polymesh(m, dir, options);
  // Closure to round-off: measured up to 1.0e-16 of the cell's summed face areas, bound 10x.
  CHECK(check_polymesh(m, dir) < 1e-15);
  const auto b = read_polymesh(dir).patches;
  CHECK(std::find_if(b.begin(), b.end(), [](const auto& p) { return p.name == "ymin"; })->type == "wall");
  CHECK(std::find_if(b.begin(), b.end(), [](const auto& p) { return p.name == "xmax"; })->type == "patch");
  // No temporary file is left beside the five files.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir / "constant" / "polyMesh")) {
    CHECK(entry.path().extension() != ".partial");
    ++files;
  }
  CHECK(files == 5);
}

TEST_CASE("polyMesh of the truck in its duct (hexa and mixed)", "[io][openfoam]") {
  const auto kind = GENERATE(mesh::TruckMeshElements::hexa, mesh::TruckMeshElements::mixed);
  mesh::TruckInDuctOptions o;
  o.spacing.size = 0.3;
  o.elements = kind;
  const auto t = mesh::make_truck_in_duct(o);
  const auto dir = test::scratch_dir("openfoam_truck");
  io::write_openfoam_polymesh(t.mesh, dir);
  CHECK(check_polymesh(t.mesh, dir) < 1e-15);  // as for the boxes
}

TEST_CASE("polyMesh: an open mesh is refused before any file is written", "[io][openfoam][errors]") {
  mesh::BoxSpec spec;
  spec.cells = {2, 2, 2};
  auto m = mesh::make_box(spec);
  const auto dir = test::scratch_dir("openfoam_open");
  io::write_openfoam_polymesh(m, dir);
  const auto points = dir / "constant" / "polyMesh" / "points";
  const auto before = fs::last_write_time(points);
  std::ifstream in(points);
  std::stringstream old;
  old << in.rdbuf();

  auto open = m;  // drop the last boundary face: one element face has no neighbour and no patch
  open.face_offsets.pop_back();
  open.face_nodes.resize(static_cast<std::size_t>(open.face_offsets.back()));
  open.face_patch.pop_back();
  CHECK_THROWS_WITH(
      io::write_openfoam_polymesh(open, dir),
      ContainsSubstring("has no neighbour and lies on no patch") && ContainsSubstring("element"));
  auto extra = m;  // a patch face that is no element's face
  extra.add_boundary_face(0, {0, 1, 13});
  CHECK_THROWS_WITH(io::write_openfoam_polymesh(extra, dir),
                    ContainsSubstring("is no element's face") && ContainsSubstring("patch 'xmin'"));
  io::OpenFoamOptions bad;
  bad.patch_types["inlett"] = "patch";
  CHECK_THROWS_WITH(io::write_openfoam_polymesh(m, dir, bad), ContainsSubstring("unknown patch 'inlett'"));
  // The earlier files are untouched.
  CHECK(fs::last_write_time(points) == before);
  std::ifstream again(points);
  std::stringstream now;
  now << again.rdbuf();
  CHECK(now.str() == old.str());
}
