// bench_partition_parts: per-part loads and halos of PT-Scotch partitions of the truck-in-duct mesh,
// as a CSV for the strong-scaling model (benchmarks/scaling_model/scaling_model.py). The partitions
// are those of vehaero-mesh's partition study (mesh::partition_nodes with its default options, the
// generator's node numbering); this tool writes every part rather than the study's min/mean/max.
//
//   bench_partition_parts --size 3.33 --parts 16,32,64,128,256,512,1024 --csv partitions.csv
//
// One CSV row per part: nparts, part, owned nodes, work weight (mesh::node_work_weights: 1 +
// incident edges per node, the pressure matrix's non-zeros), local edges (edges with an owned
// end: the edge loops' work), ghost nodes (values received in one scalar halo update), neighbour
// parts, values sent in one scalar halo update, the largest single message received (values).
// The summary table printed per count is mesh::partition_statistics of the same partition, and
// the per-part columns are checked against it (max ghosts, max neighbours, imbalance).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "vehaero/core/error.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/partition.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"

using namespace vehaero;

namespace {

struct PartRow {
  Index owned = 0;
  long long weight = 0;
  Index local_edges = 0;
  Index ghosts = 0;
  int neighbours = 0;
  long long sent = 0;
  long long largest_message = 0;
};

std::vector<PartRow> part_rows(const mesh::DualGeometry& g, const std::vector<int>& part, int nparts,
                               const std::vector<int>& weights) {
  std::vector<PartRow> rows(static_cast<std::size_t>(nparts));
  for (Index i = 0; i < g.num_nodes(); ++i) {
    ++rows[part[i]].owned;
    rows[part[i]].weight += weights[i];
  }
  // (receiving part, node) pairs: node is a ghost of the receiving part; unique pairs are the
  // values of one scalar halo update.
  std::vector<std::pair<int, Index>> ghost_of;
  for (const auto& e : g.edges) {
    const int pa = part[e[0]], pb = part[e[1]];
    ++rows[pa].local_edges;
    if (pa == pb) continue;
    ++rows[pb].local_edges;
    ghost_of.emplace_back(pb, e[0]);
    ghost_of.emplace_back(pa, e[1]);
  }
  std::sort(ghost_of.begin(), ghost_of.end());
  ghost_of.erase(std::unique(ghost_of.begin(), ghost_of.end()), ghost_of.end());
  // Messages: (receiver, sender) -> values.
  std::vector<std::pair<int, int>> message;
  message.reserve(ghost_of.size());
  for (const auto& [receiver, node] : ghost_of) {
    ++rows[receiver].ghosts;
    ++rows[part[node]].sent;
    message.emplace_back(receiver, part[node]);
  }
  std::sort(message.begin(), message.end());
  for (std::size_t k = 0; k < message.size();) {
    std::size_t end = k;
    while (end < message.size() && message[end] == message[k]) ++end;
    auto& r = rows[message[k].first];
    ++r.neighbours;
    r.largest_message = std::max(r.largest_message, static_cast<long long>(end - k));
    k = end;
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Per-part loads and halos of the truck-in-duct mesh's partitions (CSV for the scaling model)"};
  double size = 3.33;
  long long target_nodes = 0;
  std::string elements = "tetra", csv;
  std::vector<int> parts = {16, 32, 64, 128, 256, 512, 1024};
  app.add_option("--size", size, "truck-in-duct size factor (as vehaero-mesh --size)")
      ->check(CLI::PositiveNumber);
  app.add_option("--target-nodes", target_nodes, "choose the size factor for about this many nodes")
      ->check(CLI::Range(1000LL, 1000000000LL));
  app.add_option("--elements", elements, "tetra, hexa or mixed")
      ->check(CLI::IsMember({"hexa", "tetra", "mixed"}));
  app.add_option("--parts", parts, "part counts")->delimiter(',')->check(CLI::Range(1, 1 << 24));
  app.add_option("--csv", csv, "write the per-part table here")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    Environment env(argc, argv);
    if (!env.world().is_root()) return 0;  // serial tool

    mesh::TruckInDuctOptions options;
    options.elements = elements == "hexa"    ? mesh::TruckMeshElements::hexa
                       : elements == "mixed" ? mesh::TruckMeshElements::mixed
                                             : mesh::TruckMeshElements::tetra;
    options.spacing.size = size;
    if (target_nodes > 0)
      options.spacing.size = mesh::size_for_target_nodes(options, static_cast<Index>(target_nodes));
    WallTimer t;
    const mesh::TruckInDuct truck = mesh::make_truck_in_duct(options);
    const mesh::DualGeometry dual = mesh::build_dual_geometry(truck.mesh);
    fmt::print(
        "bench_partition_parts: truck in duct, {} elements, size {:.4f}: {} nodes, {} edges ({:.1f} s)\n",
        elements, options.spacing.size, dual.num_nodes(), dual.num_edges(), t.seconds());
    std::fflush(stdout);

    std::ofstream out(csv);
    require(static_cast<bool>(out), "bench_partition_parts: cannot write '{}'", csv);
    out << "# truck in duct, " << elements << ", size " << fmt::format("{:.4f}", options.spacing.size) << ", "
        << dual.num_nodes() << " nodes, " << dual.num_edges()
        << " edges; PT-Scotch (mesh::partition_nodes)\n";
    out << "nparts,part,owned,weight,local_edges,ghosts,neighbours,sent,largest_message\n";

    const std::vector<int> weights = mesh::node_work_weights(dual);
    std::vector<mesh::PartitionStatistics> stats;
    for (int n : parts) {
      t.restart();
      const std::vector<int> part = mesh::partition_nodes(dual, n);
      const double seconds = t.seconds();
      const auto rows = part_rows(dual, part, n, weights);
      stats.push_back(mesh::partition_statistics(dual, part, n, weights));
      const auto& s = stats.back();
      // The per-part table and the library's statistics count the same things.
      long long wmax = 0, wsum = 0;
      Index gmax = 0;
      int nbmax = 0;
      long long ghost_sum = 0, sent_sum = 0;
      for (const auto& r : rows) {
        wmax = std::max(wmax, r.weight);
        wsum += r.weight;
        gmax = std::max(gmax, r.ghosts);
        nbmax = std::max(nbmax, r.neighbours);
        ghost_sum += r.ghosts;
        sent_sum += r.sent;
      }
      const double imbalance = static_cast<double>(wmax) / (static_cast<double>(wsum) / n);
      require(gmax == s.ghost_max && nbmax == s.neighbours_max && ghost_sum == s.comm_volume &&
                  sent_sum == ghost_sum && std::abs(imbalance - s.weight_imbalance) < 1e-12,
              "bench_partition_parts: the per-part table of {} parts disagrees with partition_statistics", n);
      for (int p = 0; p < n; ++p) {
        const auto& r = rows[p];
        out << fmt::format("{},{},{},{},{},{},{},{},{}\n", n, p, r.owned, r.weight, r.local_edges, r.ghosts,
                           r.neighbours, r.sent, r.largest_message);
      }
      out.flush();
      fmt::print("  {:>5} parts: partitioned in {:.1f} s\n", n, seconds);
      std::fflush(stdout);
    }
    require(static_cast<bool>(out), "bench_partition_parts: writing '{}' failed", csv);
    fmt::print("\n{}", mesh::format_partition_table(stats));
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_partition_parts: error: {}\n", e.what());
    return 1;
  }
}
