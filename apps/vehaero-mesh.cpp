// vehaero-mesh: generates the truck-in-duct mesh of the crosswind case (mesh/truck_in_duct.hpp),
// builds its median dual, checks it against the exact volumes and areas, studies partitions into
// any numbers of parts and writes the mesh as CGNS.
//
//   vehaero-mesh [--case mesh.toml] [--size S | --target-nodes N] [--elements tetra|hexa|mixed]
//                [--output truck.cgns] [--partitions 2,16,128,1024] [--partition-method ptscotch]
//                [--yaw DEG] [--openfoam CASE_DIR]
//
// --openfoam writes the mesh also in OpenFOAM's polyMesh format into CASE_DIR/constant/polyMesh
// (io/openfoam.hpp; the vehicle and the road as wall patches), for running the same cells there.
//
// --yaw moves the mesh to that yaw through the key frames of motion/mesh_deformation.hpp (range and
// spacing from an optional [motion] table) and prints the quality of the moved mesh beside 0 degrees.
//
// Command-line values override those of the case file. Output paths, in the case file or on the
// command line, are relative to the working directory (so that running an example from a build
// directory does not write into the source tree). The work is serial: on several MPI ranks, rank 0 does it
// and the others wait.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "vehaero/core/case_file.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/io/cgns.hpp"
#include "vehaero/io/openfoam.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/partition.hpp"
#include "vehaero/mesh/quality.hpp"
#include "vehaero/mesh/renumber.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"
#include "vehaero/mesh/truck_mesh_summary.hpp"
#include "vehaero/motion/mesh_deformation.hpp"
#include "vehaero/motion/yaw_report.hpp"

namespace {

using namespace vehaero;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

struct Settings {
  mesh::TruckInDuctOptions mesh;
  Index target_nodes = 0;
  std::string output;         // empty: do not write
  std::string openfoam_case;  // --openfoam: also write constant/polyMesh there (empty: do not)
  // --numbering: reverse Cuthill-McKee before anything is computed or written. A file read in parts
  // on several ranks keeps its own numbering (no rank holds the graph a renumbering needs), so the
  // file carries the cache-friendly order (docs/performance.md: 13 % of a step on one rank).
  bool renumber = true;
  std::vector<int> partitions;
  mesh::PartitionOptions partition;
  motion::MotionOptions motion;
  std::optional<double> yaw_deg;  // --yaw: move the mesh and report its quality
};

// The [mesh], [output] and [partition] tables of a case file.
Settings read_case(const std::string& path) {
  require(fs::exists(path), Location{path, 0, ""}, "case file not found");
  const CaseFile cf = CaseFile::from_file(path);
  const CaseTable root = cf.root();
  Settings s;
  if (auto m = root.optional_table("mesh")) s.mesh = mesh::read_truck_in_duct_options(*m, &s.target_nodes);
  if (auto out = root.optional_table("output")) {
    s.output = out->get_string("cgns", "");
  }
  if (auto part = root.optional_table("partition")) {
    for (double n : part->get_reals("parts", 0, Range::closed(1, 1 << 24))) {
      if (n != std::floor(n)) part->fail("parts", fmt::format("part counts must be integers, got {}", n));
      s.partitions.push_back(static_cast<int>(n));
    }
    s.partition.method = part->get_choice("method", {"ptscotch", "average"}, s.partition.method);
    s.partition.imbalance = part->get_real("imbalance", s.partition.imbalance, Range::closed(0, 1));
  }
  if (auto mo = root.optional_table("motion")) s.motion = motion::read_motion_options(*mo);
  cf.check_no_unknown_keys();
  return s;
}

std::string seconds(double t) {
  return fmt::format("{:.3f} s", t);
}

void run(const Settings& s) {
  PhaseTimers timers;
  std::vector<std::string> order;  // phases in the order they ran (PhaseTimers sorts by name)
  auto phase = [&](std::string name) {
    if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
    return timers.scope(std::move(name));
  };
  WallTimer total;

  if (!s.output.empty()) {
    const fs::path dir = fs::path(s.output).parent_path();
    require(dir.empty() || fs::is_directory(dir), Location{s.output, 0, ""},
            "cannot write the mesh: directory '{}' does not exist", dir.string());
  }

  const char* kind = s.mesh.elements == mesh::TruckMeshElements::tetra   ? "tetra"
                     : s.mesh.elements == mesh::TruckMeshElements::mixed ? "mixed"
                                                                         : "hexa";
  fmt::print("vehaero-mesh: truck in duct, size {:.4f}{}, {} elements\n", s.mesh.spacing.size,
             s.target_nodes > 0 ? fmt::format(" (for a target of {} nodes)", s.target_nodes) : std::string(),
             kind);

  std::optional<mesh::TruckInDuct> t;
  {
    auto scope = phase("generate");
    t.emplace(mesh::make_truck_in_duct(s.mesh));
  }
  if (s.renumber) {
    auto scope = phase("renumber");
    const Index before = mesh::node_bandwidth(t->mesh);
    mesh::renumber_nodes(t->mesh, mesh::reverse_cuthill_mckee(t->mesh));
    fmt::print("  nodes renumbered by reverse Cuthill-McKee: node bandwidth {} -> {}\n", before,
               mesh::node_bandwidth(t->mesh));
  }
  const mesh::Mesh& m = t->mesh;
  mesh::DualGeometry g;
  {
    auto scope = phase("dual geometry");
    g = mesh::build_dual_geometry(m);
  }

  mesh::print_truck_in_duct_summary(*t, g);

  // Checks against what is known exactly.
  Real vol_min = 0, vol_max = 0, vol_sum = 0, closure_max = 0, element_min = 0;
  {
    auto scope = phase("checks");
    vol_min = *std::min_element(g.volume.begin(), g.volume.end());
    vol_max = *std::max_element(g.volume.begin(), g.volume.end());
    vol_sum = mesh::total_volume(g);
    std::vector<Real> scale;
    const std::vector<Vec3> closure = mesh::dual_cell_closure(g, &scale);
    for (Index i = 0; i < g.num_nodes(); ++i)
      closure_max = std::max(closure_max, scale[i] > 0 ? closure[i].norm() / scale[i] : 0.0);
    element_min = mesh::element_volume(m, 0);
    for (Index e = 1; e < m.num_elements(); ++e)
      element_min = std::min(element_min, mesh::element_volume(m, e));
  }
  mesh::MeshQualityReport quality;
  {
    auto scope = phase("quality");
    quality = mesh::assess_mesh(m, &g);
  }
  const Real rel = std::abs(vol_sum - t->fluid_volume) / t->fluid_volume;
  fmt::print("\ndual geometry\n");
  fmt::print("  dual volume min   {:.6e} m^3\n", vol_min);
  fmt::print("  dual volume max   {:.6e} m^3\n", vol_max);
  fmt::print("  dual volume sum   {:.9e} m^3, exact duct minus truck {:.9e} m^3, relative error {:.2e}\n",
             vol_sum, t->fluid_volume, rel);
  fmt::print("  dual closure      max |sum of outward area vectors| / sum of magnitudes = {:.2e}\n",
             closure_max);
  fmt::print("  element volume    min {:.6e} m^3\n", element_min);
  if (quality.ok())
    fmt::print("  quality checks    ok (node use, orientation, degeneracy, face matching, dual closure)\n");
  else
    fmt::print("  quality checks    FAILED\n{}", quality.summary());
  require(quality.ok(), "the generated mesh fails the quality checks (listed above)");
  require(element_min > 0 && vol_min > 0,
          "the generated mesh has a non-positive volume (element {:.3e}, dual {:.3e})", element_min, vol_min);

  if (!s.output.empty()) {
    auto scope = phase("write cgns");
    io::write_cgns_mesh(s.output, m);
  }
  if (!s.output.empty()) fmt::print("\nwrote {}\n", s.output);
  if (!s.openfoam_case.empty()) {
    auto scope = phase("write polyMesh");
    io::OpenFoamOptions options;
    for (const auto& patch : m.patch_names)
      if (patch == "vehicle" || patch == "bottom") options.patch_types[patch] = "wall";
    io::write_openfoam_polymesh(m, s.openfoam_case, options);
    fmt::print("wrote {}/constant/polyMesh\n", s.openfoam_case);
  }

  if (s.yaw_deg) {
    auto scope = phase("mesh motion");
    motion::print_yaw_report(m, s.motion, *s.yaw_deg);
  }

  if (!s.partitions.empty()) {
    fmt::print(
        "\npartitions (serial {} study, node weights = {} + {} x edges per node; 'gh' = ghost nodes per "
        "part)\n",
        s.partition.method, s.partition.node_work, s.partition.edge_work);
    // The statistics use the same work weights as the partitioner, so the imbalance is the one it saw.
    const std::vector<int> weights = mesh::node_work_weights(g, s.partition);
    std::vector<mesh::PartitionStatistics> rows;
    for (int n : s.partitions) {
      auto scope = phase(fmt::format("partition {:>5}", n));
      const std::vector<int> part = mesh::partition_nodes(g, n, s.partition);
      rows.push_back(mesh::partition_statistics(g, part, n, weights));
    }
    fmt::print("{}", mesh::format_partition_table(rows));
  }

  fmt::print("\ntimings\n");
  for (const std::string& name : order) fmt::print("  {:<17} {}\n", name, seconds(timers.seconds(name)));
  fmt::print("  {:<17} {}\n", "total", seconds(total.seconds()));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Truck-in-duct mesh of the crosswind case: generation, dual-geometry checks, partition study, CGNS"};
  std::string case_path, output, openfoam_case, elements, partition_method;
  double size = 0;
  long long target_nodes = 0;
  int hex_layers = -1;
  long long max_nodes = 20000000;
  std::vector<int> partitions;
  std::optional<double> yaw;
  app.add_option("--case", case_path, "TOML case file with [mesh], [output] and [partition] tables")
      ->check(CLI::ExistingFile);
  app.add_option("--size", size, "size factor: spacings / size; nodes grow about as size^3 (1: ~75 k nodes)")
      ->check(CLI::PositiveNumber);
  auto* target_opt =
      app.add_option("--target-nodes", target_nodes, "choose the size for about this many nodes")
          ->check(CLI::Range(1LL, 1000000000LL));
  app.get_option("--size")->excludes(target_opt);
  app.add_option(
         "--elements", elements,
         "tetra (6 per grid cell, the default), hexa, or mixed (tetrahedra, hexahedra near the far-field "
         "boundaries, pyramids between)")
      ->check(CLI::IsMember({"hexa", "tetra", "mixed"}));
  app.add_option("--hex-layers", hex_layers, "mixed: cell layers of hexahedra at the far-field boundaries")
      ->check(CLI::Range(0, 1000));
  app.add_option("--max-nodes", max_nodes,
                 "refuse meshes with more nodes (memory: about 2 kB per node with the dual and partitions)")
      ->check(CLI::Range(1LL, 2000000000LL))
      ->capture_default_str();
  std::string numbering = "rcm";
  app.add_option("--numbering", numbering,
                 "rcm (reverse Cuthill-McKee, the default: the order the solver runs fastest in) or "
                 "as_given (the generator's block-wise order)")
      ->check(CLI::IsMember({"rcm", "as_given"}));
  app.add_option("-o,--output", output, "write the mesh to this CGNS file (atomically)");
  app.add_option("--openfoam", openfoam_case,
                 "also write the mesh as an OpenFOAM polyMesh into CASE_DIR/constant/polyMesh");
  app.add_option("--partitions", partitions,
                 "comma-separated part counts for the partition study, e.g. 2,16,128,1024")
      ->delimiter(',')
      ->check(CLI::Range(1, 1 << 24));
  app.add_option("--partition-method", partition_method, "ptscotch (default) or average")
      ->check(CLI::IsMember({"ptscotch", "average"}));
  app.add_option(
      "--yaw", yaw,
      "move the mesh to this yaw (degrees, counter-clockwise seen from above) through the key frames "
      "and report its quality");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    Environment env(argc, argv);
    const Communicator world = env.world();
    int code = 0;
    if (world.is_root()) {
      try {
        Settings s;
        if (!case_path.empty()) s = read_case(case_path);
        if (size > 0) {
          s.mesh.spacing.size = size;
          s.target_nodes = 0;
        }
        if (!elements.empty())
          s.mesh.elements = elements == "hexa"    ? mesh::TruckMeshElements::hexa
                            : elements == "mixed" ? mesh::TruckMeshElements::mixed
                                                  : mesh::TruckMeshElements::tetra;
        if (hex_layers >= 0) s.mesh.hex_layers = hex_layers;
        if (target_nodes > 0) {
          s.target_nodes = static_cast<Index>(target_nodes);
          s.mesh.spacing.size = mesh::size_for_target_nodes(s.mesh, s.target_nodes);
        }
        if (!output.empty()) s.output = output;
        if (!openfoam_case.empty()) s.openfoam_case = openfoam_case;
        s.renumber = numbering == "rcm";
        if (!partitions.empty()) s.partitions = partitions;
        if (!partition_method.empty()) s.partition.method = partition_method;
        if (yaw) {
          s.yaw_deg = *yaw;
          // Refused before the mesh is built.
          motion::check_in_range(s.motion.key_frames, motion::Attitude{*yaw * kPi / 180.0});
        }
        mesh::validate(s.mesh);
        // Checked before anything is allocated: a large size factor is an easy typo.
        const Index expected_nodes = mesh::count_truck_in_duct_nodes(s.mesh);
        require(expected_nodes <= max_nodes,
                "size {:.4g} gives {} nodes, more than --max-nodes {} (raise --max-nodes if that is meant)",
                s.mesh.spacing.size, expected_nodes, max_nodes);
        run(s);
      } catch (const Error& e) {
        std::fflush(stdout);
        fmt::print(stderr, "vehaero-mesh: error: {}\n", e.what());
        if (world.size() > 1) Environment::abort_all(e.what());
        code = 1;
      }
    }
    world.barrier();
    return code;
  } catch (const std::exception& e) {
    fmt::print(stderr, "vehaero-mesh: error: {}\n", e.what());
    return 1;
  }
}
