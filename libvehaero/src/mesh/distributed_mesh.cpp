#include "vehaero/mesh/distributed_mesh.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

#include "vehaero/core/error.hpp"
#include "vehaero/mesh/halo_exchange.hpp"

namespace vehaero::mesh {

namespace {

// FNV-1a over raw bytes: a cheap fingerprint to check that every rank was given the same input.
struct Fingerprint {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  template <typename T>
  void add(const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    add(&n, sizeof n);
    if (!v.empty()) add(v.data(), v.size() * sizeof(T));
  }
};

/// Throws on every rank when `failed` holds on any; the message is this rank's own when it failed.
void agree(const Communicator& comm, bool failed, const std::string& message) {
  if (comm.any(failed))
    throw Error(failed ? message : "distribute: " + std::string("another rank failed (see its message)"));
}

// What a global node is to this rank.
enum NodeKind : std::uint8_t { kAbsent = 0, kOwned = 1, kEdgeGhost = 2, kElementOnly = 3 };

/// The local dual geometry of dm.mesh (numbered as the header says), trimmed to the edges and
/// patch nodes at owned nodes, with the owners' volumes at the ghosts. Collective; a rank whose
/// part of the mesh is faulty makes every rank throw.
void finish_local_geometry(DistributedMesh& dm) {
  std::string problem;
  try {
    dm.geometry = build_dual_geometry(dm.mesh);
  } catch (const Error& e) {
    problem = fmt::format("distribute: the local mesh of rank {} is invalid: {}", dm.comm.rank(), e.what());
  }
  agree(dm.comm, !problem.empty(), problem);
  // Keep the edges with an owned end: with owned nodes numbered first and edges sorted with [0] <
  // [1], they are the prefix with edges[e][0] < num_owned. Their dual faces are complete.
  DualGeometry& geo = dm.geometry;
  const auto owned_end = [&](const std::array<Index, 2>& e) { return e[0] < dm.num_owned; };
  const auto kept = std::partition_point(geo.edges.begin(), geo.edges.end(), owned_end) - geo.edges.begin();
  geo.edges.resize(kept);
  geo.edge_area.resize(kept);
  // Boundary patches: owned nodes only (ascending, so again a prefix).
  for (auto& p : geo.patches) {
    const auto k = std::lower_bound(p.nodes.begin(), p.nodes.end(), dm.num_owned) - p.nodes.begin();
    p.nodes.resize(k);
    p.area.resize(k);
  }
  // Ghost volumes are partial (their elements are not all here): copy the owners' complete ones.
  HaloExchange halo(dm);
  halo.update(geo.volume.data(), 1);
}

}  // namespace

DistributedMesh distribute(const Mesh& global, const std::vector<int>& part, const Communicator& comm) {
  const int rank = comm.rank(), size = comm.size();
  const Index N = global.num_nodes();

  // Input checks, agreed on by all ranks so that none is left waiting in a collective.
  std::string problem;
  if (static_cast<Index>(part.size()) != N) {
    problem = fmt::format("distribute: {} part numbers for a mesh of {} nodes", part.size(), N);
  } else {
    for (Index g = 0; g < N && problem.empty(); ++g)
      if (part[g] < 0 || part[g] >= size)
        problem = fmt::format("distribute: node {} is given to rank {}, but the communicator has {} ranks", g,
                              part[g], size);
  }
  if (problem.empty()) {
    try {
      check_node_indices(global);
    } catch (const Error& e) {
      problem = std::string("distribute: ") + e.what();
    }
  }
  agree(comm, !problem.empty(), problem);
  {
    Fingerprint fp;
    fp.add(part);
    fp.add(global.element_nodes);
    fp.add(global.element_types);
    fp.add(global.face_nodes);
    fp.add(global.face_patch);
    for (const Vec3& p : global.points) fp.add(p.data(), 3 * sizeof(Real));
    std::uint64_t lo = fp.h, hi = fp.h;
    MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_UINT64_T, MPI_MIN, comm.raw());
    MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_UINT64_T, MPI_MAX, comm.raw());
    require(lo == hi,
            "distribute: the ranks were given different global meshes or partitions (each rank must hold the "
            "same mesh and the same part numbers)");
  }

  DistributedMesh dm;
  dm.comm = comm;
  dm.num_global_nodes = N;

  // Elements touching an owned node, and what each node is to this rank.
  std::vector<NodeKind> kind(static_cast<std::size_t>(N), kAbsent);
  for (Index g = 0; g < N; ++g)
    if (part[g] == rank) kind[g] = kOwned;
  std::vector<Index> local_elements;
  for (Index e = 0; e < global.num_elements(); ++e) {
    const NodeList nodes = global.element(e);
    bool touches = false;
    for (Index v : nodes) touches = touches || kind[v] == kOwned;
    if (!touches) continue;
    local_elements.push_back(e);
    for (Index v : nodes)
      if (kind[v] == kAbsent) kind[v] = kElementOnly;
    const ElementTopology& t = topology(global.element_type(e));
    for (int le = 0; le < t.num_edges; ++le) {
      const Index a = nodes[t.edges[le].a], b = nodes[t.edges[le].b];
      if (kind[a] == kOwned && kind[b] != kOwned) kind[b] = kEdgeGhost;
      if (kind[b] == kOwned && kind[a] != kOwned) kind[a] = kEdgeGhost;
    }
  }

  // Local numbering: owned, edge ghosts, element-only nodes, each in ascending global number.
  std::vector<Index> global_to_local(static_cast<std::size_t>(N), -1);
  for (NodeKind k : {kOwned, kEdgeGhost, kElementOnly}) {
    for (Index g = 0; g < N; ++g) {
      if (kind[g] != k) continue;
      global_to_local[g] = static_cast<Index>(dm.local_to_global.size());
      dm.local_to_global.push_back(g);
    }
    if (k == kOwned) dm.num_owned = static_cast<Index>(dm.local_to_global.size());
    if (k == kEdgeGhost) dm.num_edge_ghosts = static_cast<Index>(dm.local_to_global.size()) - dm.num_owned;
  }
  const Index n = static_cast<Index>(dm.local_to_global.size());

  // Owner and the owner's local number of each local node: a node's number on its owner is its
  // rank among that owner's nodes in ascending global order (the owned block of the numbering).
  {
    std::vector<Index> index_on_owner(static_cast<std::size_t>(N));
    std::vector<Index> count(size, 0);
    for (Index g = 0; g < N; ++g) index_on_owner[g] = count[part[g]]++;
    dm.owner_rank.resize(n);
    dm.owner_index.resize(n);
    for (Index l = 0; l < n; ++l) {
      const GlobalIndex g = dm.local_to_global[l];
      dm.owner_rank[l] = part[g];
      dm.owner_index[l] = index_on_owner[g];
    }
  }

  // The local mesh.
  Mesh& m = dm.mesh;
  m.points.reserve(n);
  for (Index l = 0; l < n; ++l) m.points.push_back(global.points[dm.local_to_global[l]]);
  m.element_types.reserve(local_elements.size());
  m.element_offsets.reserve(local_elements.size() + 1);
  dm.element_global.reserve(local_elements.size());
  for (Index e : local_elements) {
    const NodeList nodes = global.element(e);
    Index local[8];
    for (int i = 0; i < nodes.size; ++i) local[i] = global_to_local[nodes[i]];
    m.add_element(global.element_type(e), local, nodes.size);
    dm.element_global.push_back(e);
  }
  m.patch_names = global.patch_names;
  for (Index f = 0; f < global.num_boundary_faces(); ++f) {
    const NodeList nodes = global.boundary_face(f);
    bool touches = false;
    for (Index v : nodes) touches = touches || kind[v] == kOwned;
    if (!touches) continue;
    // A face at an owned node belongs to an element at that node, so all its nodes are local.
    Index local[4];
    for (int i = 0; i < nodes.size; ++i) local[i] = global_to_local[nodes[i]];
    m.add_boundary_face(global.face_patch[f], local, nodes.size);
    dm.face_global.push_back(f);
  }

  finish_local_geometry(dm);
  return dm;
}

GlobalIndex node_block_begin(GlobalIndex num_nodes, int rank, int size) {
  // num_nodes * rank fits in 64 bits for any mesh a 32-bit local index can hold on a rank.
  return num_nodes * rank / size;
}

namespace {

/// The rank whose node block holds global node g.
int block_owner(GlobalIndex g, GlobalIndex num_nodes, int size) {
  int r = static_cast<int>(std::min<GlobalIndex>(size - 1, (g * size) / std::max<GlobalIndex>(num_nodes, 1)));
  while (r > 0 && node_block_begin(num_nodes, r, size) > g) --r;
  while (r + 1 < size && node_block_begin(num_nodes, r + 1, size) <= g) ++r;
  return r;
}

/// MPI_Alltoallv of trivially copyable records: `send` ordered by destination rank with
/// `send_counts` records per rank; returns the received records ordered by source rank, and their
/// counts per rank in `recv_counts`. Counts are in records (a contiguous MPI type of the record's
/// size), so a rank may send up to 2^31 records.
template <typename T>
std::vector<T> all_to_all(const std::vector<T>& send, const std::vector<int>& send_counts,
                          const Communicator& comm, std::vector<int>* recv_counts_out = nullptr) {
  const int size = comm.size();
  std::vector<int> recv_counts(size), sdispl(size, 0), rdispl(size, 0);
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm.raw());
  long long total = 0;
  for (int r = 0; r < size; ++r) {
    if (r > 0) sdispl[r] = sdispl[r - 1] + send_counts[r - 1];
    rdispl[r] = static_cast<int>(total);
    total += recv_counts[r];
  }
  require(total <= std::numeric_limits<int>::max(), "distribute: {} records to receive on one rank", total);
  std::vector<T> recv(static_cast<std::size_t>(total));
  MPI_Datatype type;
  MPI_Type_contiguous(static_cast<int>(sizeof(T)), MPI_BYTE, &type);
  MPI_Type_commit(&type);
  MPI_Alltoallv(send.data(), send_counts.data(), sdispl.data(), type, recv.data(), recv_counts.data(),
                rdispl.data(), type, comm.raw());
  MPI_Type_free(&type);
  if (recv_counts_out) *recv_counts_out = std::move(recv_counts);
  return recv;
}

/// Sorts records by destination (stable: the order within one destination is kept) and counts them.
template <typename T>
std::vector<int> order_by_destination(std::vector<T>& records, std::vector<int>& dest, int size) {
  std::vector<int> counts(size, 0);
  for (int d : dest) ++counts[d];
  std::vector<int> start(size, 0);
  for (int r = 1; r < size; ++r) start[r] = start[r - 1] + counts[r - 1];
  std::vector<T> sorted(records.size());
  for (std::size_t i = 0; i < records.size(); ++i) sorted[start[dest[i]]++] = records[i];
  records.swap(sorted);
  std::vector<int>().swap(dest);
  return counts;
}

template <typename T>
void release(std::vector<T>& v) {
  std::vector<T>().swap(v);
}

struct NodeRecord {
  GlobalIndex id;
  double x[3];
  std::int32_t owner;
  Index index_on_owner;
};

std::uint64_t edge_key(GlobalIndex a, GlobalIndex b) {
  return static_cast<std::uint64_t>(a) << 32 | static_cast<std::uint64_t>(b);
}

/// Sorts v[from, end) and drops its repeated values (from = 0: all of v, capacity released).
template <typename T>
void sort_unique_tail(std::vector<T>& v, std::size_t from) {
  std::sort(v.begin() + static_cast<std::ptrdiff_t>(from), v.end());
  v.erase(std::unique(v.begin() + static_cast<std::ptrdiff_t>(from), v.end()), v.end());
  if (from == 0) v.shrink_to_fit();
}

/// Sorts a handful of ints in place (std::sort on a small array trips GCC's -Warray-bounds).
void sort_small(int* a, int n) {
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && a[j - 1] > a[j]; --j) std::swap(a[j - 1], a[j]);
}

/// Position of g in the sorted vector v, or -1.
Index find_sorted(const std::vector<GlobalIndex>& v, GlobalIndex g) {
  const auto it = std::lower_bound(v.begin(), v.end(), g);
  return it != v.end() && *it == g ? static_cast<Index>(it - v.begin()) : -1;
}

/// One element or face of a MeshPart: its global number, a code (element type or patch), and its
/// nodes as positions in the sorted list of nodes the part uses.
struct EntityView {
  GlobalIndex id;
  GlobalIndex code;
  int count;
  const GlobalIndex* nodes;
};

/// Elements or faces received from the other ranks, as one stream of 64-bit words per entity
/// [global number, code, node count, global nodes...] (variable length: a tetrahedron takes 7
/// words, not the 11 of a hexahedron), indexed in ascending global number.
struct Entities {
  std::vector<GlobalIndex> words;
  std::vector<std::size_t> start;
  std::size_t size() const { return start.size(); }
  GlobalIndex id(std::size_t k) const { return words[start[k]]; }
  GlobalIndex code(std::size_t k) const { return words[start[k] + 1]; }
  int count(std::size_t k) const { return static_cast<int>(words[start[k] + 2]); }
  const GlobalIndex* nodes(std::size_t k) const { return words.data() + start[k] + 3; }
};

/// Sends each of the n entities that view(k) describes to every rank owning one of its nodes
/// (used_part[position] is the owner of node used[position]). Collective.
template <typename View>
Entities migrate_entities(Index n, View view, const std::vector<GlobalIndex>& used,
                          const std::vector<int>& used_part, const Communicator& comm) {
  const int size = comm.size();
  // The distinct owners of an entity's nodes.
  const auto owners = [&](const EntityView& v, int* parts) {
    for (int i = 0; i < v.count; ++i) parts[i] = used_part[static_cast<std::size_t>(v.nodes[i])];
    sort_small(parts, v.count);
    return static_cast<int>(std::unique(parts, parts + v.count) - parts);
  };
  std::vector<long long> words(size, 0);
  int parts[8];
  for (Index k = 0; k < n; ++k) {
    const EntityView v = view(k);
    const int np = owners(v, parts);
    for (int i = 0; i < np; ++i) words[parts[i]] += 3 + v.count;
  }
  std::vector<int> counts(size);
  std::vector<std::size_t> fill(size, 0);
  std::size_t total = 0;
  for (int r = 0; r < size; ++r) {
    require(words[r] <= std::numeric_limits<int>::max(), "distribute_parts: {} words to send to rank {}",
            words[r], r);
    counts[r] = static_cast<int>(words[r]);
    fill[r] = total;
    total += static_cast<std::size_t>(words[r]);
  }
  std::vector<GlobalIndex> out(total);
  for (Index k = 0; k < n; ++k) {
    const EntityView v = view(k);
    const int np = owners(v, parts);
    for (int i = 0; i < np; ++i) {
      std::size_t& at = fill[parts[i]];
      out[at++] = v.id;
      out[at++] = v.code;
      out[at++] = v.count;
      for (int j = 0; j < v.count; ++j) out[at++] = used[static_cast<std::size_t>(v.nodes[j])];
    }
  }
  Entities e;
  e.words = all_to_all(out, counts, comm);
  release(out);
  for (std::size_t at = 0; at < e.words.size(); at += 3 + static_cast<std::size_t>(e.words[at + 2]))
    e.start.push_back(at);
  std::sort(e.start.begin(), e.start.end(),
            [&](std::size_t a, std::size_t b) { return e.words[a] < e.words[b]; });
  return e;
}

}  // namespace

MeshPart slice_mesh(const Mesh& global, const Communicator& comm) {
  const int rank = comm.rank(), size = comm.size();
  MeshPart p;
  p.num_global_nodes = global.num_nodes();
  p.num_global_elements = global.num_elements();
  p.num_global_faces = global.num_boundary_faces();
  p.patch_names = global.patch_names;
  p.node_begin = node_block_begin(p.num_global_nodes, rank, size);
  const GlobalIndex node_end = node_block_begin(p.num_global_nodes, rank + 1, size);
  p.points.assign(global.points.begin() + p.node_begin, global.points.begin() + node_end);
  const GlobalIndex e0 = node_block_begin(p.num_global_elements, rank, size),
                    e1 = node_block_begin(p.num_global_elements, rank + 1, size);
  for (GlobalIndex e = e0; e < e1; ++e) {
    const NodeList nodes = global.element(static_cast<Index>(e));
    p.element_global.push_back(e);
    p.element_types.push_back(global.element_type(static_cast<Index>(e)));
    p.element_nodes.insert(p.element_nodes.end(), nodes.begin(), nodes.end());
    p.element_offsets.push_back(static_cast<Index>(p.element_nodes.size()));
  }
  const GlobalIndex f0 = node_block_begin(p.num_global_faces, rank, size),
                    f1 = node_block_begin(p.num_global_faces, rank + 1, size);
  for (GlobalIndex f = f0; f < f1; ++f) {
    const NodeList nodes = global.boundary_face(static_cast<Index>(f));
    p.face_global.push_back(f);
    p.face_patch.push_back(global.face_patch[static_cast<std::size_t>(f)]);
    p.face_nodes.insert(p.face_nodes.end(), nodes.begin(), nodes.end());
    p.face_offsets.push_back(static_cast<Index>(p.face_nodes.size()));
  }
  return p;
}

DistributedMesh distribute_parts(MeshPart part, const Communicator& comm, const PartitionOptions& options) {
  const int rank = comm.rank(), size = comm.size();
  const GlobalIndex N = part.num_global_nodes;

  // Input checks, agreed on by all ranks.
  std::string problem;
  {
    long long n_lo = N, n_hi = N, p_lo = static_cast<long long>(part.patch_names.size()), p_hi = p_lo;
    MPI_Allreduce(MPI_IN_PLACE, &n_lo, 1, MPI_LONG_LONG, MPI_MIN, comm.raw());
    MPI_Allreduce(MPI_IN_PLACE, &n_hi, 1, MPI_LONG_LONG, MPI_MAX, comm.raw());
    MPI_Allreduce(MPI_IN_PLACE, &p_lo, 1, MPI_LONG_LONG, MPI_MIN, comm.raw());
    MPI_Allreduce(MPI_IN_PLACE, &p_hi, 1, MPI_LONG_LONG, MPI_MAX, comm.raw());
    if (n_lo != n_hi || p_lo != p_hi)
      problem = "distribute_parts: the ranks' parts disagree on the number of nodes or patches";
    else if (N <= 0 || N > std::numeric_limits<Index>::max())
      problem = fmt::format("distribute_parts: {} global nodes (expected 1 .. {})", N,
                            std::numeric_limits<Index>::max());
    else if (part.node_begin != node_block_begin(N, rank, size) ||
             part.node_begin + static_cast<GlobalIndex>(part.points.size()) !=
                 node_block_begin(N, rank + 1, size))
      problem = fmt::format("distribute_parts: rank {} holds nodes {}..{}, expected the block {}..{}", rank,
                            part.node_begin, part.node_begin + static_cast<GlobalIndex>(part.points.size()),
                            node_block_begin(N, rank, size), node_block_begin(N, rank + 1, size));
    else if (part.element_offsets.size() != part.element_types.size() + 1 ||
             part.element_global.size() != part.element_types.size() ||
             part.face_offsets.size() != part.face_patch.size() + 1 ||
             part.face_global.size() != part.face_patch.size())
      problem = "distribute_parts: the element or face arrays of the part have inconsistent sizes";
    for (Index e = 0; e < part.num_elements() && problem.empty(); ++e) {
      const int count = part.element_offsets[e + 1] - part.element_offsets[e];
      if (count != num_nodes(part.element_types[e]))
        problem = fmt::format("distribute_parts: element {} of type {} has {} nodes", part.element_global[e],
                              name(part.element_types[e]), count);
    }
    for (GlobalIndex g : part.element_nodes)
      if (problem.empty() && (g < 0 || g >= N))
        problem =
            fmt::format("distribute_parts: an element refers to node {}, the mesh has nodes 0..{}", g, N - 1);
    for (Index f = 0; f < part.num_faces() && problem.empty(); ++f) {
      const int count = part.face_offsets[f + 1] - part.face_offsets[f];
      if (count != 3 && count != 4)
        problem = fmt::format("distribute_parts: boundary face {} has {} nodes", part.face_global[f], count);
      else if (part.face_patch[f] < 0 || part.face_patch[f] >= static_cast<int>(part.patch_names.size()))
        problem = fmt::format("distribute_parts: boundary face {} is on patch {} of {}", part.face_global[f],
                              part.face_patch[f], part.patch_names.size());
    }
    for (GlobalIndex g : part.face_nodes)
      if (problem.empty() && (g < 0 || g >= N))
        problem = fmt::format("distribute_parts: a boundary face refers to node {}, the mesh has nodes 0..{}",
                              g, N - 1);
  }
  agree(comm, !problem.empty(), problem);

  const GlobalIndex node_begin = part.node_begin;
  const Index block_size = static_cast<Index>(part.points.size());
  const auto owner_of = [&](GlobalIndex g) { return block_owner(g, N, size); };

  // 1. The node graph by rows of the node blocks: every element edge, sent to the block owners of
  //    both ends, de-duplicated there.
  std::vector<int> block_part;
  {
    // An edge as one 64-bit key (a << 32 | b; node numbers fit in 31 bits), de-duplicated chunk by
    // chunk as it is collected (neighbouring elements share edges), so that the list stays near
    // the number of distinct edges.
    std::vector<std::uint64_t> pairs;
    std::size_t sorted_upto = 0;
    for (Index e = 0; e < part.num_elements(); ++e) {
      const ElementTopology& t = topology(part.element_types[e]);
      const GlobalIndex* nodes = part.element_nodes.data() + part.element_offsets[e];
      for (int le = 0; le < t.num_edges; ++le) {
        const GlobalIndex a = nodes[t.edges[le].a], b = nodes[t.edges[le].b];
        if (a != b) pairs.push_back(edge_key(std::min(a, b), std::max(a, b)));
      }
      if (pairs.size() - sorted_upto > (std::size_t{1} << 20)) {
        sort_unique_tail(pairs, sorted_upto);
        sorted_upto = pairs.size();
      }
    }
    sort_unique_tail(pairs, 0);
    std::vector<std::uint64_t> directed;
    directed.reserve(2 * pairs.size());
    std::vector<int> dest;
    dest.reserve(2 * pairs.size());
    for (std::uint64_t k : pairs) {
      const GlobalIndex a = static_cast<GlobalIndex>(k >> 32), b = static_cast<GlobalIndex>(k & 0xffffffffu);
      directed.push_back(k);
      dest.push_back(owner_of(a));
      directed.push_back(edge_key(b, a));
      dest.push_back(owner_of(b));
    }
    release(pairs);
    const std::vector<int> counts = order_by_destination(directed, dest, size);
    std::vector<std::uint64_t> rows = all_to_all(directed, counts, comm);
    release(directed);
    sort_unique_tail(rows, 0);
    std::vector<GlobalIndex> offsets(static_cast<std::size_t>(block_size) + 1, 0), adjacency(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      ++offsets[static_cast<std::size_t>(static_cast<GlobalIndex>(rows[k] >> 32) - node_begin) + 1];
      adjacency[k] = static_cast<GlobalIndex>(rows[k] & 0xffffffffu);
    }
    release(rows);
    for (Index i = 0; i < block_size; ++i) offsets[i + 1] += offsets[i];
    // 2. The parallel partition of the node blocks.
    block_part = partition_nodes_distributed(N, node_begin, offsets, adjacency, size, comm, options);
  }

  // 3. The owners' local numbers: a node's number on its owner is its rank among the owner's nodes
  //    in ascending global order = (that owner's nodes in lower blocks) + (those before it here).
  std::vector<Index> block_index(static_cast<std::size_t>(block_size));
  {
    std::vector<long long> count(size, 0), before(size, 0);
    for (int p : block_part) ++count[p];
    MPI_Exscan(count.data(), before.data(), size, MPI_LONG_LONG, MPI_SUM, comm.raw());
    if (rank == 0) std::fill(before.begin(), before.end(), 0);
    for (Index i = 0; i < block_size; ++i) block_index[i] = static_cast<Index>(before[block_part[i]]++);
  }

  // 4. The part of every node that this rank's elements and faces use, from the block owners.
  std::vector<GlobalIndex> used;
  {
    std::size_t sorted_upto = 0;
    for (const std::vector<GlobalIndex>* list : {&part.element_nodes, &part.face_nodes})
      for (GlobalIndex g : *list) {
        used.push_back(g);
        if (used.size() - sorted_upto > (std::size_t{1} << 20)) {
          sort_unique_tail(used, sorted_upto);
          sorted_upto = used.size();
        }
      }
    sort_unique_tail(used, 0);
  }
  std::vector<int> used_part;
  {
    std::vector<int> counts(size, 0);
    for (GlobalIndex g : used) ++counts[owner_of(g)];  // `used` is sorted, so already by destination
    std::vector<int> recv_counts;
    const std::vector<GlobalIndex> asked = all_to_all(used, counts, comm, &recv_counts);
    std::vector<int> answer(asked.size());
    for (std::size_t k = 0; k < asked.size(); ++k)
      answer[k] = block_part[static_cast<std::size_t>(asked[k] - node_begin)];
    used_part = all_to_all(answer, recv_counts, comm);
  }
  // Node numbers of the elements and faces replaced by their positions in `used` (one search each).
  for (std::vector<GlobalIndex>* list : {&part.element_nodes, &part.face_nodes})
    for (GlobalIndex& g : *list) g = find_sorted(used, g);

  // 5. Every element and face to each rank that owns one of its nodes.
  Entities elements = migrate_entities(
      part.num_elements(),
      [&](Index e) {
        return EntityView{part.element_global[e], static_cast<GlobalIndex>(part.element_types[e]),
                          part.element_offsets[e + 1] - part.element_offsets[e],
                          part.element_nodes.data() + part.element_offsets[e]};
      },
      used, used_part, comm);
  release(part.element_global);
  release(part.element_types);
  release(part.element_offsets);
  release(part.element_nodes);
  Entities faces = migrate_entities(
      part.num_faces(),
      [&](Index f) {
        return EntityView{part.face_global[f], static_cast<GlobalIndex>(part.face_patch[f]),
                          part.face_offsets[f + 1] - part.face_offsets[f],
                          part.face_nodes.data() + part.face_offsets[f]};
      },
      used, used_part, comm);
  release(part.face_global);
  release(part.face_patch);
  release(part.face_offsets);
  release(part.face_nodes);
  release(used);
  release(used_part);

  // 6. The owned nodes with their coordinates, from the block owners (ascending global order: the
  //    blocks ascend by rank, and so do the nodes within one).
  std::vector<NodeRecord> owned;
  {
    std::vector<NodeRecord> out(static_cast<std::size_t>(block_size));
    std::vector<int> dest(static_cast<std::size_t>(block_size));
    for (Index i = 0; i < block_size; ++i) {
      const Vec3& x = part.points[static_cast<std::size_t>(i)];
      out[i] = NodeRecord{node_begin + i, {x[0], x[1], x[2]}, block_part[i], block_index[i]};
      dest[i] = block_part[i];
    }
    const std::vector<int> counts = order_by_destination(out, dest, size);
    owned = all_to_all(out, counts, comm);
  }
  std::vector<GlobalIndex> owned_ids(owned.size());
  for (std::size_t k = 0; k < owned.size(); ++k) owned_ids[k] = owned[k].id;

  // 7. The other nodes of the local elements: edge ghosts (joined to an owned node by an element
  //    edge) and element-only nodes.
  std::vector<std::pair<GlobalIndex, NodeKind>> others;
  for (std::size_t e = 0; e < elements.size(); ++e) {
    const ElementTopology& t = topology(static_cast<ElementType>(elements.code(e)));
    const int count = elements.count(e);
    const GlobalIndex* nodes = elements.nodes(e);
    bool is_owned[8];
    for (int i = 0; i < count; ++i) is_owned[i] = find_sorted(owned_ids, nodes[i]) >= 0;
    NodeKind k[8];
    for (int i = 0; i < count; ++i) k[i] = kElementOnly;
    for (int le = 0; le < t.num_edges; ++le) {
      const int a = t.edges[le].a, b = t.edges[le].b;
      if (is_owned[a] && !is_owned[b]) k[b] = kEdgeGhost;
      if (is_owned[b] && !is_owned[a]) k[a] = kEdgeGhost;
    }
    for (int i = 0; i < count; ++i)
      if (!is_owned[i]) others.emplace_back(nodes[i], k[i]);
  }
  std::sort(others.begin(), others.end());  // per node, kEdgeGhost (2) before kElementOnly (3)
  others.erase(std::unique(others.begin(), others.end(),
                           [](const auto& a, const auto& b) { return a.first == b.first; }),
               others.end());

  // 8. Their coordinates, owners and owners' numbers, from the block owners.
  std::vector<NodeRecord> remote;
  {
    std::vector<GlobalIndex> ask(others.size());
    for (std::size_t k = 0; k < others.size(); ++k) ask[k] = others[k].first;
    std::vector<int> counts(size, 0);
    for (GlobalIndex g : ask) ++counts[owner_of(g)];  // sorted, so by destination
    std::vector<int> recv_counts;
    const std::vector<GlobalIndex> asked = all_to_all(ask, counts, comm, &recv_counts);
    std::vector<NodeRecord> answer(asked.size());
    for (std::size_t k = 0; k < asked.size(); ++k) {
      const std::size_t i = static_cast<std::size_t>(asked[k] - node_begin);
      const Vec3& x = part.points[i];
      answer[k] = NodeRecord{asked[k], {x[0], x[1], x[2]}, block_part[i], block_index[i]};
    }
    remote = all_to_all(answer, recv_counts, comm);  // in the order of `ask` (ascending)
  }
  release(part.points);
  release(block_part);
  release(block_index);

  // 9. The local numbering: owned, edge ghosts, element-only nodes, each ascending.
  DistributedMesh dm;
  dm.comm = comm;
  dm.num_global_nodes = N;
  dm.num_owned = static_cast<Index>(owned.size());
  std::vector<std::pair<GlobalIndex, Index>> to_local;  // (global, local), sorted by global
  const auto add_node = [&](const NodeRecord& r) {
    to_local.emplace_back(r.id, static_cast<Index>(dm.local_to_global.size()));
    dm.local_to_global.push_back(r.id);
    dm.owner_rank.push_back(r.owner);
    dm.owner_index.push_back(r.index_on_owner);
    dm.mesh.points.emplace_back(r.x[0], r.x[1], r.x[2]);
  };
  for (const NodeRecord& r : owned) add_node(r);
  release(owned);
  release(owned_ids);
  for (NodeKind kind : {kEdgeGhost, kElementOnly}) {
    for (std::size_t k = 0; k < others.size(); ++k)
      if (others[k].second == kind) add_node(remote[k]);
    if (kind == kEdgeGhost) dm.num_edge_ghosts = static_cast<Index>(dm.local_to_global.size()) - dm.num_owned;
  }
  release(others);
  release(remote);
  std::sort(to_local.begin(), to_local.end());
  const auto local_of = [&](GlobalIndex g) -> Index {
    const auto it = std::lower_bound(to_local.begin(), to_local.end(), std::make_pair(g, Index{-1}));
    return it != to_local.end() && it->first == g ? it->second : -1;
  };

  // 10. The local mesh: elements and faces in ascending global number, as distribute() orders them.
  Mesh& m = dm.mesh;
  m.patch_names = part.patch_names;
  m.element_types.reserve(elements.size());
  m.element_offsets.reserve(elements.size() + 1);
  dm.element_global.reserve(elements.size());
  for (std::size_t e = 0; e < elements.size(); ++e) {
    Index local[8];
    for (int i = 0; i < elements.count(e); ++i) local[i] = local_of(elements.nodes(e)[i]);
    m.add_element(static_cast<ElementType>(elements.code(e)), local, elements.count(e));
    dm.element_global.push_back(elements.id(e));
  }
  release(elements.words);
  release(elements.start);
  problem.clear();
  for (std::size_t f = 0; f < faces.size(); ++f) {
    Index local[4];
    const int count = faces.count(f);
    for (int i = 0; i < count; ++i) local[i] = local_of(faces.nodes(f)[i]);
    if (std::any_of(local, local + count, [](Index l) { return l < 0; })) {
      problem = fmt::format(
          "distribute_parts: boundary face {} has a node that is in no element at the nodes of rank {} (a "
          "face "
          "that belongs to no element of the mesh)",
          faces.id(f), rank);
      break;
    }
    m.add_boundary_face(static_cast<int>(faces.code(f)), local, count);
    dm.face_global.push_back(faces.id(f));
  }
  release(faces.words);
  release(faces.start);
  agree(comm, !problem.empty(), problem);

  finish_local_geometry(dm);
  return dm;
}

}  // namespace vehaero::mesh
