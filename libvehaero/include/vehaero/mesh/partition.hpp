#pragma once
// Node-graph partitioning of the vertex-centred mesh and the statistics that tell how good a
// partition is for the edge-based solver (load balance, halo sizes, communication).
//
// The graph partitioned is the node graph of the median dual: one vertex per mesh node, one
// graph edge per mesh edge (DualGeometry::edges). Each graph vertex carries the integer work
// estimate of node_work_weights(); PT-Scotch (through PETSc MatPartitioning) balances the sum of
// these weights over parts while cutting as few edges as it can.
//
// Partitioning is serial: the whole graph is handed to the partitioner on PETSC_COMM_SELF, so a
// partition into any number of parts (far more than the ranks at hand, e.g. 1024 parts studied
// on a laptop) costs only memory for the graph, and every rank that calls it with the same input
// gets the same answer. partition_nodes_distributed() partitions a graph no rank holds whole (the
// distributed mesh path, distributed_mesh.hpp) into as many parts as ranks.
#include <cstdio>
#include <string>
#include <vector>

#include "vehaero/core/parallel.hpp"
#include "vehaero/core/types.hpp"
#include "vehaero/mesh/dual_geometry.hpp"

namespace vehaero::mesh {

struct PartitionOptions {
  /// PETSc MatPartitioningType: "ptscotch" (the production choice: PT-Scotch, graph-based,
  /// weighted). "average" (contiguous blocks of node numbers, ignores weights and graph) and
  /// "current" (every node to part 0 on one rank) exist for tests and comparisons only.
  std::string method = "ptscotch";
  /// PT-Scotch's allowed load imbalance ratio (max part weight / mean − 1), in [0, 1].
  double imbalance = 0.01;
  /// Work per node in units of the work per incident edge (see node_work_weights()).
  int node_work = 1;
  /// Work per incident edge.
  int edge_work = 1;
};

/// Integer work estimate per node: w_i = node_work + edge_work · deg_i, deg_i = number of mesh
/// edges at node i. Why this form: the dominant cost of a step is the pressure solve (ICCG), whose
/// sparse matrix–vector products and triangular solves cost one multiply-add per non-zero, and
/// row i of the pressure matrix has 1 + deg_i non-zeros; the edge loops (fluxes, gradients) cost
/// per edge, i.e. per incident edge of the owned nodes; the node loops (time integration, SGS
/// viscosity) cost a constant per node. With the defaults (1, 1) w_i is the non-zero count of row
/// i, so tetrahedral regions (deg ≈ 14) weigh about twice hexahedral ones (deg = 6), as the
/// paper's per-element operation counts suggest (Section 2.4).
std::vector<int> node_work_weights(const DualGeometry& g, const PartitionOptions& options = {});

/// Part number in [0, nparts) of every node. Deterministic: the same graph, weights and options
/// give the same partition (PT-Scotch runs serially from a reset random state). nparts may exceed
/// the number of MPI ranks; with nparts == 1 every node is in part 0. Throws vehaero::Error for
/// nparts < 1, an unknown method or a PETSc failure.
std::vector<int> partition_nodes(const DualGeometry& g, int nparts, const PartitionOptions& options = {});

/// Parallel partition of a node graph distributed by rows: this rank holds rows [first_row,
/// first_row + n) of the symmetric adjacency (n = offsets.size() - 1; the blocks ascend in rank
/// order and cover [0, num_global_nodes)), row i's neighbours are adjacency[offsets[i] ...
/// offsets[i + 1]) in global numbers, sorted, without i itself. Weights as node_work_weights()
/// (node_work + edge_work · degree). PT-Scotch's distributed partitioner (through PETSc
/// MatPartitioning on a parallel MATMPIADJ) computes the parts; returns the part of each local row.
/// Collective. Deterministic for a given graph, distribution and rank count (fixed seed, one thread),
/// but not the same partition as partition_nodes() of the same graph. Throws vehaero::Error (on
/// every rank) for bad input or a PETSc failure.
std::vector<int> partition_nodes_distributed(GlobalIndex num_global_nodes, GlobalIndex first_row,
                                             const std::vector<GlobalIndex>& offsets,
                                             const std::vector<GlobalIndex>& adjacency, int nparts,
                                             const Communicator& comm, const PartitionOptions& options = {});

/// The quality of a partition for the edge-based scheme. "Ghosts of part p" are the nodes of
/// other parts joined to a node of p by an edge: the values p receives in one halo update.
struct PartitionStatistics {
  int nparts = 0;
  Index num_nodes = 0;
  Index num_edges = 0;
  int empty_parts = 0;
  double weight_imbalance = 0;  ///< max part weight / mean part weight (1 = perfect)
  Index owned_min = 0, owned_max = 0;
  double owned_mean = 0;
  Index ghost_min = 0, ghost_max = 0;
  double ghost_mean = 0;
  Index edge_cut = 0;      ///< edges whose two ends are in different parts
  int neighbours_max = 0;  ///< parts a part exchanges halo values with
  double neighbours_mean = 0;
  /// Values received in one scalar halo update, summed over all parts (= Σ_p ghosts of p).
  long long comm_volume = 0;
  /// Halo values received by the busiest part relative to its owned nodes (ghost/owned, max).
  double max_ghost_ratio = 0;

  /// Column titles matching to_row(), and a rule line under them.
  static std::string table_header();
  /// One fixed-width table row.
  std::string to_row() const;
};

/// Statistics of `part` (one entry per node, values in [0, nparts)) with the node weights
/// `weights` (one per node; empty = node_work_weights() with default options).
PartitionStatistics partition_statistics(const DualGeometry& g, const std::vector<int>& part, int nparts,
                                         const std::vector<int>& weights = {});

/// The study the mesh app prints: partitions the graph into each count of `part_counts` (serially)
/// and returns the statistics in the same order.
std::vector<PartitionStatistics> partition_study(const DualGeometry& g, const std::vector<int>& part_counts,
                                                 const PartitionOptions& options = {});

/// The study as a printable table (header, rule, one row per entry), lines ending in '\n'.
std::string format_partition_table(const std::vector<PartitionStatistics>& rows);

}  // namespace vehaero::mesh
