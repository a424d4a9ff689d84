// The distributed mesh path: a CGNS zone read in parts (io::read_cgns_mesh_part), partitioned in
// parallel and migrated (mesh::distribute_parts), against the whole-file read and distribute().
// Runs on 1 and 2 ranks under CTest.
//
// Bounds: the parts must reproduce the whole-file read exactly (same integers, same doubles: the
// coordinates are the same file values). distribute_parts() with the partition it chose must give
// the DistributedMesh that distribute() gives with that partition, array for array; so the
// geometry is compared exactly too (same local mesh, same arithmetic). Against the serial dual of
// the global mesh, the owned nodes' volumes, edge area vectors and boundary area vectors differ
// only by the order of the element sums: 1e-12 relative to the largest magnitude, a few hundred
// rounding errors of the terms (a missing element contribution is of order 0.1). The mesh gathered
// back to rank 0 (io::gather_mesh) is the whole-file mesh exactly.
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cgnslib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "error_message.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/io/cgns.hpp"
#include "vehaero/io/gather.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/halo_exchange.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"

using namespace vehaero;
using namespace vehaero::mesh;
using Catch::Matchers::ContainsSubstring;
using vehaero::test::error_of;
namespace fs = std::filesystem;

namespace {

#define CG(call) REQUIRE((call) == CG_OK)

constexpr double kGeometryTol = 1e-12;

/// A directory shared by the ranks of this run, made fresh by the root.
fs::path shared_dir(const std::string& name, const Communicator& comm) {
  const fs::path dir =
      fs::temp_directory_path() / ("vehaero_test_" + name + "_np" + std::to_string(comm.size()));
  if (comm.is_root()) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  comm.barrier();
  return dir;
}

Mesh box_mesh(BoxElements elements, std::array<Index, 3> cells = {7, 5, 4}) {
  BoxSpec spec;
  spec.cells = cells;
  spec.lengths = Vec3(2.0, 1.0, 0.75);
  spec.grading = {1.4, 1.0, 0.8};
  spec.elements = elements;
  Mesh m = make_box(spec);
  perturb_interior_nodes(m, 0.2, 4242);
  return m;
}

/// A file "not written by us": the elements in two MIXED sections, the boundary faces in one
/// MIXED face section and one QUAD_4 section, BCs by PointRange at FaceCenter, by ElementList in a
/// family, by Vertex PointList, and faces no BC claims (they take their section's name).
void write_foreign(const fs::path& path, const Mesh& m) {
  cg_set_file_type(CG_FILE_HDF5);
  int fn = -1;
  CG(cg_open(path.c_str(), CG_MODE_WRITE, &fn));
  int base = 0, zone = 0, c = 0, s = 0, bc = 0, fam = 0;
  CG(cg_base_write(fn, "B", 3, 3, &base));
  cgsize_t size[3] = {m.num_nodes(), m.num_elements(), 0};
  CG(cg_zone_write(fn, base, "Z", size, CGNS_ENUMV(Unstructured), &zone));
  std::vector<double> x(m.points.size());
  const char* names[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
  for (int d = 0; d < 3; ++d) {
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = m.points[i][d];
    CG(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), names[d], x.data(), &c));
  }
  const auto cgns_type = [](ElementType t) {
    switch (t) {
      case ElementType::tetra4:
        return CGNS_ENUMV(TETRA_4);
      case ElementType::pyramid5:
        return CGNS_ENUMV(PYRA_5);
      case ElementType::prism6:
        return CGNS_ENUMV(PENTA_6);
      default:
        return CGNS_ENUMV(HEXA_8);
    }
  };
  const Index half = m.num_elements() / 2;
  cgsize_t next = 1;
  for (auto [lo, hi, name] : {std::tuple<Index, Index, const char*>{0, half, "CellsA"},
                              std::tuple<Index, Index, const char*>{half, m.num_elements(), "CellsB"}}) {
    std::vector<cgsize_t> conn, offsets{0};
    for (Index e = lo; e < hi; ++e) {
      conn.push_back(cgns_type(m.element_type(e)));
      for (Index v : m.element(e)) conn.push_back(v + 1);
      offsets.push_back(static_cast<cgsize_t>(conn.size()));
    }
    CG(cg_poly_section_write(fn, base, zone, name, CGNS_ENUMV(MIXED), next, next + (hi - lo) - 1, 0,
                             conn.data(), offsets.data(), &s));
    next += hi - lo;
  }
  // Faces: the first 60 % in a MIXED section, the quads of the rest in a QUAD_4 section, the
  // triangles of the rest in a second MIXED section.
  const Index nf = m.num_boundary_faces(), cut = nf * 3 / 5;
  std::vector<cgsize_t> conn, offsets{0}, quads, tail, tail_offsets{0};
  for (Index f = 0; f < cut; ++f) {
    conn.push_back(m.boundary_face(f).size == 3 ? CGNS_ENUMV(TRI_3) : CGNS_ENUMV(QUAD_4));
    for (Index v : m.boundary_face(f)) conn.push_back(v + 1);
    offsets.push_back(static_cast<cgsize_t>(conn.size()));
  }
  const cgsize_t faces_a = next;
  CG(cg_poly_section_write(fn, base, zone, "FacesA", CGNS_ENUMV(MIXED), next, next + cut - 1, 0, conn.data(),
                           offsets.data(), &s));
  next += cut;
  Index nquads = 0, ntails = 0;
  for (Index f = cut; f < nf; ++f) {
    if (m.boundary_face(f).size == 4) {
      for (Index v : m.boundary_face(f)) quads.push_back(v + 1);
      ++nquads;
    } else {
      tail.push_back(CGNS_ENUMV(TRI_3));
      for (Index v : m.boundary_face(f)) tail.push_back(v + 1);
      tail_offsets.push_back(static_cast<cgsize_t>(tail.size()));
      ++ntails;
    }
  }
  if (nquads > 0) {
    CG(cg_section_write(fn, base, zone, "Quads", CGNS_ENUMV(QUAD_4), next, next + nquads - 1, 0, quads.data(),
                        &s));
    next += nquads;
  }
  if (ntails > 0) {
    CG(cg_poly_section_write(fn, base, zone, "Tris", CGNS_ENUMV(MIXED), next, next + ntails - 1, 0,
                             tail.data(), tail_offsets.data(), &s));
    next += ntails;
  }
  // "low": a PointRange over the first third of FacesA; "walls_a": every 7th face element from
  // just before its end (two claimed by both: the first BC keeps them) by
  // ElementList in family "Walls"; "xmax": the nodes at the largest x (a Vertex BC).
  cgsize_t range[2] = {faces_a, faces_a + cut / 3};
  CG(cg_boco_write(fn, base, zone, "low", CGNS_ENUMV(BCInflow), CGNS_ENUMV(PointRange), 2, range, &bc));
  CG(cg_boco_gridlocation_write(fn, base, zone, bc, CGNS_ENUMV(FaceCenter)));
  std::vector<cgsize_t> every7;
  for (cgsize_t id = faces_a + cut / 3 - 14; id < next; id += 7) every7.push_back(id);  // 2 overlap "low"
  CG(cg_boco_write(fn, base, zone, "walls_a", CGNS_ENUMV(BCWall), CGNS_ENUMV(ElementList),
                   static_cast<cgsize_t>(every7.size()), every7.data(), &bc));
  CG(cg_goto(fn, base, "Zone_t", zone, "ZoneBC_t", 1, "BC_t", bc, "end"));
  CG(cg_famname_write("Walls"));
  CG(cg_family_write(fn, base, "Walls", &fam));
  double xmax = -1e300;
  for (const Vec3& p : m.points) xmax = std::max(xmax, p.x());
  std::vector<cgsize_t> at_xmax;
  for (Index i = 0; i < m.num_nodes(); ++i)
    if (m.points[i].x() == xmax) at_xmax.push_back(i + 1);
  CG(cg_boco_write(fn, base, zone, "xmax", CGNS_ENUMV(BCOutflow), CGNS_ENUMV(PointList),
                   static_cast<cgsize_t>(at_xmax.size()), at_xmax.data(), &bc));
  CG(cg_close(fn));
}

/// A zone of one HEXA_8 section and no boundary faces; with `bad_last`, the last element's last
/// node number is past the zone's nodes.
void write_hexes_only(const std::string& path, const Mesh& h, bool bad_last) {
  cg_set_file_type(CG_FILE_HDF5);
  int fn = -1, base = 0, zone = 0, c = 0, s = 0;
  CG(cg_open(path.c_str(), CG_MODE_WRITE, &fn));
  CG(cg_base_write(fn, "B", 3, 3, &base));
  cgsize_t size[3] = {h.num_nodes(), h.num_elements(), 0};
  CG(cg_zone_write(fn, base, "Z", size, CGNS_ENUMV(Unstructured), &zone));
  std::vector<double> x(h.points.size());
  const char* names[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
  for (int d = 0; d < 3; ++d) {
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = h.points[i][d];
    CG(cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), names[d], x.data(), &c));
  }
  std::vector<cgsize_t> conn;
  for (Index v : h.element_nodes) conn.push_back(v + 1);
  if (bad_last) conn.back() = h.num_nodes() + 5;
  CG(cg_section_write(fn, base, zone, "Hexes", CGNS_ENUMV(HEXA_8), 1, h.num_elements(), 0, conn.data(), &s));
  CG(cg_close(fn));
}

/// Every global entity counted once over the ranks: counts[k] must be 1 for all k.
bool each_once(const std::vector<GlobalIndex>& ids, GlobalIndex total, const Communicator& comm) {
  std::vector<double> count(static_cast<std::size_t>(total), 0.0);
  bool out_of_range = false;
  for (GlobalIndex id : ids) {
    if (id < 0 || id >= total)
      out_of_range = true;
    else
      count[static_cast<std::size_t>(id)] += 1;
  }
  if (comm.any(out_of_range)) return false;
  comm.sum_in_place(count);
  return std::all_of(count.begin(), count.end(), [](double c) { return c == 1.0; });
}

/// The part read from `path` against the whole-file read `whole`, entity by entity.
void check_part_equals_whole(const MeshPart& p, const Mesh& whole, const Communicator& comm) {
  const int rank = comm.rank(), size = comm.size();
  CHECK(p.patch_names == whole.patch_names);
  REQUIRE(p.num_global_nodes == whole.num_nodes());
  REQUIRE(p.num_global_elements == whole.num_elements());
  REQUIRE(p.num_global_faces == whole.num_boundary_faces());
  CHECK(p.node_begin == node_block_begin(whole.num_nodes(), rank, size));
  REQUIRE(p.node_begin + static_cast<GlobalIndex>(p.points.size()) ==
          node_block_begin(whole.num_nodes(), rank + 1, size));
  bool same_points = true;
  for (std::size_t i = 0; i < p.points.size(); ++i)
    same_points = same_points && p.points[i] == whole.points[static_cast<std::size_t>(p.node_begin) + i];
  CHECK(same_points);
  bool same_elements = true;
  for (Index e = 0; e < p.num_elements(); ++e) {
    const GlobalIndex g = p.element_global[e];
    if (g < 0 || g >= whole.num_elements()) {
      same_elements = false;
      continue;
    }
    const NodeList w = whole.element(static_cast<Index>(g));
    same_elements = same_elements && p.element_types[e] == whole.element_type(static_cast<Index>(g)) &&
                    p.element_offsets[e + 1] - p.element_offsets[e] == w.size &&
                    std::equal(w.begin(), w.end(), p.element_nodes.begin() + p.element_offsets[e]);
  }
  CHECK(same_elements);
  bool same_faces = true;
  for (Index f = 0; f < p.num_faces(); ++f) {
    const GlobalIndex g = p.face_global[f];
    if (g < 0 || g >= whole.num_boundary_faces()) {
      same_faces = false;
      continue;
    }
    const NodeList w = whole.boundary_face(static_cast<Index>(g));
    same_faces = same_faces && p.face_patch[f] == whole.face_patch[static_cast<std::size_t>(g)] &&
                 p.face_offsets[f + 1] - p.face_offsets[f] == w.size &&
                 std::equal(w.begin(), w.end(), p.face_nodes.begin() + p.face_offsets[f]);
  }
  CHECK(same_faces);
  CHECK(each_once(p.element_global, whole.num_elements(), comm));
  CHECK(each_once(p.face_global, whole.num_boundary_faces(), comm));
}

double max_abs(const std::vector<Real>& v) {
  double m = 0;
  for (Real x : v) m = std::max(m, std::abs(x));
  return m;
}

/// The DistributedMesh of the new path against (a) distribute() of the same global mesh with the
/// partition the new path chose, array for array, and (b) the serial dual geometry at owned nodes.
void check_against_old_path(const DistributedMesh& dn, const Mesh& whole, const Communicator& comm) {
  const Index N = whole.num_nodes();
  REQUIRE(dn.num_global_nodes == N);
  // The new path's partition as a global array (each node owned exactly once).
  std::vector<double> owner(static_cast<std::size_t>(N), 0.0), owned_count(static_cast<std::size_t>(N), 0.0);
  for (Index l = 0; l < dn.num_owned; ++l) {
    owner[static_cast<std::size_t>(dn.local_to_global[l])] += comm.rank();
    owned_count[static_cast<std::size_t>(dn.local_to_global[l])] += 1;
  }
  comm.sum_in_place(owner);
  comm.sum_in_place(owned_count);
  REQUIRE(std::all_of(owned_count.begin(), owned_count.end(), [](double c) { return c == 1.0; }));
  std::vector<int> part(owner.begin(), owner.end());
  const DistributedMesh d0 = distribute(whole, part, comm);

  // (a) The same layout and content.
  CHECK(dn.num_owned == d0.num_owned);
  CHECK(dn.num_edge_ghosts == d0.num_edge_ghosts);
  CHECK(dn.local_to_global == d0.local_to_global);
  CHECK(dn.owner_rank == d0.owner_rank);
  CHECK(dn.owner_index == d0.owner_index);
  CHECK(dn.element_global == d0.element_global);
  CHECK(dn.face_global == d0.face_global);
  CHECK(dn.mesh.points == d0.mesh.points);
  CHECK(dn.mesh.element_types == d0.mesh.element_types);
  CHECK(dn.mesh.element_nodes == d0.mesh.element_nodes);
  CHECK(dn.mesh.face_nodes == d0.mesh.face_nodes);
  CHECK(dn.mesh.face_patch == d0.mesh.face_patch);
  CHECK(dn.mesh.patch_names == d0.mesh.patch_names);
  CHECK(dn.geometry.edges == d0.geometry.edges);
  CHECK(dn.geometry.volume == d0.geometry.volume);
  CHECK(dn.geometry.edge_area == d0.geometry.edge_area);
  REQUIRE(dn.geometry.patches.size() == d0.geometry.patches.size());
  for (std::size_t p = 0; p < dn.geometry.patches.size(); ++p) {
    CHECK(dn.geometry.patches[p].nodes == d0.geometry.patches[p].nodes);
    CHECK(dn.geometry.patches[p].area == d0.geometry.patches[p].area);
  }

  // (b) The owned nodes' geometry against the serial dual of the global mesh.
  const DualGeometry ref = build_dual_geometry(whole);
  const double v_scale = max_abs(ref.volume);
  double a_scale = 0;
  for (const Vec3& a : ref.edge_area) a_scale = std::max(a_scale, a.norm());
  double dv = 0, da = 0, db = 0;
  for (Index l = 0; l < dn.num_nodes(); ++l)  // ghosts too: their volumes are their owners'
    dv = std::max(dv, std::abs(dn.geometry.volume[l] - ref.volume[dn.local_to_global[l]]));
  std::map<std::pair<GlobalIndex, GlobalIndex>, Vec3> ref_edges;
  for (Index e = 0; e < ref.num_edges(); ++e)
    ref_edges[{ref.edges[e][0], ref.edges[e][1]}] = ref.edge_area[e];
  bool edges_found = true;
  for (Index e = 0; e < dn.geometry.num_edges(); ++e) {
    GlobalIndex a = dn.local_to_global[dn.geometry.edges[e][0]],
                b = dn.local_to_global[dn.geometry.edges[e][1]];
    Vec3 area = dn.geometry.edge_area[e];
    if (a > b) std::swap(a, b), area = -area;
    const auto it = ref_edges.find({a, b});
    if (it == ref_edges.end()) {
      edges_found = false;
      continue;
    }
    da = std::max(da, (area - it->second).norm());
  }
  CHECK(edges_found);
  // Every edge at an owned node present: the count over ranks of edges with an owned end equals the
  // serial count plus the cut edges counted twice (compared through the local counts of d0).
  CHECK(dn.geometry.num_edges() == d0.geometry.num_edges());
  for (std::size_t p = 0; p < dn.geometry.patches.size(); ++p) {
    const auto& lp = dn.geometry.patches[p];
    const auto& rp = ref.patches[p];
    for (std::size_t k = 0; k < lp.nodes.size(); ++k) {
      const Index g = static_cast<Index>(dn.local_to_global[lp.nodes[k]]);
      const auto it = std::lower_bound(rp.nodes.begin(), rp.nodes.end(), g);
      REQUIRE((it != rp.nodes.end() && *it == g));
      db = std::max(db, (lp.area[k] - rp.area[static_cast<std::size_t>(it - rp.nodes.begin())]).norm());
    }
  }
  INFO("volume error " << dv << " of " << v_scale << ", edge area error " << da << " of " << a_scale
                       << ", boundary area error " << db);
  CHECK(dv <= kGeometryTol * v_scale);
  CHECK(da <= kGeometryTol * a_scale);
  CHECK(db <= kGeometryTol * a_scale);

  // Ghosts receive their owners' values: the global number of each node through the halo.
  std::vector<Real> id(static_cast<std::size_t>(dn.num_nodes()), -1.0);
  for (Index l = 0; l < dn.num_owned; ++l) id[l] = static_cast<Real>(dn.local_to_global[l]);
  HaloExchange(dn).update(id.data(), 1);
  bool ghosts_ok = true;
  for (Index l = dn.num_owned; l < dn.num_nodes(); ++l)
    ghosts_ok = ghosts_ok && id[l] == static_cast<Real>(dn.local_to_global[l]);
  CHECK(ghosts_ok);
}

}  // namespace

TEST_CASE("a CGNS file read in parts is the whole-file read, cut in pieces", "[io][cgns][mpi][distributed]") {
  const Communicator comm;
  const fs::path dir = shared_dir("cgns_part", comm);
  struct Case {
    std::string name;
    Mesh mesh;
    bool foreign;
  };
  mesh::TruckInDuctOptions truck;
  truck.elements = mesh::TruckMeshElements::mixed;
  truck.spacing.size = size_for_target_nodes(truck, 4000);
  std::vector<Case> cases;
  cases.push_back({"hexa", box_mesh(BoxElements::hexa), false});
  cases.push_back({"mixed", box_mesh(BoxElements::mixed), false});
  cases.push_back({"foreign_mixed", box_mesh(BoxElements::mixed, {9, 4, 3}), true});
  cases.push_back({"foreign_tetra", box_mesh(BoxElements::tetra, {4, 3, 3}), true});
  cases.push_back({"truck", make_truck_in_duct(truck).mesh, false});
  for (const Case& c : cases) {
    INFO("mesh " << c.name << ", ranks " << comm.size());
    const std::string path = (dir / (c.name + ".cgns")).string();
    if (comm.is_root()) {
      if (c.foreign)
        write_foreign(path, c.mesh);
      else
        io::write_cgns_mesh(path, c.mesh);
    }
    comm.barrier();
    const Mesh whole = io::read_cgns_mesh(path);
    for (bool by_family : {true, false}) {
      io::CgnsReadOptions options;
      options.patch_name_from_family = by_family;
      const Mesh w = by_family ? whole : io::read_cgns_mesh(path, options);
      const MeshPart p = io::read_cgns_mesh_part(path, comm, options);
      check_part_equals_whole(p, w, comm);
      const auto names = io::read_cgns_patch_names(path, options);
      REQUIRE(names.has_value());
      CHECK(*names == w.patch_names);
    }
    if (c.foreign) {  // the test file does exercise every rule
      CHECK(whole.find_patch("low") >= 0);
      CHECK(whole.find_patch("Walls") >= 0);
      CHECK(whole.find_patch("xmax") >= 0);
      CHECK(whole.find_patch("FacesA") >= 0);
    }
    const DistributedMesh dn = distribute_parts(io::read_cgns_mesh_part(path, comm), comm);
    check_against_old_path(dn, whole, comm);
    // Gathered back on rank 0 (for the writers): the whole-file mesh exactly.
    const Mesh gathered = io::gather_mesh(dn);
    if (comm.is_root()) {
      CHECK(gathered.points == whole.points);
      CHECK(gathered.element_types == whole.element_types);
      CHECK(gathered.element_offsets == whole.element_offsets);
      CHECK(gathered.element_nodes == whole.element_nodes);
      CHECK(gathered.face_offsets == whole.face_offsets);
      CHECK(gathered.face_nodes == whole.face_nodes);
      CHECK(gathered.face_patch == whole.face_patch);
      CHECK(gathered.patch_names == whole.patch_names);
    } else {
      CHECK(gathered.num_nodes() == 0);
    }
  }
  comm.barrier();
  if (comm.is_root()) fs::remove_all(dir);
}

TEST_CASE("a generator's mesh sliced and distributed without the global mesh",
          "[partition][mpi][distributed]") {
  const Communicator comm;
  for (BoxElements elements : {BoxElements::hexa, BoxElements::tetra, BoxElements::mixed}) {
    INFO("elements " << name(elements) << ", ranks " << comm.size());
    const Mesh whole = box_mesh(elements);
    MeshPart p = slice_mesh(whole, comm);
    check_part_equals_whole(p, whole, comm);
    const DistributedMesh dn = distribute_parts(std::move(p), comm);
    check_against_old_path(dn, whole, comm);
    // Reproducible: the same parts give the same partition and numbering (Scotch seeded, one thread).
    const DistributedMesh again = distribute_parts(slice_mesh(whole, comm), comm);
    CHECK(again.local_to_global == dn.local_to_global);
    // The parallel partition balances the work weights 1 + degree (partition.hpp) to PT-Scotch's
    // 1 % target; 5 % allowed on these ~300-node graphs, where one node weighs up to ~0.5 %.
    long long weight = 0;
    std::vector<int> degree(static_cast<std::size_t>(dn.num_owned), 0);
    for (const auto& e : dn.geometry.edges) {
      ++degree[static_cast<std::size_t>(e[0])];
      if (e[1] < dn.num_owned) ++degree[static_cast<std::size_t>(e[1])];
    }
    for (int d : degree) weight += 1 + d;
    const double mean = static_cast<double>(comm.sum(weight)) / comm.size();
    INFO("heaviest part " << comm.max(weight) << ", mean " << mean);
    CHECK(static_cast<double>(comm.max(weight)) <= 1.05 * mean);
  }
}

TEST_CASE("a damaged CGNS file read in parts fails clearly on every rank", "[io][cgns][mpi][distributed]") {
  const Communicator comm;
  const fs::path dir = shared_dir("cgns_part_bad", comm);
  const Mesh m = box_mesh(BoxElements::mixed);
  const std::string good = (dir / "good.cgns").string();
  if (comm.is_root()) io::write_cgns_mesh(good, m);
  comm.barrier();
  for (double fraction : {0.02, 0.4, 0.8, 0.99}) {
    INFO("truncated to " << fraction);
    const std::string cut = (dir / "cut.cgns").string();
    if (comm.is_root()) {
      std::ifstream in(good, std::ios::binary);
      std::stringstream all;
      all << in.rdbuf();
      const std::string bytes = all.str();
      std::ofstream(cut, std::ios::binary)
          << bytes.substr(0, static_cast<std::size_t>(fraction * bytes.size()));
    }
    comm.barrier();
    CHECK_THAT(error_of([&] { io::read_cgns_mesh_part(cut, comm); }), ContainsSubstring(cut));
    comm.barrier();
  }
  const std::string missing = (dir / "missing.cgns").string();
  CHECK_THAT(error_of([&] { io::read_cgns_mesh_part(missing, comm); }),
             ContainsSubstring(missing) && ContainsSubstring("no such CGNS file"));
  // A bad node number in the last element: on 2 ranks only rank 1 reads it, and rank 0 must
  // report the same error rather than wait.
  const std::string bad = (dir / "bad_node.cgns").string();
  if (comm.is_root()) write_hexes_only(bad, box_mesh(BoxElements::hexa), true);
  comm.barrier();
  const std::string e = error_of([&] { io::read_cgns_mesh_part(bad, comm); });
  CHECK_THAT(
      e, ContainsSubstring(bad) && ContainsSubstring("/B/Z/Hexes") && ContainsSubstring("refers to node"));
  // A zone without boundary-face sections: the distributed reader says what to use instead.
  const std::string cells_only = (dir / "cells_only.cgns").string();
  if (comm.is_root()) write_hexes_only(cells_only, box_mesh(BoxElements::hexa), false);
  comm.barrier();
  CHECK_THAT(error_of([&] { io::read_cgns_mesh_part(cells_only, comm); }),
             ContainsSubstring(cells_only) && ContainsSubstring("read_cgns_mesh"));
  CHECK_FALSE(io::read_cgns_patch_names(cells_only).has_value());
  comm.barrier();
  if (comm.is_root()) fs::remove_all(dir);
}

TEST_CASE("the distributed partitioner refuses a bad graph on every rank", "[partition][mpi][distributed]") {
  const Communicator comm;
  const int rank = comm.rank(), size = comm.size();
  // A chain of 10 nodes by rows in blocks: row i joined to i - 1 and i + 1.
  const GlobalIndex n = 10, first = node_block_begin(n, rank, size),
                    end = node_block_begin(n, rank + 1, size);
  std::vector<GlobalIndex> offsets{0}, adjacency;
  for (GlobalIndex i = first; i < end; ++i) {
    if (i > 0) adjacency.push_back(i - 1);
    if (i + 1 < n) adjacency.push_back(i + 1);
    offsets.push_back(static_cast<GlobalIndex>(adjacency.size()));
  }
  const std::vector<int> part = partition_nodes_distributed(n, first, offsets, adjacency, size, comm);
  REQUIRE(static_cast<GlobalIndex>(part.size()) == end - first);
  for (int p : part) CHECK((p >= 0 && p < size));
  // A neighbour out of range on the last rank only: every rank throws.
  std::vector<GlobalIndex> bad = adjacency;
  if (rank == size - 1) bad.back() = n + 3;
  CHECK_THAT(error_of([&] { partition_nodes_distributed(n, first, offsets, bad, size, comm); }),
             ContainsSubstring(rank == size - 1 ? "has the neighbour" : "another rank failed"));
  // Rows that do not tile the nodes.
  CHECK_THROWS_AS(partition_nodes_distributed(n + 1, first, offsets, adjacency, size, comm), Error);
  CHECK_THROWS_AS(partition_nodes_distributed(n, first, offsets, adjacency, 0, comm), Error);
}
