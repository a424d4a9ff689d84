#include "vehaero/io/gather.hpp"

#include <mpi.h>

#include <algorithm>
#include <limits>
#include <string>
#include <utility>

#include "vehaero/core/error.hpp"

namespace vehaero::io {

std::vector<Real> gather_node_field(const mesh::DistributedMesh& dm, const Real* local_values, int components,
                                    int root) {
  const MPI_Comm comm = dm.comm.raw();
  const int size = dm.comm.size(), rank = dm.comm.rank();
  require(components >= 1, "gather_node_field: {} components", components);
  require(root >= 0 && root < size, "gather_node_field: root {} outside the communicator of {} ranks", root,
          size);
  // Checked on every rank (collective sum), so that all ranks throw together.
  const long long owned_total = dm.comm.sum(static_cast<long long>(dm.num_owned));
  require(owned_total == dm.num_global_nodes,
          "gather_node_field: the ranks own {} nodes, the global mesh has {}", owned_total,
          dm.num_global_nodes);

  const int n = dm.num_owned;
  std::vector<int> counts(rank == root ? size : 0), displs;
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm);
  if (rank == root) {
    displs.assign(static_cast<std::size_t>(size), 0);
    for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  }
  // Owned nodes are the local nodes [0, num_owned): send their global numbers and values.
  std::vector<GlobalIndex> ids(dm.local_to_global.begin(), dm.local_to_global.begin() + n), all_ids;
  if (rank == root) all_ids.resize(static_cast<std::size_t>(dm.num_global_nodes));
  MPI_Gatherv(ids.data(), n, MPI_INT64_T, all_ids.data(), counts.data(), displs.data(), MPI_INT64_T, root,
              comm);

  MPI_Datatype block;
  MPI_Type_contiguous(components, MPI_DOUBLE, &block);
  MPI_Type_commit(&block);
  std::vector<Real> received(rank == root ? all_ids.size() * components : 0);
  MPI_Gatherv(local_values, n, block, received.data(), counts.data(), displs.data(), block, root, comm);
  MPI_Type_free(&block);

  std::vector<Real> global;
  if (rank != root) return global;
  global.assign(received.size(), 0.0);
  std::vector<char> seen(all_ids.size(), 0);
  for (std::size_t k = 0; k < all_ids.size(); ++k) {
    const GlobalIndex g = all_ids[k];
    // Owned sets are disjoint by construction of distribute(); a violation is a bug upstream.
    require(g >= 0 && g < dm.num_global_nodes && !seen[g],
            "gather_node_field: global node {} owned twice or "
            "out of range",
            g);
    seen[g] = 1;
    for (int c = 0; c < components; ++c) global[g * components + c] = received[k * components + c];
  }
  return global;
}

namespace {

/// Entities (elements or faces) of the local mesh this rank contributes: those whose lowest owner
/// rank is this rank. Each as (global number, type code, node count, global nodes...).
template <typename Entity>
void pack_entities(const mesh::DistributedMesh& dm, Index count, Entity entity,
                   const std::vector<GlobalIndex>& ids, std::vector<GlobalIndex>& out) {
  const int rank = dm.comm.rank();
  for (Index k = 0; k < count; ++k) {
    const auto [code, nodes] = entity(k);
    int lowest = rank;
    for (Index v : nodes) lowest = std::min(lowest, dm.owner_rank[static_cast<std::size_t>(v)]);
    if (lowest != rank) continue;
    out.push_back(ids[static_cast<std::size_t>(k)]);
    out.push_back(code);
    out.push_back(nodes.size);
    for (Index v : nodes) out.push_back(dm.local_to_global[static_cast<std::size_t>(v)]);
  }
}

/// MPI_Gatherv of 64-bit integers to root.
std::vector<GlobalIndex> gather_ints(const std::vector<GlobalIndex>& mine, const mesh::DistributedMesh& dm,
                                     int root) {
  const int size = dm.comm.size(), rank = dm.comm.rank();
  const long long n = static_cast<long long>(mine.size());
  require(n <= std::numeric_limits<int>::max(), "gather_mesh: {} values on one rank", n);
  const int count = static_cast<int>(n);
  std::vector<int> counts(rank == root ? size : 0), displs(rank == root ? size : 0, 0);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, root, dm.comm.raw());
  long long total = 0;
  if (rank == root) {
    for (int r = 0; r < size; ++r) {
      displs[r] = static_cast<int>(total);
      total += counts[r];
    }
  }
  const int too_many = total > std::numeric_limits<int>::max() ? 1 : 0;
  require(!dm.comm.any(too_many), "gather_mesh: {} values to gather on rank {}", total, root);
  std::vector<GlobalIndex> all(static_cast<std::size_t>(total));
  MPI_Gatherv(mine.data(), count, MPI_INT64_T, all.data(), counts.data(), displs.data(), MPI_INT64_T, root,
              dm.comm.raw());
  return all;
}

}  // namespace

mesh::Mesh gather_mesh(const mesh::DistributedMesh& dm, int root) {
  const mesh::Mesh& local = dm.mesh;
  std::vector<Real> xyz(3 * static_cast<std::size_t>(dm.num_owned));
  for (Index l = 0; l < dm.num_owned; ++l)
    for (int d = 0; d < 3; ++d)
      xyz[3 * static_cast<std::size_t>(l) + d] = local.points[static_cast<std::size_t>(l)][d];
  const std::vector<Real> points = gather_node_field(dm, xyz.data(), 3, root);
  std::vector<GlobalIndex> elements, faces;
  pack_entities(
      dm, local.num_elements(),
      [&](Index e) {
        return std::pair<GlobalIndex, mesh::NodeList>(static_cast<GlobalIndex>(local.element_type(e)),
                                                      local.element(e));
      },
      dm.element_global, elements);
  pack_entities(
      dm, local.num_boundary_faces(),
      [&](Index f) {
        return std::pair<GlobalIndex, mesh::NodeList>(local.face_patch[static_cast<std::size_t>(f)],
                                                      local.boundary_face(f));
      },
      dm.face_global, faces);
  const std::vector<GlobalIndex> all_elements = gather_ints(elements, dm, root);
  const std::vector<GlobalIndex> all_faces = gather_ints(faces, dm, root);
  mesh::Mesh m;
  std::string problem;
  if (dm.comm.rank() == root) {
    m.patch_names = local.patch_names;
    m.points.resize(static_cast<std::size_t>(dm.num_global_nodes));
    for (std::size_t g = 0; g < m.points.size(); ++g)
      m.points[g] = Vec3(points[3 * g], points[3 * g + 1], points[3 * g + 2]);
    // Records in global order: (number, position in the gathered array).
    const auto index = [](const std::vector<GlobalIndex>& all) {
      std::vector<std::pair<GlobalIndex, std::size_t>> order;
      for (std::size_t k = 0; k < all.size(); k += 3 + static_cast<std::size_t>(all[k + 2]))
        order.emplace_back(all[k], k);
      std::sort(order.begin(), order.end());
      return order;
    };
    const auto elements_order = index(all_elements);
    for (std::size_t i = 0; i < elements_order.size() && problem.empty(); ++i) {
      if (elements_order[i].first != static_cast<GlobalIndex>(i)) {
        problem = fmt::format("gather_mesh: element {} is missing or gathered twice", i);
        break;
      }
      const std::size_t k = elements_order[i].second;
      Index nodes[8];
      for (GlobalIndex j = 0; j < all_elements[k + 2]; ++j)
        nodes[j] = static_cast<Index>(all_elements[k + 3 + j]);
      m.add_element(static_cast<mesh::ElementType>(all_elements[k + 1]), nodes,
                    static_cast<int>(all_elements[k + 2]));
    }
    const auto faces_order = index(all_faces);
    for (std::size_t i = 0; i < faces_order.size() && problem.empty(); ++i) {
      if (faces_order[i].first != static_cast<GlobalIndex>(i)) {
        problem = fmt::format("gather_mesh: boundary face {} is missing or gathered twice", i);
        break;
      }
      const std::size_t k = faces_order[i].second;
      Index nodes[4];
      for (GlobalIndex j = 0; j < all_faces[k + 2]; ++j) nodes[j] = static_cast<Index>(all_faces[k + 3 + j]);
      m.add_boundary_face(static_cast<int>(all_faces[k + 1]), nodes, static_cast<int>(all_faces[k + 2]));
    }
  }
  if (dm.comm.any(!problem.empty()))
    throw Error(problem.empty() ? std::string("gather_mesh: failed on the root (see its message)") : problem);
  return m;
}

}  // namespace vehaero::io
