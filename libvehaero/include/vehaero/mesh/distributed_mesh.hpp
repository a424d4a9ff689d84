#pragma once
// One rank's share of a node-partitioned mesh: the owned nodes, the ghost nodes around them, the
// elements and boundary faces needed for the complete dual geometry of the owned nodes, and the
// local-to-global numbering.
//
// Current design (and its limit): two builders fill the same layout. distribute() cuts the local
// mesh out of a global mesh every rank holds (plus O(global nodes) work arrays): memory per rank is
// that of the global mesh. distribute_parts() starts from a MeshPart per rank (a block of nodes and
// some elements and faces: io::read_cgns_mesh_part() reads one from a CGNS file, slice_mesh() cuts
// one from a generator's mesh, which is then freed), partitions the distributed node graph in
// parallel and migrates nodes, elements and faces to their owners (MPI_Alltoallv): no rank holds
// the global mesh, and memory per rank is its share of the mesh plus the records in flight.
// vehaero-flow uses distribute_parts() on several ranks. What remains global: a rank-0 writer of
// fields (io::gather_mesh gathers the mesh there while the file's mesh is written), and a
// whole-mesh renumbering (RCM) of a mesh read in parts is not done (the file's numbering is kept).

// Local node numbering: [0, num_owned) the owned nodes in ascending global number; then
// [num_owned, num_owned + num_edge_ghosts) the ghosts, the nodes of other ranks joined to an owned
// node by a mesh edge, ascending global number; then the remaining nodes of the local elements
// (nodes across a face or cell diagonal from an owned node, e.g. in hexahedra), which no edge loop
// reads but the local element geometry needs, ascending global number. HaloExchange refreshes all
// non-owned nodes (both groups).
//
// Local elements: every element with at least one owned node; local boundary faces: every boundary
// face with at least one owned node. So everything around an owned node is present, and the dual
// volume, boundary area vectors and the dual-face area vector of every edge at an owned node are
// complete, equal to those of the global mesh up to the order of floating-point sums.
//
// Assembly rule for edge loops (no reverse communication needed): the local geometry holds exactly
// the edges with at least one owned end, an edge between two ranks is present on both; a loop over
// the local edges computes each edge's flux and adds it to both ends; the results at owned nodes
// are complete (each owned node receives all its edges), those at ghosts are partial and discarded
// (the next HaloExchange::update overwrites them). Elements shared between ranks are likewise
// present on each rank that owns one of their nodes.
#include <vector>

#include "vehaero/core/parallel.hpp"
#include "vehaero/core/types.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/mesh.hpp"
#include "vehaero/mesh/partition.hpp"

namespace vehaero::mesh {

struct DistributedMesh {
  /// The local mesh in local node numbers; patch_names (and patch indices) as in the global mesh.
  Mesh mesh;
  /// Dual geometry of the local mesh: volume is valid for every local node (ghost volumes are
  /// copied from their owners); edges are those with at least one owned end (edges[e][0] <
  /// num_owned), in local numbers, sorted, area from edges[e][0] to edges[e][1]; each patch lists
  /// its owned nodes only.
  DualGeometry geometry;
  Index num_owned = 0;
  Index num_edge_ghosts = 0;  ///< ghosts joined to an owned node by an edge (see the numbering above)
  GlobalIndex num_global_nodes = 0;
  std::vector<GlobalIndex> local_to_global;  ///< per local node
  std::vector<int> owner_rank;               ///< per local node (this rank for owned nodes)
  std::vector<Index> owner_index;            ///< per local node: its local number on its owner
  std::vector<GlobalIndex> element_global;   ///< global number of each local element
  std::vector<GlobalIndex> face_global;      ///< global number of each local boundary face
  Communicator comm;

  Index num_nodes() const { return mesh.num_nodes(); }
  Index num_ghosts() const { return num_nodes() - num_owned; }
  bool is_owned(Index local) const { return local < num_owned; }
};

/// Cuts this rank's DistributedMesh out of `global` (identical on every rank) with `part` (one
/// entry per global node, the owning rank in [0, comm.size()); identical on every rank, e.g. from
/// partition_nodes(build_dual_geometry(global), comm.size())). Collective over comm. Throws
/// vehaero::Error (on every rank) when `part` has the wrong size, a rank outside the communicator,
/// or differs between ranks, and when build_dual_geometry rejects the local mesh.
DistributedMesh distribute(const Mesh& global, const std::vector<int>& part, const Communicator& comm);

/// One rank's slice of a global mesh that no rank holds whole: a contiguous block of the global
/// nodes with their coordinates, and some of the elements and boundary faces (any subset, each
/// element and face on exactly one rank), in global 0-based node numbers. What a distributed
/// reader (io::read_cgns_mesh_part) or slice_mesh() gives to distribute_parts().
struct MeshPart {
  GlobalIndex num_global_nodes = 0;
  GlobalIndex num_global_elements = 0;
  GlobalIndex num_global_faces = 0;
  /// This rank's nodes are [node_begin, node_begin + points.size()); the blocks must be those of
  /// node_block_begin() (ascending in rank order, covering all nodes).
  GlobalIndex node_begin = 0;
  std::vector<Vec3> points;
  // Elements in compressed rows (as Mesh), with their global numbers and global node numbers.
  std::vector<GlobalIndex> element_global;
  std::vector<ElementType> element_types;
  std::vector<Index> element_offsets{0};
  std::vector<GlobalIndex> element_nodes;
  // Boundary faces likewise; face_patch indexes patch_names (the same on every rank).
  std::vector<GlobalIndex> face_global;
  std::vector<int> face_patch;
  std::vector<Index> face_offsets{0};
  std::vector<GlobalIndex> face_nodes;
  std::vector<std::string> patch_names;

  Index num_elements() const { return static_cast<Index>(element_types.size()); }
  Index num_faces() const { return static_cast<Index>(face_patch.size()); }
};

/// First global node of `rank`'s block when `num_nodes` nodes are split into `size` contiguous
/// blocks of near-equal length: floor(num_nodes * rank / size).
GlobalIndex node_block_begin(GlobalIndex num_nodes, int rank, int size);

/// This rank's MeshPart of a global mesh held by every rank (a generator's output): the node
/// block of node_block_begin() and the elements and faces of the same contiguous split of their
/// numbers. The caller may free `global` afterwards; distribute_parts() then no longer needs it.
MeshPart slice_mesh(const Mesh& global, const Communicator& comm);

/// Builds this rank's DistributedMesh from the parts of all ranks, without any rank holding the
/// global mesh: the node graph (one vertex per node, one edge per element edge) is partitioned in
/// parallel (PT-Scotch on the distributed graph, partition_nodes_distributed(), with the weights
/// and options of partition_nodes()); then every element and boundary face is sent to each rank
/// that owns one of its nodes and every rank fetches the coordinates, owners and owners' local
/// numbers of its ghosts (MPI_Alltoallv). The result has exactly the layout described above (the
/// same numbering rules, local elements, faces, geometry and ghost volumes as distribute() with the
/// same partition). `part` is consumed (its arrays are released as soon as they are used).
/// Collective; memory per rank is O(its share of the mesh). Throws vehaero::Error on every rank for
/// inconsistent parts (blocks, counts, node numbers out of range, a face whose nodes are not those
/// of a local element) or an invalid local mesh.
DistributedMesh distribute_parts(MeshPart part, const Communicator& comm,
                                 const PartitionOptions& options = {});

}  // namespace vehaero::mesh
