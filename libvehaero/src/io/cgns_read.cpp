// CGNS mesh reader: one unstructured zone to a vehaero::mesh::Mesh (rules in vehaero/io/cgns.hpp).
#include <algorithm>
#include <array>
#include <climits>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>

#include <cgns_io.h>

#include "cgns_common.hpp"
#include "vehaero/core/log.hpp"
#include "vehaero/io/cgns.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"

namespace vehaero::io {

using detail::CgnsFile;
using detail::check_cgns;

namespace {

/// The mesh element type of a CGNS volume type, if it is one we support.
std::optional<mesh::ElementType> volume_type(CGNS_ENUMT(ElementType_t) t) {
  switch (t) {
    case CGNS_ENUMV(TETRA_4):
      return mesh::ElementType::tetra4;
    case CGNS_ENUMV(PYRA_5):
      return mesh::ElementType::pyramid5;
    case CGNS_ENUMV(PENTA_6):
      return mesh::ElementType::prism6;
    case CGNS_ENUMV(HEXA_8):
      return mesh::ElementType::hexa8;
    default:
      return std::nullopt;
  }
}
bool is_face_type(CGNS_ENUMT(ElementType_t) t) {
  return t == CGNS_ENUMV(TRI_3) || t == CGNS_ENUMV(QUAD_4);
}
bool is_ignored_type(CGNS_ENUMT(ElementType_t) t) {
  return t == CGNS_ENUMV(NODE) || t == CGNS_ENUMV(BAR_2);
}

/// Reads the FamilyName_t child of the node cg_goto() went to, or "" if it has none.
std::string read_family_name(const std::string& file, const std::string& node) {
  char family[detail::kCgnsNameLength + 1] = {0};
  const int status = cg_famname_read(family);
  if (status == CG_NODE_NOT_FOUND) return {};
  check_cgns(status, file, node, "cg_famname_read");
  return family;
}

/// A boundary face read from a face section, before it is given a patch.
struct RawFace {
  Index offset;  // into the flat node list
  int size;
  int section;  // index into sections_, or -1 for a face derived from the elements
  int patch = -1;
};

struct SectionRecord {
  std::string name, family, node;
  cgsize_t start = 0, end = 0;
  std::vector<Index> face_of_element;  // element number - start -> raw face, or -1 (volume/ignored)
};

/// The base and zone a read starts from, checked (3D base, unstructured zone with vertices).
struct ZoneHeader {
  int base = 0, zone = 0;
  std::string base_path, zone_path;
  cgsize_t num_vertices = 0, declared_cells = 0;
};

ZoneHeader read_zone_header(int fn, const std::string& path, const CgnsReadOptions& options) {
  const auto error = [&](const std::string& node, const std::string& message) {
    return Error(Location{path, 0, node}, message);
  };
  ZoneHeader h;
  int nbases = 0;
  check_cgns(cg_nbases(fn, &nbases), path, "", "cg_nbases");
  h.base = options.base;
  if (h.base < 1 || h.base > nbases)
    throw error("", fmt::format("base {} requested, the file has {} base(s)", h.base, nbases));
  char name[detail::kCgnsNameLength + 1] = {0};
  int cell_dim = 0, phys_dim = 0;
  check_cgns(cg_base_read(fn, h.base, name, &cell_dim, &phys_dim), path, fmt::format("base {}", h.base),
             "cg_base_read");
  h.base_path = std::string("/") + name;
  if (cell_dim != 3 || phys_dim != 3)
    throw error(h.base_path,
                fmt::format("cell dimension {} and physical dimension {}, a volume mesh needs 3 and 3",
                            cell_dim, phys_dim));
  int nzones = 0;
  check_cgns(cg_nzones(fn, h.base, &nzones), path, h.base_path, "cg_nzones");
  h.zone = options.zone;
  if (h.zone < 1 || h.zone > nzones)
    throw error(h.base_path, fmt::format("zone {} requested, the base has {} zone(s)", h.zone, nzones));
  cgsize_t size[9] = {0};
  check_cgns(cg_zone_read(fn, h.base, h.zone, name, size), path,
             h.base_path + fmt::format("/zone {}", h.zone), "cg_zone_read");
  h.zone_path = h.base_path + "/" + name;
  CGNS_ENUMT(ZoneType_t) type;
  check_cgns(cg_zone_type(fn, h.base, h.zone, &type), path, h.zone_path, "cg_zone_type");
  if (type != CGNS_ENUMV(Unstructured))
    throw error(h.zone_path,
                fmt::format("zone type {}, only Unstructured zones are read", cg_ZoneTypeName(type)));
  h.num_vertices = size[0];
  h.declared_cells = size[1];
  if (h.num_vertices <= 0) throw error(h.zone_path, "zone has no vertices");
  return h;
}

class ZoneReader {
 public:
  ZoneReader(const std::string& path, const CgnsReadOptions& options)
      : path_(path), options_(options), file_(path, CG_MODE_READ), fn_(file_.id()) {}

  mesh::Mesh read() {
    open_zone();
    read_coordinates();
    read_sections();
    read_bcs();
    assemble_faces();
    return std::move(mesh_);
  }

 private:
  Error error(const std::string& node, const std::string& message) const {
    return Error(Location{path_, 0, node}, message);
  }

  void open_zone() {
    const ZoneHeader h = read_zone_header(fn_, path_, options_);
    base_ = h.base;
    zone_ = h.zone;
    base_path_ = h.base_path;
    zone_path_ = h.zone_path;
    num_vertices_ = h.num_vertices;
    declared_cells_ = h.declared_cells;
  }

  void read_coordinates() {
    const cgsize_t rmin = 1, rmax = num_vertices_;
    std::vector<double> c[3];
    const char* names[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
    for (int d = 0; d < 3; ++d) {
      c[d].resize(static_cast<std::size_t>(num_vertices_));
      check_cgns(
          cg_coord_read(fn_, base_, zone_, names[d], CGNS_ENUMV(RealDouble), &rmin, &rmax, c[d].data()),
          path_, zone_path_ + "/GridCoordinates/" + names[d], "cg_coord_read");
    }
    mesh_.points.resize(static_cast<std::size_t>(num_vertices_));
    for (cgsize_t i = 0; i < num_vertices_; ++i) mesh_.points[i] = Vec3(c[0][i], c[1][i], c[2][i]);
  }

  /// Checks the node numbers of one element and converts them to 0-based.
  void convert_nodes(const cgsize_t* in, int count, Index* out, const SectionRecord& s,
                     cgsize_t element) const {
    for (int k = 0; k < count; ++k) {
      if (in[k] < 1 || in[k] > num_vertices_)
        throw error(s.node, fmt::format("element {} refers to node {}, the zone has nodes 1..{}", element,
                                        in[k], num_vertices_));
      out[k] = static_cast<Index>(in[k] - 1);
    }
  }

  void add_entity(CGNS_ENUMT(ElementType_t) type, const cgsize_t* nodes, int count, SectionRecord& s,
                  int section, cgsize_t element) {
    int expected = 0;
    cg_npe(type, &expected);
    if (count != expected)
      throw error(s.node, fmt::format("element {} of type {} has {} nodes, expected {}", element,
                                      cg_ElementTypeName(type), count, expected));
    std::array<Index, 8> local{};
    convert_nodes(nodes, count, local.data(), s, element);
    if (auto vt = volume_type(type)) {
      mesh_.add_element(*vt, local.data(), count);
    } else {
      s.face_of_element[element - s.start] = static_cast<Index>(faces_.size());
      faces_.push_back(RawFace{static_cast<Index>(face_nodes_.size()), count, section});
      face_nodes_.insert(face_nodes_.end(), local.begin(), local.begin() + count);
    }
  }

  void read_sections() {
    int nsections = 0;
    check_cgns(cg_nsections(fn_, base_, zone_, &nsections), path_, zone_path_, "cg_nsections");
    for (int S = 1; S <= nsections; ++S) {
      char name[detail::kCgnsNameLength + 1] = {0};
      CGNS_ENUMT(ElementType_t) type;
      cgsize_t start = 0, end = 0;
      int nbndry = 0, parent_flag = 0;
      check_cgns(cg_section_read(fn_, base_, zone_, S, name, &type, &start, &end, &nbndry, &parent_flag),
                 path_, zone_path_ + fmt::format("/section {}", S), "cg_section_read");
      SectionRecord s;
      s.name = name;
      s.node = zone_path_ + "/" + name;
      s.start = start;
      s.end = end;
      if (end < start) throw error(s.node, fmt::format("element range {}..{} is empty", start, end));
      const int section = static_cast<int>(sections_.size());
      if (is_ignored_type(type)) {
        log::debug("{}: {}: {} section ignored", path_, s.node, cg_ElementTypeName(type));
        continue;
      }
      // CGNS 3.4 supports no FamilyName under Elements_t (CGNS 4 does): a section's family is
      // used when the library can read it, else the section goes by its own name.
      if (cg_goto(fn_, base_, "Zone_t", zone_, "Elements_t", S, "end") == CG_OK) {
        char family[detail::kCgnsNameLength + 1] = {0};
        if (cg_famname_read(family) == CG_OK) s.family = family;
      }
      const cgsize_t count = end - start + 1;
      s.face_of_element.assign(static_cast<std::size_t>(count), -1);
      cgsize_t data_size = 0;
      check_cgns(cg_ElementDataSize(fn_, base_, zone_, S, &data_size), path_, s.node, "cg_ElementDataSize");
      std::vector<cgsize_t> conn(static_cast<std::size_t>(data_size));
      if (volume_type(type) || is_face_type(type)) {
        int npe = 0;
        cg_npe(type, &npe);
        if (data_size != count * npe)
          throw error(s.node,
                      fmt::format("{} elements of {} nodes need {} connectivity entries, the section has {}",
                                  count, npe, count * npe, data_size));
        check_cgns(cg_elements_read(fn_, base_, zone_, S, conn.data(), nullptr), path_, s.node,
                   "cg_elements_read");
        for (cgsize_t e = 0; e < count; ++e)
          add_entity(type, conn.data() + e * npe, npe, s, section, start + e);
      } else if (type == CGNS_ENUMV(MIXED)) {
        std::vector<cgsize_t> offsets(static_cast<std::size_t>(count) + 1);
        check_cgns(cg_poly_elements_read(fn_, base_, zone_, S, conn.data(), offsets.data(), nullptr), path_,
                   s.node, "cg_poly_elements_read");
        for (cgsize_t e = 0; e < count; ++e) {
          const cgsize_t first = offsets[e], last = offsets[e + 1];
          if (first < 0 || last > data_size || last <= first)
            throw error(s.node,
                        fmt::format("element {} has an invalid offset range {}..{}", start + e, first, last));
          const auto sub = static_cast<CGNS_ENUMT(ElementType_t)>(conn[first]);
          if (is_ignored_type(sub)) continue;
          if (!volume_type(sub) && !is_face_type(sub))
            throw error(s.node, fmt::format("element {} has the unsupported type {} (code {})", start + e,
                                            cg_ElementTypeName(sub), static_cast<int>(conn[first])));
          add_entity(sub, conn.data() + first + 1, static_cast<int>(last - first - 1), s, section, start + e);
        }
      } else {
        throw error(s.node,
                    fmt::format("unsupported element type {}: only TETRA_4, PYRA_5, PENTA_6, HEXA_8, TRI_3, "
                                "QUAD_4 (and MIXED of them) are read",
                                cg_ElementTypeName(type)));
      }
      sections_.push_back(std::move(s));
    }
    if (mesh_.num_elements() == 0) throw error(zone_path_, "the zone has no 3D elements");
    if (mesh_.num_elements() != declared_cells_)
      log::warning("{}: {}: the zone declares {} cells, its sections hold {} 3D elements", path_, zone_path_,
                   declared_cells_, mesh_.num_elements());
  }

  /// The raw face of CGNS element number `element`, or -1 if it is none.
  Index face_of_element(cgsize_t element) const {
    for (const auto& s : sections_)
      if (element >= s.start && element <= s.end) return s.face_of_element[element - s.start];
    return -1;
  }

  int patch_index(const std::string& name) {
    const int before = mesh_.num_patches();
    const int p = mesh_.add_patch(name);
    if (p == before) patch_from_vertex_bc_.push_back({});
    return p;
  }

  void read_bcs() {
    int nbocos = 0;
    check_cgns(cg_nbocos(fn_, base_, zone_, &nbocos), path_, zone_path_, "cg_nbocos");
    for (int BC = 1; BC <= nbocos; ++BC) {
      char name[detail::kCgnsNameLength + 1] = {0};
      CGNS_ENUMT(BCType_t) bc_type;
      CGNS_ENUMT(PointSetType_t) set_type;
      cgsize_t npnts = 0, normal_list_size = 0;
      int normal_index[3] = {0}, ndataset = 0;
      CGNS_ENUMT(DataType_t) normal_type;
      check_cgns(cg_boco_info(fn_, base_, zone_, BC, name, &bc_type, &set_type, &npnts, normal_index,
                              &normal_list_size, &normal_type, &ndataset),
                 path_, zone_path_ + fmt::format("/ZoneBC/BC {}", BC), "cg_boco_info");
      const std::string node = zone_path_ + "/ZoneBC/" + name;
      std::vector<cgsize_t> points(static_cast<std::size_t>(std::max<cgsize_t>(npnts, 0)));
      check_cgns(cg_boco_read(fn_, base_, zone_, BC, points.data(), nullptr), path_, node, "cg_boco_read");
      CGNS_ENUMT(GridLocation_t) location;
      check_cgns(cg_boco_gridlocation_read(fn_, base_, zone_, BC, &location), path_, node,
                 "cg_boco_gridlocation_read");
      check_cgns(cg_goto(fn_, base_, "Zone_t", zone_, "ZoneBC_t", 1, "BC_t", BC, "end"), path_, node,
                 "cg_goto");
      const std::string family = read_family_name(path_, node);
      const std::string patch_name = options_.patch_name_from_family && !family.empty() ? family : name;

      const bool is_range = set_type == CGNS_ENUMV(PointRange) || set_type == CGNS_ENUMV(ElementRange);
      const bool is_list = set_type == CGNS_ENUMV(PointList) || set_type == CGNS_ENUMV(ElementList);
      if (!is_range && !is_list)
        throw error(node, fmt::format("unsupported point set type {}", cg_PointSetTypeName(set_type)));
      if (is_range && points.size() != 2)
        throw error(node, fmt::format("a range needs 2 values, the BC has {}", points.size()));
      std::vector<cgsize_t> ids;
      if (is_range) {
        for (cgsize_t i = points[0]; i <= points[1]; ++i) ids.push_back(i);
      } else {
        ids = std::move(points);
      }

      const bool element_set = set_type == CGNS_ENUMV(ElementRange) || set_type == CGNS_ENUMV(ElementList) ||
                               location == CGNS_ENUMV(FaceCenter) || location == CGNS_ENUMV(IFaceCenter) ||
                               location == CGNS_ENUMV(JFaceCenter) || location == CGNS_ENUMV(KFaceCenter);
      if (element_set) {
        const int p = patch_index(patch_name);
        for (cgsize_t id : ids) {
          const Index f = face_of_element(id);
          if (f < 0)
            throw error(
                node, fmt::format("refers to element {}, which is not a TRI_3 or QUAD_4 boundary face", id));
          if (faces_[f].patch >= 0 && faces_[f].patch != p)
            log::warning("{}: {}: face element {} already on patch '{}', kept there", path_, node, id,
                         mesh_.patch_names[faces_[f].patch]);
          else
            faces_[f].patch = p;
        }
      } else if (location == CGNS_ENUMV(Vertex)) {
        std::vector<Index> nodes;
        nodes.reserve(ids.size());
        for (cgsize_t id : ids) {
          if (id < 1 || id > num_vertices_)
            throw error(node, fmt::format("refers to node {}, the zone has nodes 1..{}", id, num_vertices_));
          nodes.push_back(static_cast<Index>(id - 1));
        }
        std::sort(nodes.begin(), nodes.end());
        nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
        const int p = patch_index(patch_name);
        auto& set = patch_from_vertex_bc_[p];
        set.insert(set.end(), nodes.begin(), nodes.end());
        std::sort(set.begin(), set.end());
        vertex_bc_order_.push_back(p);
      } else {
        throw error(node, fmt::format("grid location {} does not describe boundary faces or nodes",
                                      cg_GridLocationName(location)));
      }
    }
  }

  /// Appends the exterior faces of the elements (faces that belong to one element only) as raw
  /// faces, outward oriented by the element topology.
  void derive_exterior_faces() {
    struct Key {
      std::array<Index, 4> sorted;
      Index element;
      int face;
    };
    std::vector<Key> keys;
    for (Index e = 0; e < mesh_.num_elements(); ++e) {
      const auto& topo = mesh::topology(mesh_.element_type(e));
      const auto nodes = mesh_.element(e);
      for (int lf = 0; lf < topo.num_faces; ++lf) {
        Key k{{INT_MAX, INT_MAX, INT_MAX, INT_MAX}, e, lf};
        for (int i = 0; i < topo.faces[lf].size; ++i) k.sorted[i] = nodes[topo.faces[lf].nodes[i]];
        std::sort(k.sorted.begin(), k.sorted.end());
        keys.push_back(k);
      }
    }
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.sorted < b.sorted; });
    for (std::size_t i = 0; i < keys.size();) {
      std::size_t j = i + 1;
      while (j < keys.size() && keys[j].sorted == keys[i].sorted) ++j;
      if (j - i == 1) {
        const auto& topo = mesh::topology(mesh_.element_type(keys[i].element));
        const auto& lf = topo.faces[keys[i].face];
        const auto nodes = mesh_.element(keys[i].element);
        faces_.push_back(RawFace{static_cast<Index>(face_nodes_.size()), lf.size, -1});
        for (int k = 0; k < lf.size; ++k) face_nodes_.push_back(nodes[lf.nodes[k]]);
      }
      i = j;
    }
  }

  void assemble_faces() {
    const bool derived = faces_.empty();
    if (derived) derive_exterior_faces();
    // Vertex BCs claim the unclaimed faces whose nodes all lie in their set, in file order.
    for (int p : vertex_bc_order_) {
      const auto& set = patch_from_vertex_bc_[p];
      for (auto& f : faces_) {
        if (f.patch >= 0) continue;
        const bool inside =
            std::all_of(face_nodes_.begin() + f.offset, face_nodes_.begin() + f.offset + f.size,
                        [&](Index v) { return std::binary_search(set.begin(), set.end(), v); });
        if (inside) f.patch = p;
      }
    }
    for (auto& f : faces_) {
      if (f.patch >= 0) continue;
      if (f.section < 0) {
        f.patch = mesh_.add_patch("unassigned");
      } else {
        const auto& s = sections_[f.section];
        f.patch = mesh_.add_patch(options_.patch_name_from_family && !s.family.empty() ? s.family : s.name);
      }
    }
    for (const auto& f : faces_) mesh_.add_boundary_face(f.patch, face_nodes_.data() + f.offset, f.size);
  }

  std::string path_;
  CgnsReadOptions options_;
  CgnsFile file_;
  int fn_;
  int base_ = 0, zone_ = 0;
  std::string base_path_, zone_path_;
  cgsize_t num_vertices_ = 0, declared_cells_ = 0;
  mesh::Mesh mesh_;
  std::vector<SectionRecord> sections_;
  std::vector<RawFace> faces_;
  std::vector<Index> face_nodes_;
  std::vector<std::vector<Index>> patch_from_vertex_bc_;  // by patch index; empty unless a Vertex BC
  std::vector<int> vertex_bc_order_;
};

/// A boundary condition as the distributed reader applies it to one face at a time.
struct BcRule {
  std::string node;
  int patch = -1;
  bool element_set = false;
  bool is_range = false;
  cgsize_t lo = 0, hi = -1;        // element range (is_range)
  std::vector<cgsize_t> ids;       // element list, sorted (element set, !is_range)
  std::vector<GlobalIndex> nodes;  // vertex set, 0-based, sorted (!element_set)

  bool claims_element(cgsize_t id) const {
    return is_range ? (id >= lo && id <= hi) : std::binary_search(ids.begin(), ids.end(), id);
  }
};

struct PartSection {
  std::string name, family, node;
  CGNS_ENUMT(ElementType_t) type;
  cgsize_t start = 0, end = 0;
  bool ignored = false;
  long long volume_count = 0, face_count = 0;  // entities read by this rank
  bool unclaimed = false;                      // this rank read a face that no BC claims
};

/// Reads this rank's share of one unstructured zone: per section the contiguous range
/// [start + count * rank / size, start + count * (rank + 1) / size) of its elements, and the node
/// block of mesh::node_block_begin(). The patch rules are those of ZoneReader (see cgns.hpp), applied
/// face by face; only what needs all ranks (global numbers, the patches of unclaimed sections) is
/// left to finish(). With faces_only, volume sections are skipped and no coordinates are read (the
/// patch-name scan).
class PartReader {
 public:
  PartReader(const std::string& path, const CgnsReadOptions& options, int rank, int size, bool faces_only)
      : path_(path), options_(options), rank_(rank), size_(size), faces_only_(faces_only) {}

  /// Everything local; throws vehaero::Error naming the file and node. No collective calls.
  void read_local() {
    CgnsFile file(path_, CG_MODE_READ);
    fn_ = file.id();
    header_ = read_zone_header(fn_, path_, options_);
    read_section_headers();
    read_bcs();
    check_bc_targets();
    for (std::size_t s = 0; s < sections_.size(); ++s) read_section(static_cast<int>(s));
    if (!faces_only_) read_coordinates();
    file.close();
  }

  bool has_face_sections() const {
    return std::any_of(sections_.begin(), sections_.end(),
                       [](const PartSection& s) { return s.face_count > 0; });
  }

  /// Global numbers and the patches of unclaimed faces. Collective over comm (the same ranks and
  /// order as rank/size given to the constructor). Throws on every rank alike.
  mesh::MeshPart finish(const Communicator& comm) {
    const int ns = static_cast<int>(sections_.size());
    std::vector<long long> counts(2 * static_cast<std::size_t>(ns));
    for (int s = 0; s < ns; ++s) {
      counts[2 * s] = sections_[s].volume_count;
      counts[2 * s + 1] = sections_[s].face_count;
    }
    std::vector<long long> all(counts.size() * static_cast<std::size_t>(size_));
    MPI_Allgather(counts.data(), 2 * ns, MPI_LONG_LONG, all.data(), 2 * ns, MPI_LONG_LONG, comm.raw());
    std::vector<int> unclaimed(static_cast<std::size_t>(ns));
    for (int s = 0; s < ns; ++s) unclaimed[s] = sections_[s].unclaimed ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, unclaimed.data(), ns, MPI_INT, MPI_MAX, comm.raw());

    // Global numbers in file order: sections in order, ranks in order within a section.
    long long volume_total = 0, face_total = 0;
    std::vector<long long> volume_first(ns), face_first(ns);
    for (int s = 0; s < ns; ++s)
      for (int r = 0; r < size_; ++r) {
        const long long v = all[(static_cast<std::size_t>(r) * ns + s) * 2],
                        f = all[(static_cast<std::size_t>(r) * ns + s) * 2 + 1];
        if (r == rank_) volume_first[s] = volume_total, face_first[s] = face_total;
        volume_total += v;
        face_total += f;
      }
    if (volume_total == 0 && !faces_only_)
      throw Error(Location{path_, 0, header_.zone_path}, "the zone has no 3D elements");
    if (face_total == 0)
      throw Error(
          Location{path_, 0, header_.zone_path},
          "the zone has no boundary-face (TRI_3 / QUAD_4) section: its patches are the exterior faces of "
          "the elements, which only the whole-file reader (read_cgns_mesh) derives");
    if (!faces_only_ && volume_total != header_.declared_cells && comm.rank() == 0)
      log::warning("{}: {}: the zone declares {} cells, its sections hold {} 3D elements", path_,
                   header_.zone_path, header_.declared_cells, volume_total);

    // Patches of the unclaimed faces: one per section, after the BC patches, in section order.
    std::vector<int> section_patch(ns, -1);
    for (int s = 0; s < ns; ++s)
      if (unclaimed[s]) {
        const auto& sec = sections_[s];
        section_patch[s] =
            add_patch(options_.patch_name_from_family && !sec.family.empty() ? sec.family : sec.name);
      }
    for (int& p : part_.face_patch)
      if (p < 0) p = section_patch[-1 - p];

    for (int s = 0, e = 0, f = 0; s < ns; ++s) {
      for (long long k = 0; k < sections_[s].volume_count; ++k)
        part_.element_global[e++] = volume_first[s] + k;
      for (long long k = 0; k < sections_[s].face_count; ++k) part_.face_global[f++] = face_first[s] + k;
    }
    part_.num_global_elements = volume_total;
    part_.num_global_faces = face_total;
    part_.num_global_nodes = header_.num_vertices;
    return std::move(part_);
  }

 private:
  Error error(const std::string& node, const std::string& message) const {
    return Error(Location{path_, 0, node}, message);
  }

  int add_patch(const std::string& name) {
    for (std::size_t p = 0; p < part_.patch_names.size(); ++p)
      if (part_.patch_names[p] == name) return static_cast<int>(p);
    part_.patch_names.push_back(name);
    return static_cast<int>(part_.patch_names.size()) - 1;
  }

  void read_section_headers() {
    int nsections = 0;
    check_cgns(cg_nsections(fn_, header_.base, header_.zone, &nsections), path_, header_.zone_path,
               "cg_nsections");
    for (int S = 1; S <= nsections; ++S) {
      char name[detail::kCgnsNameLength + 1] = {0};
      PartSection s;
      int nbndry = 0, parent_flag = 0;
      check_cgns(cg_section_read(fn_, header_.base, header_.zone, S, name, &s.type, &s.start, &s.end, &nbndry,
                                 &parent_flag),
                 path_, header_.zone_path + fmt::format("/section {}", S), "cg_section_read");
      s.name = name;
      s.node = header_.zone_path + "/" + name;
      if (s.end < s.start) throw error(s.node, fmt::format("element range {}..{} is empty", s.start, s.end));
      s.ignored = is_ignored_type(s.type);
      if (!s.ignored && !volume_type(s.type) && !is_face_type(s.type) && s.type != CGNS_ENUMV(MIXED))
        throw error(s.node,
                    fmt::format("unsupported element type {}: only TETRA_4, PYRA_5, PENTA_6, HEXA_8, TRI_3, "
                                "QUAD_4 (and MIXED of them) are read",
                                cg_ElementTypeName(s.type)));
      if (!s.ignored && cg_goto(fn_, header_.base, "Zone_t", header_.zone, "Elements_t", S, "end") == CG_OK) {
        char family[detail::kCgnsNameLength + 1] = {0};
        if (cg_famname_read(family) == CG_OK) s.family = family;
      }
      section_index_.push_back(S);
      sections_.push_back(std::move(s));
    }
  }

  void read_bcs() {
    int nbocos = 0;
    check_cgns(cg_nbocos(fn_, header_.base, header_.zone, &nbocos), path_, header_.zone_path, "cg_nbocos");
    for (int BC = 1; BC <= nbocos; ++BC) {
      char name[detail::kCgnsNameLength + 1] = {0};
      CGNS_ENUMT(BCType_t) bc_type;
      CGNS_ENUMT(PointSetType_t) set_type;
      cgsize_t npnts = 0, normal_list_size = 0;
      int normal_index[3] = {0}, ndataset = 0;
      CGNS_ENUMT(DataType_t) normal_type;
      check_cgns(cg_boco_info(fn_, header_.base, header_.zone, BC, name, &bc_type, &set_type, &npnts,
                              normal_index, &normal_list_size, &normal_type, &ndataset),
                 path_, header_.zone_path + fmt::format("/ZoneBC/BC {}", BC), "cg_boco_info");
      BcRule rule;
      rule.node = header_.zone_path + "/ZoneBC/" + name;
      std::vector<cgsize_t> points(static_cast<std::size_t>(std::max<cgsize_t>(npnts, 0)));
      check_cgns(cg_boco_read(fn_, header_.base, header_.zone, BC, points.data(), nullptr), path_, rule.node,
                 "cg_boco_read");
      CGNS_ENUMT(GridLocation_t) location;
      check_cgns(cg_boco_gridlocation_read(fn_, header_.base, header_.zone, BC, &location), path_, rule.node,
                 "cg_boco_gridlocation_read");
      check_cgns(cg_goto(fn_, header_.base, "Zone_t", header_.zone, "ZoneBC_t", 1, "BC_t", BC, "end"), path_,
                 rule.node, "cg_goto");
      const std::string family = read_family_name(path_, rule.node);
      const std::string patch_name = options_.patch_name_from_family && !family.empty() ? family : name;
      rule.is_range = set_type == CGNS_ENUMV(PointRange) || set_type == CGNS_ENUMV(ElementRange);
      const bool is_list = set_type == CGNS_ENUMV(PointList) || set_type == CGNS_ENUMV(ElementList);
      if (!rule.is_range && !is_list)
        throw error(rule.node, fmt::format("unsupported point set type {}", cg_PointSetTypeName(set_type)));
      if (rule.is_range && points.size() != 2)
        throw error(rule.node, fmt::format("a range needs 2 values, the BC has {}", points.size()));
      rule.element_set = set_type == CGNS_ENUMV(ElementRange) || set_type == CGNS_ENUMV(ElementList) ||
                         location == CGNS_ENUMV(FaceCenter) || location == CGNS_ENUMV(IFaceCenter) ||
                         location == CGNS_ENUMV(JFaceCenter) || location == CGNS_ENUMV(KFaceCenter);
      if (!rule.element_set && location != CGNS_ENUMV(Vertex))
        throw error(rule.node, fmt::format("grid location {} does not describe boundary faces or nodes",
                                           cg_GridLocationName(location)));
      if (rule.element_set) {
        if (rule.is_range) {
          rule.lo = points[0];
          rule.hi = points[1];
        } else {
          rule.ids = std::move(points);
          std::sort(rule.ids.begin(), rule.ids.end());
        }
      } else {
        const auto add = [&](cgsize_t id) {
          if (id < 1 || id > header_.num_vertices)
            throw error(rule.node,
                        fmt::format("refers to node {}, the zone has nodes 1..{}", id, header_.num_vertices));
          rule.nodes.push_back(static_cast<GlobalIndex>(id - 1));
        };
        if (rule.is_range)
          for (cgsize_t id = points[0]; id <= points[1]; ++id) add(id);
        else
          for (cgsize_t id : points) add(id);
        std::sort(rule.nodes.begin(), rule.nodes.end());
        rule.nodes.erase(std::unique(rule.nodes.begin(), rule.nodes.end()), rule.nodes.end());
      }
      rule.patch = add_patch(patch_name);
      bcs_.push_back(std::move(rule));
    }
  }

  /// An element-set BC may name only face elements: ids of volume or ignored sections, or of no
  /// section, are errors (ids inside MIXED sections are checked where they are read).
  void check_bc_targets() const {
    const auto check = [&](const BcRule& bc, cgsize_t id) {
      for (const auto& s : sections_) {
        if (id < s.start || id > s.end) continue;
        if (is_face_type(s.type) || s.type == CGNS_ENUMV(MIXED)) return;
        break;
      }
      throw error(bc.node,
                  fmt::format("refers to element {}, which is not a TRI_3 or QUAD_4 boundary face", id));
    };
    for (const auto& bc : bcs_) {
      if (!bc.element_set) continue;
      if (bc.is_range)
        for (cgsize_t id = bc.lo; id <= bc.hi; ++id) check(bc, id);
      else
        for (cgsize_t id : bc.ids) check(bc, id);
    }
  }

  /// Appends one entity of CGNS element number `id` in section s.
  void add_entity(CGNS_ENUMT(ElementType_t) type, const cgsize_t* nodes, int count, int s, cgsize_t id) {
    PartSection& sec = sections_[s];
    int expected = 0;
    cg_npe(type, &expected);
    if (count != expected)
      throw error(sec.node, fmt::format("element {} of type {} has {} nodes, expected {}", id,
                                        cg_ElementTypeName(type), count, expected));
    GlobalIndex local[8];
    for (int k = 0; k < count; ++k) {
      if (nodes[k] < 1 || nodes[k] > header_.num_vertices)
        throw error(sec.node, fmt::format("element {} refers to node {}, the zone has nodes 1..{}", id,
                                          nodes[k], header_.num_vertices));
      local[k] = static_cast<GlobalIndex>(nodes[k] - 1);
    }
    if (auto vt = volume_type(type)) {
      // (BCs naming elements of a fixed-type volume section were refused by check_bc_targets.)
      if (sec.type == CGNS_ENUMV(MIXED))
        for (const auto& bc : bcs_)
          if (bc.element_set && bc.claims_element(id))
            throw error(
                bc.node,
                fmt::format("refers to element {}, which is not a TRI_3 or QUAD_4 boundary face", id));
      if (faces_only_) return;
      ++sec.volume_count;
      part_.element_types.push_back(*vt);
      part_.element_nodes.insert(part_.element_nodes.end(), local, local + count);
      part_.element_offsets.push_back(static_cast<Index>(part_.element_nodes.size()));
      part_.element_global.push_back(-1);
      return;
    }
    // A face: the first element-set BC that names it, else the first Vertex BC holding all its
    // nodes, else its section's patch (-1 - section until finish()).
    int patch = -1;
    for (const auto& bc : bcs_) {
      if (!bc.element_set || !bc.claims_element(id)) continue;
      if (patch < 0)
        patch = bc.patch;
      else if (bc.patch != patch)
        log::warning("{}: {}: face element {} already on patch '{}', kept there", path_, bc.node, id,
                     part_.patch_names[patch]);
    }
    for (const auto& bc : bcs_) {
      if (patch >= 0) break;
      if (bc.element_set) continue;
      const bool inside = std::all_of(local, local + count, [&](GlobalIndex v) {
        return std::binary_search(bc.nodes.begin(), bc.nodes.end(), v);
      });
      if (inside) patch = bc.patch;
    }
    if (patch < 0) {
      patch = -1 - s;
      sec.unclaimed = true;
    }
    ++sec.face_count;
    part_.face_patch.push_back(patch);
    part_.face_nodes.insert(part_.face_nodes.end(), local, local + count);
    part_.face_offsets.push_back(static_cast<Index>(part_.face_nodes.size()));
    part_.face_global.push_back(-1);
  }

  void read_section(int s) {
    const PartSection& sec = sections_[s];
    if (sec.ignored) {
      log::debug("{}: {}: {} section ignored", path_, sec.node, cg_ElementTypeName(sec.type));
      return;
    }
    if (faces_only_ && volume_type(sec.type)) {
      // Element-set BCs were checked against the section type already; nothing else to read.
      return;
    }
    const int S = section_index_[s];
    const long long count = static_cast<long long>(sec.end - sec.start + 1);
    const cgsize_t first = sec.start + static_cast<cgsize_t>(count * rank_ / size_);
    const cgsize_t last = sec.start + static_cast<cgsize_t>(count * (rank_ + 1) / size_) - 1;
    // In chunks, so that the raw connectivity buffer stays small next to the mesh.
    constexpr cgsize_t kChunk = 1 << 18;
    std::vector<cgsize_t> conn, offsets;
    if (volume_type(sec.type) || is_face_type(sec.type)) {
      int npe = 0;
      cg_npe(sec.type, &npe);
      cgsize_t data_size = 0;
      check_cgns(cg_ElementDataSize(fn_, header_.base, header_.zone, S, &data_size), path_, sec.node,
                 "cg_ElementDataSize");
      if (data_size != static_cast<cgsize_t>(count) * npe)
        throw error(sec.node,
                    fmt::format("{} elements of {} nodes need {} connectivity entries, the section has {}",
                                count, npe, count * npe, data_size));
      for (cgsize_t lo = first; lo <= last; lo += kChunk) {
        const cgsize_t hi = std::min<cgsize_t>(last, lo + kChunk - 1), n = hi - lo + 1;
        conn.resize(static_cast<std::size_t>(n * npe));
        check_cgns(cg_elements_partial_read(fn_, header_.base, header_.zone, S, lo, hi, conn.data(), nullptr),
                   path_, sec.node, "cg_elements_partial_read");
        for (cgsize_t e = 0; e < n; ++e) add_entity(sec.type, conn.data() + e * npe, npe, s, lo + e);
      }
      return;
    }
    // MIXED. The partial-read calls of this CGNS library (3.4) misread MIXED sections that do not
    // start at element 1 (cg_ElementPartialSize reads outside the offsets), so the ranges of the
    // section's ElementStartOffset and ElementConnectivity arrays are read through the library's
    // node-level interface instead.
    int cgio = 0;
    double root = 0, offsets_id = 0, conn_id = 0;
    check_cgns(cg_get_cgio(fn_, &cgio), path_, sec.node, "cg_get_cgio");
    check_cgns(cg_root_id(fn_, &root), path_, sec.node, "cg_root_id");
    const auto cgio_check = [&](int status, const std::string& node, const char* call) {
      if (status == CG_OK) return;
      char message[81] = {0};
      cgio_error_message(message);
      throw error(node, fmt::format("{} failed: {}", call, message));
    };
    const std::string offsets_node = sec.node + "/ElementStartOffset",
                      conn_node = sec.node + "/ElementConnectivity";
    cgio_check(cgio_get_node_id(cgio, root, offsets_node.c_str(), &offsets_id), offsets_node,
               "cgio_get_node_id");
    cgio_check(cgio_get_node_id(cgio, root, conn_node.c_str(), &conn_id), conn_node, "cgio_get_node_id");
    cgsize_t total = 0;
    {
      int dims = 0;
      cgsize_t len[12] = {0};
      cgio_check(cgio_get_dimensions(cgio, offsets_id, &dims, len), offsets_node, "cgio_get_dimensions");
      if (dims != 1 || len[0] != static_cast<cgsize_t>(count) + 1)
        throw error(offsets_node, fmt::format("{} offsets for {} elements", len[0], count));
      cgio_check(cgio_get_dimensions(cgio, conn_id, &dims, len), conn_node, "cgio_get_dimensions");
      if (dims != 1) throw error(conn_node, fmt::format("a {}-dimensional connectivity array", dims));
      total = len[0];
    }
    const char* type = sizeof(cgsize_t) == 4 ? "I4" : "I8";
    const auto read_range = [&](double id, const std::string& node, cgsize_t from, cgsize_t to,
                                cgsize_t* out) {
      const cgsize_t stride = 1, length = to - from + 1, one = 1;
      cgio_check(
          cgio_read_data_type(cgio, id, &from, &to, &stride, type, 1, &length, &one, &length, &stride, out),
          node, "cgio_read_data_type");
    };
    for (cgsize_t lo = first; lo <= last; lo += kChunk) {
      const cgsize_t hi = std::min<cgsize_t>(last, lo + kChunk - 1), n = hi - lo + 1;
      offsets.resize(static_cast<std::size_t>(n) + 1);
      read_range(offsets_id, offsets_node, lo - sec.start + 1, hi - sec.start + 2,
                 offsets.data());  // 1-based
      const cgsize_t base = offsets[0], words = offsets[n] - offsets[0];
      if (base < 0 || words <= 0 || offsets[n] > total)
        throw error(offsets_node,
                    fmt::format("elements {}..{} have the invalid offset range {}..{} (of {} entries)", lo,
                                hi, base, offsets[n], total));
      conn.resize(static_cast<std::size_t>(words));
      read_range(conn_id, conn_node, base + 1, offsets[n], conn.data());
      for (cgsize_t e = 0; e < n; ++e) {
        const cgsize_t a = offsets[e] - base, b = offsets[e + 1] - base;
        if (a < 0 || b > words || b <= a)
          throw error(sec.node, fmt::format("element {} has an invalid offset range {}..{}", lo + e, a, b));
        const auto sub = static_cast<CGNS_ENUMT(ElementType_t)>(conn[a]);
        if (is_ignored_type(sub)) {
          for (const auto& bc : bcs_)
            if (bc.element_set && bc.claims_element(lo + e))
              throw error(
                  bc.node,
                  fmt::format("refers to element {}, which is not a TRI_3 or QUAD_4 boundary face", lo + e));
          continue;
        }
        if (!volume_type(sub) && !is_face_type(sub))
          throw error(sec.node, fmt::format("element {} has the unsupported type {} (code {})", lo + e,
                                            cg_ElementTypeName(sub), static_cast<int>(conn[a])));
        add_entity(sub, conn.data() + a + 1, static_cast<int>(b - a - 1), s, lo + e);
      }
    }
  }

  void read_coordinates() {
    const GlobalIndex n = header_.num_vertices;
    part_.node_begin = mesh::node_block_begin(n, rank_, size_);
    const GlobalIndex end = mesh::node_block_begin(n, rank_ + 1, size_);
    const std::size_t count = static_cast<std::size_t>(end - part_.node_begin);
    part_.points.resize(count);
    if (count == 0) return;
    const cgsize_t rmin = static_cast<cgsize_t>(part_.node_begin + 1), rmax = static_cast<cgsize_t>(end);
    std::vector<double> c(count);
    const char* names[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
    for (int d = 0; d < 3; ++d) {
      check_cgns(cg_coord_read(fn_, header_.base, header_.zone, names[d], CGNS_ENUMV(RealDouble), &rmin,
                               &rmax, c.data()),
                 path_, header_.zone_path + "/GridCoordinates/" + names[d], "cg_coord_read");
      for (std::size_t i = 0; i < count; ++i) part_.points[i][d] = c[i];
    }
  }

  std::string path_;
  CgnsReadOptions options_;
  int rank_, size_;
  bool faces_only_;
  int fn_ = -1;
  ZoneHeader header_;
  std::vector<PartSection> sections_;
  std::vector<int> section_index_;  // CGNS section number of sections_[s]
  std::vector<BcRule> bcs_;
  mesh::MeshPart part_;
};

/// Throws the error of the lowest rank that failed on every rank (so each rank reports the same,
/// clear message), or returns when none did. Collective.
void throw_first_error(const Communicator& comm, const std::optional<Error>& mine) {
  int first = mine ? comm.rank() : std::numeric_limits<int>::max();
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, comm.raw());
  if (first == std::numeric_limits<int>::max()) return;
  std::string parts[3];
  if (comm.rank() == first)
    parts[0] = mine->where().file, parts[1] = mine->where().key, parts[2] = mine->message();
  for (auto& p : parts) {
    int n = static_cast<int>(p.size());
    MPI_Bcast(&n, 1, MPI_INT, first, comm.raw());
    p.resize(static_cast<std::size_t>(n));
    MPI_Bcast(p.data(), n, MPI_CHAR, first, comm.raw());
  }
  const std::string message =
      comm.size() > 1 ? fmt::format("{} (reading on rank {})", parts[2], first) : parts[2];
  throw Error(Location{parts[0], 0, parts[1]}, message);
}

}  // namespace

mesh::Mesh read_cgns_mesh(const std::string& path, const CgnsReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(Location{path, 0, ""}, "no such CGNS file");
  return ZoneReader(path, options).read();
}

mesh::MeshPart read_cgns_mesh_part(const std::string& path, const Communicator& comm,
                                   const CgnsReadOptions& options) {
  std::optional<Error> failure;
  PartReader reader(path, options, comm.rank(), comm.size(), false);
  try {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw Error(Location{path, 0, ""}, "no such CGNS file");
    reader.read_local();
  } catch (const Error& e) {
    failure = e;
  }
  throw_first_error(comm, failure);
  return reader.finish(comm);
}

std::optional<std::vector<std::string>> read_cgns_patch_names(const std::string& path,
                                                              const CgnsReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(Location{path, 0, ""}, "no such CGNS file");
  PartReader reader(path, options, 0, 1, true);
  reader.read_local();
  if (!reader.has_face_sections()) return std::nullopt;
  return reader.finish(Communicator::self()).patch_names;
}

}  // namespace vehaero::io
