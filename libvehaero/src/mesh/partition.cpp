#include "vehaero/mesh/partition.hpp"

#include <petscmat.h>
// Only for the random state of Scotch (see partition_nodes); the partitioning itself goes through
// PETSc's MatPartitioning.
#include <scotch/scotch.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "vehaero/core/error.hpp"

namespace vehaero::mesh {

namespace {

void check_petsc(PetscErrorCode code, const char* call) {
  if (code != 0)
    throw Error(fmt::format("PETSc {} failed with error code {} while partitioning", call, code));
}

void check_edges(const DualGeometry& g) {
  const Index n = g.num_nodes();
  for (Index e = 0; e < g.num_edges(); ++e) {
    const auto& ed = g.edges[e];
    require(ed[0] >= 0 && ed[1] < n && ed[0] < ed[1],
            "dual geometry edge {} joins nodes {} and {}: expected 0 <= a < b < {}", e, ed[0], ed[1], n);
  }
}

constexpr int kScotchSeed = 20130101;

bool known_method(const std::string& m) {
  return m == "ptscotch" || m == "average" || m == "current";
}

// Partitions the graph `adj` (this process's n rows) into nparts with PETSc's MatPartitioning of
// type options.method; `weights` (n values) are the vertex weights PT-Scotch balances. Destroys adj
// on every path. Returns the part of each local row.
std::vector<int> apply_partitioning(MPI_Comm comm, Mat adj, Index n, int nparts,
                                    const PartitionOptions& options, const std::vector<PetscInt>& weights) {
  MatPartitioning mp = nullptr;
  IS is = nullptr;
  // Releases the PETSc objects on every path (a throw in between included).
  struct Guard {
    Mat* adj;
    MatPartitioning* mp;
    IS* is;
    ~Guard() {
      ISDestroy(is);
      MatPartitioningDestroy(mp);
      MatDestroy(adj);
    }
  } guard{&adj, &mp, &is};
  check_petsc(MatPartitioningCreate(comm, &mp), "MatPartitioningCreate");
  check_petsc(MatPartitioningSetAdjacency(mp, adj), "MatPartitioningSetAdjacency");
  check_petsc(MatPartitioningSetNParts(mp, nparts), "MatPartitioningSetNParts");
  check_petsc(MatPartitioningSetType(mp, options.method.c_str()), "MatPartitioningSetType");
  if (options.method == "ptscotch") {
    PetscInt* vw = nullptr;  // PETSc takes ownership
    check_petsc(PetscMalloc1(static_cast<std::size_t>(n) + 1, &vw), "PetscMalloc1");
    std::copy(weights.begin(), weights.end(), vw);
    check_petsc(MatPartitioningSetVertexWeights(mp, vw), "MatPartitioningSetVertexWeights");
    check_petsc(MatPartitioningPTScotchSetImbalance(mp, options.imbalance),
                "MatPartitioningPTScotchSetImbalance");
    // Quality over speed: the partition is computed once per mesh and part count.
    check_petsc(MatPartitioningPTScotchSetStrategy(mp, MP_PTSCOTCH_QUALITY),
                "MatPartitioningPTScotchSetStrategy");
  }
  // Scotch's random generator is seeded from the clock in Debian's build and carries on from one
  // call to the next; a fixed seed, reset before every call, makes the partition a function of
  // the input alone (as the rest of a run, and the tests, need).
  // Scotch 7 also runs threads (as many as cores unless SCOTCH_PTHREAD_NUMBER says otherwise) whose
  // scheduling changes the result; one thread makes it reproducible. The partition is computed once
  // per run, so the lost speed does not matter.
  setenv("SCOTCH_PTHREAD_NUMBER", "1", 1);
  SCOTCH_randomSeed(static_cast<SCOTCH_Num>(kScotchSeed));
  SCOTCH_randomReset();
  check_petsc(MatPartitioningApply(mp, &is), "MatPartitioningApply");
  PetscInt size = 0;
  check_petsc(ISGetLocalSize(is, &size), "ISGetLocalSize");
  require(size == n, "the partitioner returned {} part numbers for {} rows", size, n);
  const PetscInt* idx = nullptr;
  check_petsc(ISGetIndices(is, &idx), "ISGetIndices");
  std::vector<int> part(idx, idx + n);
  check_petsc(ISRestoreIndices(is, &idx), "ISRestoreIndices");
  return part;
}

}  // namespace

std::vector<int> node_work_weights(const DualGeometry& g, const PartitionOptions& options) {
  require(options.node_work >= 0 && options.edge_work >= 0 && options.node_work + options.edge_work > 0,
          "partition work weights: node_work = {} and edge_work = {} must be >= 0 and not both 0",
          options.node_work, options.edge_work);
  check_edges(g);
  std::vector<int> w(static_cast<std::size_t>(g.num_nodes()), options.node_work);
  for (const auto& e : g.edges) {
    w[e[0]] += options.edge_work;
    w[e[1]] += options.edge_work;
  }
  return w;
}

std::vector<int> partition_nodes(const DualGeometry& g, int nparts, const PartitionOptions& options) {
  require(nparts >= 1, "the number of parts must be at least 1, got {}", nparts);
  require(known_method(options.method),
          "unknown partitioning method '{}' (expected ptscotch, or average / current for tests)",
          options.method);
  require(options.imbalance >= 0 && options.imbalance <= 1, "partition imbalance ratio {} is outside [0, 1]",
          options.imbalance);
  const Index n = g.num_nodes();
  std::vector<int> weights = node_work_weights(g, options);  // also checks the edges
  if (nparts == 1 || n == 0) return std::vector<int>(static_cast<std::size_t>(n), 0);

  // Symmetric adjacency in compressed rows, without the diagonal (MATMPIADJ's rules). PETSc takes
  // ownership of these arrays, so they come from PetscMalloc.
  PetscInt* ia = nullptr;
  PetscInt* ja = nullptr;
  check_petsc(PetscMalloc1(static_cast<std::size_t>(n) + 1, &ia), "PetscMalloc1");
  check_petsc(PetscMalloc1(2 * static_cast<std::size_t>(g.num_edges()) + 1, &ja), "PetscMalloc1");
  std::fill(ia, ia + n + 1, 0);
  for (const auto& e : g.edges) {
    ++ia[e[0] + 1];
    ++ia[e[1] + 1];
  }
  for (Index i = 0; i < n; ++i) ia[i + 1] += ia[i];
  {
    std::vector<PetscInt> fill(ia, ia + n);
    for (const auto& e : g.edges) {
      ja[fill[e[0]]++] = e[1];
      ja[fill[e[1]]++] = e[0];
    }
  }
  for (Index i = 0; i < n; ++i) std::sort(ja + ia[i], ja + ia[i + 1]);

  Mat adj = nullptr;
  PetscErrorCode code = MatCreateMPIAdj(PETSC_COMM_SELF, n, n, ia, ja, nullptr, &adj);
  if (code != 0) {
    PetscFree(ia);
    PetscFree(ja);
    check_petsc(code, "MatCreateMPIAdj");
  }
  const std::vector<PetscInt> vw(weights.begin(), weights.end());
  std::vector<int> part = apply_partitioning(PETSC_COMM_SELF, adj, n, nparts, options, vw);
  for (Index i = 0; i < n; ++i)
    require(part[i] >= 0 && part[i] < nparts, "the partitioner put node {} in part {} of {}", i, part[i],
            nparts);
  return part;
}

std::vector<int> partition_nodes_distributed(GlobalIndex num_global_nodes, GlobalIndex first_row,
                                             const std::vector<GlobalIndex>& offsets,
                                             const std::vector<GlobalIndex>& adjacency, int nparts,
                                             const Communicator& comm, const PartitionOptions& options) {
  // Checks on every rank, agreed on, so that no rank is left waiting in the partitioner.
  std::string problem;
  const Index n = offsets.empty() ? 0 : static_cast<Index>(offsets.size() - 1);
  if (nparts < 1) problem = fmt::format("the number of parts must be at least 1, got {}", nparts);
  if (problem.empty() && !known_method(options.method))
    problem = fmt::format("unknown partitioning method '{}'", options.method);
  if (problem.empty() && (options.imbalance < 0 || options.imbalance > 1))
    problem = fmt::format("partition imbalance ratio {} is outside [0, 1]", options.imbalance);
  if (problem.empty() &&
      (options.node_work < 0 || options.edge_work < 0 || options.node_work + options.edge_work == 0))
    problem =
        fmt::format("partition work weights: node_work = {} and edge_work = {} must be >= 0 and not both 0",
                    options.node_work, options.edge_work);
  if (problem.empty() &&
      (offsets.empty() || offsets[0] != 0 || offsets.back() != static_cast<GlobalIndex>(adjacency.size())))
    problem = "distributed partition: the adjacency offsets do not match the adjacency list";
  if (problem.empty() && (first_row < 0 || first_row + n > num_global_nodes))
    problem = fmt::format("distributed partition: rows {}..{} are outside the {} nodes", first_row,
                          first_row + n, num_global_nodes);
  for (Index i = 0; i < n && problem.empty(); ++i)
    for (GlobalIndex k = offsets[i]; k < offsets[i + 1]; ++k)
      if (adjacency[k] < 0 || adjacency[k] >= num_global_nodes || adjacency[k] == first_row + i ||
          std::numeric_limits<PetscInt>::max() < adjacency[k]) {
        problem = fmt::format("distributed partition: row {} has the neighbour {} (nodes 0..{})",
                              first_row + i, adjacency[k], num_global_nodes - 1);
        break;
      }
  {
    // The rows must tile [0, N) in rank order.
    long long first = first_row, count = n, expected_first = 0, total = 0;
    MPI_Exscan(&count, &expected_first, 1, MPI_LONG_LONG, MPI_SUM, comm.raw());
    if (comm.rank() == 0) expected_first = 0;
    MPI_Allreduce(&count, &total, 1, MPI_LONG_LONG, MPI_SUM, comm.raw());
    if (problem.empty() && (first != expected_first || total != num_global_nodes))
      problem = fmt::format(
          "distributed partition: rank {} holds rows from {}, expected {} (of {} rows in all, {} given)",
          comm.rank(), first, expected_first, num_global_nodes, total);
  }
  if (comm.any(!problem.empty()))
    throw Error(problem.empty() ? std::string("distributed partition: another rank failed (see its message)")
                                : problem);
  if (nparts == 1) return std::vector<int>(static_cast<std::size_t>(n), 0);

  // PETSc takes ownership of ia, ja and the weights.
  PetscInt* ia = nullptr;
  PetscInt* ja = nullptr;
  check_petsc(PetscMalloc1(static_cast<std::size_t>(n) + 1, &ia), "PetscMalloc1");
  check_petsc(PetscMalloc1(adjacency.size() + 1, &ja), "PetscMalloc1");
  for (Index i = 0; i <= n; ++i) ia[i] = static_cast<PetscInt>(offsets[i]);
  for (std::size_t k = 0; k < adjacency.size(); ++k) ja[k] = static_cast<PetscInt>(adjacency[k]);
  Mat adj = nullptr;
  PetscErrorCode code =
      MatCreateMPIAdj(comm.raw(), n, static_cast<PetscInt>(num_global_nodes), ia, ja, nullptr, &adj);
  if (code != 0) {
    PetscFree(ia);
    PetscFree(ja);
    check_petsc(code, "MatCreateMPIAdj");
  }
  std::vector<PetscInt> vw(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i)
    vw[static_cast<std::size_t>(i)] =
        static_cast<PetscInt>(options.node_work + options.edge_work * (offsets[i + 1] - offsets[i]));
  std::vector<int> part = apply_partitioning(comm.raw(), adj, n, nparts, options, vw);
  for (Index i = 0; i < n; ++i)
    require(part[i] >= 0 && part[i] < nparts, "the partitioner put node {} in part {} of {}", first_row + i,
            part[i], nparts);
  return part;
}

PartitionStatistics partition_statistics(const DualGeometry& g, const std::vector<int>& part, int nparts,
                                         const std::vector<int>& weights_in) {
  const Index n = g.num_nodes();
  require(nparts >= 1, "partition statistics: the number of parts must be at least 1, got {}", nparts);
  require(static_cast<Index>(part.size()) == n, "partition statistics: {} part numbers for {} nodes",
          part.size(), n);
  for (Index i = 0; i < n; ++i)
    require(part[i] >= 0 && part[i] < nparts, "partition statistics: node {} is in part {}, expected [0, {})",
            i, part[i], nparts);
  const std::vector<int> weights = weights_in.empty() ? node_work_weights(g) : weights_in;
  require(static_cast<Index>(weights.size()) == n, "partition statistics: {} weights for {} nodes",
          weights.size(), n);
  check_edges(g);

  PartitionStatistics s;
  s.nparts = nparts;
  s.num_nodes = n;
  s.num_edges = g.num_edges();
  std::vector<long long> part_weight(nparts, 0);
  std::vector<Index> owned(nparts, 0), ghosts(nparts, 0);
  for (Index i = 0; i < n; ++i) {
    part_weight[part[i]] += weights[i];
    ++owned[part[i]];
  }
  // (node, part that has it as a ghost) and (part, neighbour part), from the cut edges.
  std::vector<std::pair<Index, int>> ghost_of;
  std::vector<std::pair<int, int>> neighbour;
  for (const auto& e : g.edges) {
    const int pa = part[e[0]], pb = part[e[1]];
    if (pa == pb) continue;
    ++s.edge_cut;
    ghost_of.emplace_back(e[0], pb);
    ghost_of.emplace_back(e[1], pa);
    neighbour.emplace_back(pa, pb);
    neighbour.emplace_back(pb, pa);
  }
  std::sort(ghost_of.begin(), ghost_of.end());
  ghost_of.erase(std::unique(ghost_of.begin(), ghost_of.end()), ghost_of.end());
  for (const auto& gp : ghost_of) ++ghosts[gp.second];
  std::sort(neighbour.begin(), neighbour.end());
  neighbour.erase(std::unique(neighbour.begin(), neighbour.end()), neighbour.end());
  std::vector<int> neighbours(nparts, 0);
  for (const auto& np : neighbour) ++neighbours[np.first];

  const long long total_weight = std::accumulate(part_weight.begin(), part_weight.end(), 0LL);
  const double mean_weight = static_cast<double>(total_weight) / nparts;
  s.weight_imbalance =
      mean_weight > 0
          ? static_cast<double>(*std::max_element(part_weight.begin(), part_weight.end())) / mean_weight
          : 1.0;
  s.owned_min = *std::min_element(owned.begin(), owned.end());
  s.owned_max = *std::max_element(owned.begin(), owned.end());
  s.owned_mean = static_cast<double>(n) / nparts;
  s.ghost_min = *std::min_element(ghosts.begin(), ghosts.end());
  s.ghost_max = *std::max_element(ghosts.begin(), ghosts.end());
  s.comm_volume = std::accumulate(ghosts.begin(), ghosts.end(), 0LL);
  s.ghost_mean = static_cast<double>(s.comm_volume) / nparts;
  s.neighbours_max = *std::max_element(neighbours.begin(), neighbours.end());
  s.neighbours_mean =
      static_cast<double>(std::accumulate(neighbours.begin(), neighbours.end(), 0LL)) / nparts;
  for (int p = 0; p < nparts; ++p) {
    if (owned[p] == 0) {
      ++s.empty_parts;
      continue;
    }
    s.max_ghost_ratio = std::max(s.max_ghost_ratio, static_cast<double>(ghosts[p]) / owned[p]);
  }
  return s;
}

std::string PartitionStatistics::table_header() {
  std::string h = fmt::format(
      "{:>6} {:>9} | {:>8} {:>10} {:>8} | {:>7} {:>10} {:>7} | {:>9} {:>6} {:>6} | "
      "{:>6} {:>6} | {:>11} {:>9} | {:>5}",
      "parts", "imbalance", "own min", "own mean", "own max", "gh min", "gh mean", "gh max", "edge cut",
      "cut %", "gh/own", "nb max", "nb avg", "comm volume", "comm/node", "empty");
  return h + "\n" + std::string(h.size(), '-');
}

std::string PartitionStatistics::to_row() const {
  const double cut_percent = num_edges > 0 ? 100.0 * edge_cut / num_edges : 0.0;
  const double comm_per_node = num_nodes > 0 ? static_cast<double>(comm_volume) / num_nodes : 0.0;
  return fmt::format(
      "{:>6} {:>9.4f} | {:>8} {:>10.1f} {:>8} | {:>7} {:>10.1f} {:>7} | {:>9} {:>6.2f} {:>6.3f} | "
      "{:>6} {:>6.2f} | {:>11} {:>9.4f} | {:>5}",
      nparts, weight_imbalance, owned_min, owned_mean, owned_max, ghost_min, ghost_mean, ghost_max, edge_cut,
      cut_percent, max_ghost_ratio, neighbours_max, neighbours_mean, comm_volume, comm_per_node, empty_parts);
}

std::vector<PartitionStatistics> partition_study(const DualGeometry& g, const std::vector<int>& part_counts,
                                                 const PartitionOptions& options) {
  const std::vector<int> weights = node_work_weights(g, options);
  std::vector<PartitionStatistics> rows;
  rows.reserve(part_counts.size());
  for (int nparts : part_counts) {
    const std::vector<int> part = partition_nodes(g, nparts, options);
    rows.push_back(partition_statistics(g, part, nparts, weights));
  }
  return rows;
}

std::string format_partition_table(const std::vector<PartitionStatistics>& rows) {
  std::string out = PartitionStatistics::table_header() + "\n";
  for (const auto& r : rows) out += r.to_row() + "\n";
  return out;
}

}  // namespace vehaero::mesh
