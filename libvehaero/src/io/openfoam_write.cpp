#include "vehaero/io/openfoam.hpp"

#include <algorithm>
#include <array>
#include <iomanip>
#include <limits>
#include <numeric>
#include <sstream>

#include <fmt/format.h>

#include "vehaero/core/atomic_file.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/mesh/element.hpp"

namespace vehaero::io {
namespace {

using FaceKey = std::array<Index, 4>;  // the face's nodes sorted, a triangle padded with -1

FaceKey key_of(const std::vector<Index>& nodes) {
  FaceKey k{-1, -1, -1, -1};
  const std::size_t n = nodes.size();
  for (std::size_t i = 0; i < n; ++i) {  // insertion sort of 3 or 4 labels
    std::size_t j = i;
    for (; j > 0 && k[j - 1] > nodes[i]; --j) k[j] = k[j - 1];
    k[j] = nodes[i];
  }
  return k;
}

struct ElementFace {
  FaceKey key;
  Index element;
  std::vector<Index> nodes;  // outward from `element`
};

std::string nodes_text(const std::vector<Index>& nodes) {
  std::string s;
  for (const Index n : nodes) s += (s.empty() ? "" : " ") + std::to_string(n);
  return s;
}

void write_header(std::ostream& out, const char* cls, const char* object, const std::string& note = {}) {
  out << "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       " << cls << ";\n";
  if (!note.empty()) out << "    note        \"" << note << "\";\n";
  out << "    location    \"constant/polyMesh\";\n    object      " << object << ";\n}\n\n";
}

void write_labels(const std::filesystem::path& path, const char* object, const std::vector<Index>& labels,
                  const std::string& note) {
  AtomicFile file(path.string());
  auto& out = file.stream();
  write_header(out, "labelList", object, note);
  out << labels.size() << "\n(\n";
  for (const Index l : labels) out << l << '\n';
  out << ")\n";
  file.commit();
}

}  // namespace

PolyMeshFaces build_polymesh_faces(const mesh::Mesh& mesh) {
  std::vector<ElementFace> all;
  for (Index e = 0; e < mesh.num_elements(); ++e) {
    const auto& topo = mesh::topology(mesh.element_type(e));
    const auto nodes = mesh.element(e);
    for (int f = 0; f < topo.num_faces; ++f) {
      ElementFace face{{}, e, {}};
      for (int i = 0; i < topo.faces[f].size; ++i) face.nodes.push_back(nodes[topo.faces[f].nodes[i]]);
      face.key = key_of(face.nodes);
      all.push_back(std::move(face));
    }
  }
  std::sort(all.begin(), all.end(), [](const ElementFace& a, const ElementFace& b) {
    return a.key != b.key ? a.key < b.key : a.element < b.element;
  });

  // The patch of every boundary face of the mesh, by its key.
  std::vector<std::pair<FaceKey, Index>> patch_faces;  // (key, boundary face index)
  for (Index f = 0; f < mesh.num_boundary_faces(); ++f) {
    const auto nodes = mesh.boundary_face(f);
    patch_faces.emplace_back(key_of(std::vector<Index>(nodes.begin(), nodes.end())), f);
  }
  std::sort(patch_faces.begin(), patch_faces.end());
  for (std::size_t i = 1; i < patch_faces.size(); ++i)
    if (patch_faces[i].first == patch_faces[i - 1].first)
      throw Error(fmt::format("polyMesh: boundary faces {} and {} have the same nodes",
                              patch_faces[i - 1].second, patch_faces[i].second));
  const auto patch_face_of = [&](const FaceKey& k) -> Index {
    const auto it = std::lower_bound(patch_faces.begin(), patch_faces.end(), std::make_pair(k, Index(-1)));
    return it != patch_faces.end() && it->first == k ? it->second : -1;
  };

  struct Internal {
    Index owner, neighbour;
    const std::vector<Index>* nodes;
  };
  std::vector<Internal> internal;
  std::vector<std::vector<const ElementFace*>> on_patch(static_cast<std::size_t>(mesh.num_patches()));
  std::vector<char> matched(static_cast<std::size_t>(mesh.num_boundary_faces()), 0);
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i + 1;
    while (j < all.size() && all[j].key == all[i].key) ++j;
    if (j - i > 2)
      throw Error(fmt::format("polyMesh: the face with nodes ({}) belongs to {} elements (at most 2)",
                              nodes_text(all[i].nodes), j - i));
    if (j - i == 2) {
      if (patch_face_of(all[i].key) >= 0)
        throw Error(fmt::format("polyMesh: boundary face {} (nodes {}) lies between elements {} and {}",
                                patch_face_of(all[i].key), nodes_text(all[i].nodes), all[i].element,
                                all[i + 1].element));
      // The smaller element owns the face; its outward face points to the neighbour.
      internal.push_back({all[i].element, all[i + 1].element, &all[i].nodes});
    } else {
      const Index f = patch_face_of(all[i].key);
      if (f < 0)
        throw Error(fmt::format("polyMesh: face ({}) of element {} has no neighbour and lies on no patch",
                                nodes_text(all[i].nodes), all[i].element));
      matched[static_cast<std::size_t>(f)] = 1;
      on_patch[static_cast<std::size_t>(mesh.face_patch[static_cast<std::size_t>(f)])].push_back(&all[i]);
    }
    i = j;
  }
  for (Index f = 0; f < mesh.num_boundary_faces(); ++f)
    if (!matched[static_cast<std::size_t>(f)]) {
      const auto nodes = mesh.boundary_face(f);
      throw Error(fmt::format(
          "polyMesh: boundary face {} (nodes {}) of patch '{}' is no element's face", f,
          nodes_text(std::vector<Index>(nodes.begin(), nodes.end())),
          mesh.patch_names[static_cast<std::size_t>(mesh.face_patch[static_cast<std::size_t>(f)])]));
    }

  // Upper-triangular order: by owner, then by neighbour (the sort above was by nodes).
  std::stable_sort(internal.begin(), internal.end(), [](const Internal& a, const Internal& b) {
    return a.owner != b.owner ? a.owner < b.owner : a.neighbour < b.neighbour;
  });
  PolyMeshFaces out;
  for (const auto& f : internal) {
    out.faces.push_back(*f.nodes);
    out.owner.push_back(f.owner);
    out.neighbour.push_back(f.neighbour);
  }
  for (auto& faces : on_patch) {
    std::stable_sort(faces.begin(), faces.end(),
                     [](const ElementFace* a, const ElementFace* b) { return a->element < b->element; });
    out.patch_start.push_back(static_cast<Index>(out.faces.size()));
    out.patch_size.push_back(static_cast<Index>(faces.size()));
    for (const auto* f : faces) {
      out.faces.push_back(f->nodes);
      out.owner.push_back(f->element);
    }
  }
  return out;
}

void write_openfoam_polymesh(const mesh::Mesh& mesh, const std::filesystem::path& case_dir,
                             const OpenFoamOptions& options) {
  for (const auto& [patch, type] : options.patch_types)
    if (mesh.find_patch(patch) < 0)
      throw Error(fmt::format("polyMesh: patch type for unknown patch '{}'", patch));
  const auto faces = build_polymesh_faces(mesh);  // every check before the first file
  const auto dir = case_dir / "constant" / "polyMesh";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("polyMesh: cannot create {}: {}", dir.string(), ec.message()));

  {
    AtomicFile file((dir / "points").string());
    auto& out = file.stream();
    write_header(out, "vectorField", "points");
    out << std::setprecision(std::numeric_limits<double>::max_digits10);
    out << mesh.points.size() << "\n(\n";
    for (const auto& p : mesh.points) out << '(' << p[0] << ' ' << p[1] << ' ' << p[2] << ")\n";
    out << ")\n";
    file.commit();
  }
  {
    AtomicFile file((dir / "faces").string());
    auto& out = file.stream();
    write_header(out, "faceList", "faces");
    out << faces.faces.size() << "\n(\n";
    for (const auto& f : faces.faces) out << f.size() << '(' << nodes_text(f) << ")\n";
    out << ")\n";
    file.commit();
  }
  const std::string note =
      fmt::format("nPoints:{}  nCells:{}  nFaces:{}  nInternalFaces:{}", mesh.num_nodes(),
                  mesh.num_elements(), faces.faces.size(), faces.num_internal());
  write_labels(dir / "owner", "owner", faces.owner, note);
  write_labels(dir / "neighbour", "neighbour", faces.neighbour, note);
  {
    AtomicFile file((dir / "boundary").string());
    auto& out = file.stream();
    write_header(out, "polyBoundaryMesh", "boundary");
    out << mesh.num_patches() << "\n(\n";
    for (int p = 0; p < mesh.num_patches(); ++p) {
      const auto& name = mesh.patch_names[static_cast<std::size_t>(p)];
      const auto it = options.patch_types.find(name);
      out << "    " << name << "\n    {\n        type            "
          << (it == options.patch_types.end() ? "patch" : it->second) << ";\n        nFaces          "
          << faces.patch_size[static_cast<std::size_t>(p)] << ";\n        startFace       "
          << faces.patch_start[static_cast<std::size_t>(p)] << ";\n    }\n";
    }
    out << ")\n";
    file.commit();
  }
}

}  // namespace vehaero::io
