// Peak memory and time of setting up a CGNS mesh on the ranks of a run: read, partition,
// distribute, dual geometry, halo exchange and the solver's geometry (fv::make_geometry), by the
// distributed path (each rank reads its part, PT-Scotch partitions the distributed graph, the
// parts migrate: io::read_cgns_mesh_part + mesh::distribute_parts) or the whole-mesh path (every
// rank reads the whole file, builds its dual and partitions it serially, then distribute()).
// Prints per rank the peak resident memory (VmHWM of /proc/self/status) and the owned and local
// node counts; see docs/performance.md.
//
//   mpiexec -n 2 bench_distributed_mesh --mesh truck.cgns [--path parts|whole]
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "vehaero/core/error.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/fv/geometry.hpp"
#include "vehaero/io/cgns.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/halo_exchange.hpp"
#include "vehaero/mesh/partition.hpp"

using namespace vehaero;

namespace {
/// A "VmHWM:" or "VmRSS:" line of /proc/self/status in MiB (-1 where there is none).
double status_mib(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.compare(0, key.size(), key) == 0) return std::stod(line.substr(key.size())) / 1024.0;
  return -1;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Peak memory per rank of the mesh set-up of a parallel run"};
  std::string mesh_file, path = "parts";
  app.add_option("--mesh", mesh_file, "CGNS mesh file")->required()->check(CLI::ExistingFile);
  app.add_option("--path", path, "parts (distributed reader) or whole (every rank reads the whole mesh)")
      ->check(CLI::IsMember({"parts", "whole"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    Environment env(argc, argv);
    const Communicator comm = env.world();
    const double start_mib = status_mib("VmHWM:");
    WallTimer total;
    WallTimer t;
    double t_read = 0, t_distribute = 0;
    mesh::DistributedMesh dm;
    if (path == "parts") {
      mesh::MeshPart part = io::read_cgns_mesh_part(mesh_file, comm);
      t_read = t.seconds();
      t = WallTimer();
      dm = mesh::distribute_parts(std::move(part), comm);
      t_distribute = t.seconds();
    } else {
      mesh::Mesh global = io::read_cgns_mesh(mesh_file);
      t_read = t.seconds();
      t = WallTimer();
      const auto part = mesh::partition_nodes(mesh::build_dual_geometry(global), comm.size());
      dm = mesh::distribute(global, part, comm);
      t_distribute = t.seconds();
    }
    t = WallTimer();
    const mesh::HaloExchange exchange(dm);
    const fv::Geometry geometry = fv::make_geometry(dm.mesh.points, dm.geometry, dm.num_owned);
    const double t_geometry = t.seconds();
    const double seconds = total.seconds();

    const double peak = status_mib("VmHWM:"), rss = status_mib("VmRSS:");
    std::vector<double> row = {peak,
                               rss,
                               start_mib,
                               static_cast<double>(dm.num_owned),
                               static_cast<double>(dm.num_nodes()),
                               static_cast<double>(dm.mesh.num_elements())};
    std::vector<double> all(row.size() * static_cast<std::size_t>(comm.size()));
    MPI_Gather(row.data(), static_cast<int>(row.size()), MPI_DOUBLE, all.data(), static_cast<int>(row.size()),
               MPI_DOUBLE, 0, comm.raw());
    const double t_max_read = comm.max(t_read), t_max_dist = comm.max(t_distribute),
                 t_max_geo = comm.max(t_geometry), t_max = comm.max(seconds);
    if (comm.is_root()) {
      fmt::print("bench_distributed_mesh: {} on {} rank(s), {} path: {} global nodes\n", mesh_file,
                 comm.size(), path, dm.num_global_nodes);
      fmt::print(
          "  wall s (max over ranks): read {:.2f}, partition + distribute {:.2f}, halo + fv geometry {:.2f}, "
          "total {:.2f}\n",
          t_max_read, t_max_dist, t_max_geo, t_max);
      fmt::print("{:>5} {:>14} {:>12} {:>16} {:>10} {:>10} {:>10}\n", "rank", "peak MiB", "now MiB",
                 "after init MiB", "owned", "local", "elements");
      double worst = 0;
      for (int r = 0; r < comm.size(); ++r) {
        const double* v = all.data() + r * row.size();
        worst = std::max(worst, v[0]);
        fmt::print("{:>5} {:>14.1f} {:>12.1f} {:>16.1f} {:>10.0f} {:>10.0f} {:>10.0f}\n", r, v[0], v[1], v[2],
                   v[3], v[4], v[5]);
      }
      fmt::print("  largest peak per rank: {:.1f} MiB\n", worst);
    }
    (void)geometry;
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_distributed_mesh: error: {}\n", e.what());
    return 1;
  }
}
