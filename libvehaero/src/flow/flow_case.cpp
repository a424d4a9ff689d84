#include "vehaero/flow/flow_case.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "vehaero/core/case_file.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/flow/case_settings.hpp"
#include "vehaero/flow/pressure_poisson.hpp"
#include "vehaero/io/cgns.hpp"
#include "vehaero/mesh/partition.hpp"
#include "vehaero/mesh/renumber.hpp"
#include "vehaero/motion/frame.hpp"

namespace vehaero::flow {
namespace fs = std::filesystem;
namespace {

long read_count(const CaseTable& t, const char* key, long fallback, long lo) {
  return static_cast<long>(t.get_int(key, fallback, Range::at_least(static_cast<double>(lo))));
}

FlowMeshSpec read_mesh(const CaseTable& m, const fs::path& case_dir) {
  FlowMeshSpec s;
  const bool has_file = m.has("file"), has_generator = m.has("generator");
  if (has_file == has_generator)
    m.fail(has_file ? "file" : "", "give exactly one of 'generator' and 'file' in [mesh]");
  s.renumber = m.get_choice("numbering", {"rcm", "as_given"}, "rcm") == "rcm";
  if (has_file) {
    s.kind = FlowMeshSpec::Kind::file;
    fs::path f = m.get_string("file");
    if (f.is_relative()) f = case_dir / f;
    if (!fs::exists(f)) m.fail("file", fmt::format("mesh file '{}' not found", f.string()));
    s.file = f.string();
    return s;
  }
  const std::string generator =
      m.get_choice("generator", {"box", "truck_in_duct", "square_cylinder", "circular_cylinder"});
  if (generator == "box") {
    s.kind = FlowMeshSpec::Kind::box;
    if (m.has("cells")) {
      const auto c = m.get_reals("cells", 3, Range::closed(1, 1e7));
      for (int d = 0; d < 3; ++d) {
        if (c[d] != std::floor(c[d])) m.fail("cells", "cell counts must be integers");
        s.box.cells[d] = static_cast<Index>(c[d]);
      }
    }
    s.box.lengths = m.get_vec3("lengths", s.box.lengths);
    for (int d = 0; d < 3; ++d)
      if (!(s.box.lengths[d] > 0)) m.fail("lengths", "box lengths must be positive");
    s.box.origin = m.get_vec3("origin", s.box.origin);
    if (m.has("grading")) {
      const auto g = m.get_reals("grading", 3, Range::positive());
      for (int d = 0; d < 3; ++d) s.box.grading[d] = g[d];
    }
    if (m.has("end_cell_size")) {
      // Per axis: 0 = not clustered; > 0 = tanh clustering at both ends with cells this long there.
      const auto e = m.get_reals("end_cell_size", 3, Range::non_negative());
      for (int d = 0; d < 3; ++d) {
        s.box.end_cell_size[d] = e[d];
        if (e[d] == 0) continue;
        if (s.box.grading[d] != 1.0)
          m.fail("end_cell_size", fmt::format("axis {} also has a grading ({}); give one of the two",
                                              "xyz"[d], s.box.grading[d]));
        if (s.box.cells[d] < 3)
          m.fail("end_cell_size", fmt::format("axis {} needs at least 3 cells", "xyz"[d]));
        const Real uniform = s.box.lengths[d] / s.box.cells[d];
        if (!(e[d] < uniform))
          m.fail("end_cell_size",
                 fmt::format("axis {}: {} is not below the uniform cell size {} (lengths / cells)", "xyz"[d],
                             e[d], uniform));
      }
    }
    std::vector<std::string> choices;
    for (auto k : mesh::kAllBoxElements) choices.emplace_back(mesh::name(k));
    const std::string e = m.get_choice("elements", choices, "hexa");
    for (auto k : mesh::kAllBoxElements)
      if (mesh::name(k) == e) s.box.elements = k;
    if (s.box.elements == mesh::BoxElements::mixed && s.box.cells[0] < 4)
      m.fail("cells", "the mixed box needs at least 4 cells along x");
    s.patch_names = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  } else if (generator == "square_cylinder") {
    s.kind = FlowMeshSpec::Kind::square_cylinder;
    s.cylinder = mesh::read_square_cylinder_options(m);
    s.patch_names.assign(mesh::kSquareCylinderPatches.begin(), mesh::kSquareCylinderPatches.end());
  } else if (generator == "circular_cylinder") {
    s.kind = FlowMeshSpec::Kind::circular_cylinder;
    s.circle = mesh::read_circular_cylinder_options(m);
    s.patch_names.assign(mesh::kCircularCylinderPatches.begin(), mesh::kCircularCylinderPatches.end());
  } else {
    s.kind = FlowMeshSpec::Kind::truck_in_duct;
    s.truck = mesh::read_truck_in_duct_options(m);
    s.patch_names.assign(mesh::kTruckInDuctPatches.begin(), mesh::kTruckInDuctPatches.end());
  }
  return s;
}

mesh::Mesh generate_or_read_mesh(FlowMeshSpec& s) {
  switch (s.kind) {
    case FlowMeshSpec::Kind::box:
      return mesh::make_box(s.box);
    case FlowMeshSpec::Kind::truck_in_duct:
      return mesh::make_truck_in_duct(s.truck).mesh;
    case FlowMeshSpec::Kind::square_cylinder:
      return mesh::make_square_cylinder(s.cylinder).mesh;
    case FlowMeshSpec::Kind::circular_cylinder:
      return mesh::make_circular_cylinder(s.circle).mesh;
    case FlowMeshSpec::Kind::file:
      break;
  }
  if (s.file_mesh) {
    mesh::Mesh m = std::move(*s.file_mesh);  // not copied: the global mesh is the largest object here
    s.file_mesh.reset();
    return m;
  }
  return io::read_cgns_mesh(s.file);
}

mesh::Mesh build_mesh(FlowMeshSpec& s) {
  mesh::Mesh m = generate_or_read_mesh(s);
  if (s.renumber) mesh::renumber_nodes(m, mesh::reverse_cuthill_mckee(m));
  return m;
}

void read_forces(const CaseTable& f, FlowCase& c) {
  ForceSpec& o = c.forces;
  o.file = f.get_string("file");
  o.patches = f.get_strings("patches");
  if (o.patches.empty()) f.fail("patches", "name at least one patch");
  for (const auto& name : o.patches) {
    if (std::find(c.mesh.patch_names.begin(), c.mesh.patch_names.end(), name) == c.mesh.patch_names.end())
      f.fail("patches", fmt::format("the mesh has no patch '{}'", name));
  }
  o.reference_point = f.get_vec3("reference_point", o.reference_point);
  o.speed = f.get_real("reference_speed", Range::positive());
  const bool cylinder = c.mesh.kind == FlowMeshSpec::Kind::square_cylinder;
  const auto& sc = c.mesh.cylinder;
  if (!cylinder && !f.has("reference_area"))
    f.fail("reference_area", "give reference_area (only the square-cylinder generator has a default)");
  if (!cylinder && !f.has("reference_length"))
    f.fail("reference_length", "give reference_length (only the square-cylinder generator has a default)");
  o.area = cylinder ? f.get_real("reference_area", sc.side * sc.side * sc.span, Range::positive())
                    : f.get_real("reference_area", Range::positive());
  o.length = cylinder ? f.get_real("reference_length", sc.side, Range::positive())
                      : f.get_real("reference_length", Range::positive());
}

}  // namespace

FlowCase read_flow_case(const std::string& path) {
  require(fs::exists(path), Location{path, 0, ""}, "case file not found");
  const CaseFile cf = CaseFile::from_file(path);
  const CaseTable root = cf.root();
  FlowCase c;
  c.path = path;
  const fs::path case_dir = fs::path(path).parent_path();
  c.mesh = read_mesh(root.table("mesh"), case_dir);
  // The patches of a mesh file are known only from the file. One process reads it whole, once,
  // here, and keeps it for the run. Several ranks read the patch names from its BCs and face
  // sections only (not the volume elements: no rank holds the whole mesh; the run reads it in
  // parts), unless the file has no face sections: then its patches come from the elements, and it
  // is read whole here.
  int mpi_ready = 0, processes = 1;
  MPI_Initialized(&mpi_ready);
  if (mpi_ready) MPI_Comm_size(MPI_COMM_WORLD, &processes);
  if (c.mesh.kind == FlowMeshSpec::Kind::file) {
    std::optional<std::vector<std::string>> names;
    if (processes > 1) names = io::read_cgns_patch_names(c.mesh.file);
    if (names) {
      c.mesh.patch_names = std::move(*names);
    } else {
      c.mesh.file_mesh = io::read_cgns_mesh(c.mesh.file);
      c.mesh.patch_names = c.mesh.file_mesh->patch_names;
    }
  }
  const CaseTable flow_table = root.table("flow");
  c.mesh.periodic = read_periodic_pairs(flow_table, c.mesh.patch_names);
  // The folded mesh has the non-periodic patches only: they are the ones that take conditions.
  std::vector<std::string> solver_patches;
  for (const auto& name : c.mesh.patch_names) {
    bool periodic = false;
    for (const auto& pair : c.mesh.periodic)
      periodic = periodic || name == pair.patch_a || name == pair.patch_b;
    if (!periodic) solver_patches.push_back(name);
  }
  c.flow = read_flow_settings(flow_table, solver_patches);
  if (const auto drive = flow_table.optional_table("driving")) {
    const bool gradient = drive->has("mean_pressure_gradient"), bulk = drive->has("bulk_velocity");
    if (gradient == bulk)
      drive->fail(gradient ? "bulk_velocity" : "",
                  "give exactly one of 'mean_pressure_gradient' and 'bulk_velocity'");
    if (c.mesh.periodic.empty())
      drive->fail(gradient ? "mean_pressure_gradient" : "bulk_velocity",
                  "a driving force needs a periodic mesh ([[flow.periodic]])");
    if (gradient) {
      c.driving.mode = DrivingSpec::Mode::acceleration;
      c.driving.acceleration = -drive->get_vec3("mean_pressure_gradient") / c.flow.density;
    } else {
      c.driving.mode = DrivingSpec::Mode::bulk_velocity;
      c.driving.bulk_velocity = drive->get_real("bulk_velocity");
      const Vec3 e = drive->get_vec3("direction", Vec3::UnitX());
      if (!(e.norm() > 0)) drive->fail("direction", "the direction must not be zero");
      c.driving.direction = e.normalized();
    }
  }
  read_les_settings(root, c.flow);  // [les], [wall_model]: none = laminar
  if (const auto frame = root.optional_table("frame")) {
    if (c.driving.mode != DrivingSpec::Mode::none)
      frame->fail("motion",
                  "[frame] and [flow.driving] exclude each other (the driving force is applied "
                  "through the frame)");
    c.flow.frame = motion::read_frame(*frame);
  }

  const CaseTable run = root.table("run");
  c.steps = read_count(run, "steps", 0, 1);
  c.end_time = run.get_real("end_time", 0.0, Range::positive());
  if (c.steps == 0 && c.end_time == 0) run.fail("steps", "give 'steps' or 'end_time' (or both) in [run]");
  const std::string initial =
      run.get_choice("initial_field", {"uniform", "taylor_green", "channel"}, "uniform");
  if (initial == "taylor_green") {
    c.initial_field.kind = InitialField::Kind::taylor_green;
    if (const auto tg = run.optional_table("taylor_green")) {
      c.initial_field.taylor_green_velocity = tg->get_real("velocity", 1.0);
      c.initial_field.taylor_green_length = tg->get_real("length", 1.0, Range::positive());
    }
  } else if (run.has("taylor_green")) {
    run.fail("taylor_green", "[run.taylor_green] is for initial_field = \"taylor_green\"");
  }
  if (initial == "channel") c.initial_field.kind = InitialField::Kind::channel;
  if (const auto ch = run.optional_table("channel")) {
    if (initial != "channel") ch->fail("profile", "[run.channel] is for initial_field = \"channel\"");
    c.initial_field.channel_power_law =
        ch->get_choice("profile", {"laminar", "power_law"}, "laminar") == "power_law";
    c.initial_field.channel_vortices = ch->get_real("vortices", 0.0, Range::closed(0, 1));
    if (ch->has("modes")) {
      const auto m = ch->get_reals("modes", 2, Range::closed(1, 1000));
      for (int k = 0; k < 2; ++k) {
        if (m[k] != std::floor(m[k])) ch->fail("modes", "the numbers of periods must be integers");
        c.initial_field.channel_modes[k] = static_cast<int>(m[k]);
      }
    }
  }
  c.initial_velocity = run.get_vec3("initial_velocity", c.initial_velocity);
  c.initial_perturbation = run.get_real("initial_perturbation", 0.0, Range::closed(0, 1));
  c.steady_tolerance = run.get_real("steady_tolerance", 0.0, Range::non_negative());
  c.steady_interval = read_count(run, "steady_interval", c.steady_interval, 1);
  c.progress_interval = read_count(run, "progress_interval", c.progress_interval, 1);

  if (const auto out = root.optional_table("output")) {
    c.output_dir = out->get_string("directory", c.output_dir);
    c.fields = out->get_string("fields", "");
    c.fields_interval = read_count(*out, "fields_interval", 0, 0);
    c.history = out->get_string("history", "");
    c.history_interval = read_count(*out, "history_interval", 1, 1);
    c.probes_file = out->get_string("probes", "");
    for (const auto& p : out->tables("probe")) {
      ProbeSpec probe{p.get_string("name"), p.get_vec3("point")};
      if (probe.name.empty() || probe.name.find_first_of(", \"") != std::string::npos)
        p.fail("name", "a probe name must be non-empty without commas, spaces or quotes");
      for (const auto& other : c.probes)
        if (other.name == probe.name) p.fail("name", fmt::format("a second probe called '{}'", probe.name));
      c.probes.push_back(probe);
    }
    if (!c.probes.empty() && c.probes_file.empty())
      out->fail("probe", "[[output.probe]] entries need output.probes = \"<file>.csv\"");
    if (c.probes.empty() && !c.probes_file.empty()) out->fail("probes", "no [[output.probe]] entries");
    if (const auto cl = out->optional_table("centrelines")) {
      c.centrelines.file = cl->get_string("file");
      c.centrelines.x = cl->get_real("x", c.centrelines.x);
      c.centrelines.y = cl->get_real("y", c.centrelines.y);
      c.centrelines.z = cl->get_real("z", c.centrelines.z);
    }
    if (const auto f = out->optional_table("forces")) {
      if (!c.mesh.periodic.empty())
        f->fail("file", "[output.forces] is not available on a periodic mesh ([[flow.periodic]])");
      read_forces(*f, c);
    }
    if (const auto st = out->optional_table("statistics")) {
      StatisticsSpec& o = c.statistics;
      o.energy = st->get_string("energy", "");
      o.profiles = st->get_string("profiles", "");
      const std::string axis = st->get_choice("axis", {"x", "y", "z"}, "y");
      o.axis = axis == "x" ? 0 : (axis == "y" ? 1 : 2);
      o.start_time = st->get_real("start_time", 0.0, Range::non_negative());
      o.interval = read_count(*st, "interval", 1, 1);
      if (o.energy.empty() && o.profiles.empty()) st->fail("energy", "give 'energy' or 'profiles' (or both)");
    }
    if (const auto ck = out->optional_table("checkpoint")) {
      c.checkpoint = ck->get_string("file");
      c.checkpoint_interval = read_count(*ck, "interval", 0, 0);
    }
  }
  cf.check_no_unknown_keys();
  return c;
}

std::uint64_t node_fingerprint(const std::vector<Vec3>& points) {
  std::uint64_t h = 14695981039346656037ull;
  for (const Vec3& x : points) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(x.data());
    for (std::size_t k = 0; k < 3 * sizeof(Real); ++k) h = (h ^ bytes[k]) * 1099511628211ull;
  }
  return h;
}

namespace {

/// The parallel layout, solver geometry and numbering of d.dm (several ranks).
void finish_distributed_domain(FlowDomain& d) {
  d.exchange.emplace(*d.dm);
  d.layout.emplace(make_parallel_layout(*d.dm, *d.exchange));
  d.geometry = fv::make_geometry(d.dm->mesh.points, d.dm->geometry, d.dm->num_owned);
  d.local_to_global = d.dm->local_to_global;
  d.fingerprint = node_fingerprint(d.dm->mesh.points);
}

}  // namespace

void build_flow_domain(FlowDomain& d, FlowMeshSpec& spec, const Communicator& comm) {
  // Several ranks: d.global and d.dual stay empty (see flow_case.hpp). A mesh file is read in parts,
  // partitioned in parallel and migrated; no rank holds the whole mesh. Its node numbering is the
  // file's: a renumbering (numbering = "rcm") needs the whole mesh.
  if (spec.kind == FlowMeshSpec::Kind::file && !spec.file_mesh && comm.size() > 1 && spec.periodic.empty()) {
    mesh::MeshPart part = io::read_cgns_mesh_part(spec.file, comm);
    require(part.patch_names == spec.patch_names, "the mesh's patches differ from those expected");
    d.num_global_elements = part.num_global_elements;
    d.read_in_parts = true;
    d.dm.emplace(mesh::distribute_parts(std::move(part), comm));
    finish_distributed_domain(d);
    return;
  }
  d.global = build_mesh(spec);
  d.num_global_elements = d.global.num_elements();
  require(d.global.patch_names == spec.patch_names, "the mesh's patches differ from those expected");
  if (comm.size() > 1 && spec.periodic.empty()) {
    // A generator's mesh (built whole on every rank): each rank keeps its slice only and frees the
    // global mesh before the partition and migration.
    mesh::MeshPart part = mesh::slice_mesh(d.global, comm);
    d.global = mesh::Mesh{};
    d.dm.emplace(mesh::distribute_parts(std::move(part), comm));
    finish_distributed_domain(d);
    return;
  }
  d.dual = mesh::build_dual_geometry(d.global);
  const auto& dual = d.dual;
  if (!spec.periodic.empty()) {
    require(comm.size() == 1, "a periodic mesh ([[flow.periodic]]) runs on one rank, not {}", comm.size());
    d.folded.emplace(mesh::fold_periodic(d.global, dual, spec.periodic));
    d.geometry = fv::make_geometry(*d.folded);
    d.local_to_global.resize(static_cast<std::size_t>(d.folded->num_nodes()));
    for (std::size_t n = 0; n < d.local_to_global.size(); ++n)
      d.local_to_global[n] = static_cast<GlobalIndex>(n);
    d.fingerprint = node_fingerprint(d.folded->points);
    return;
  }
  // One rank (several returned above).
  d.geometry = fv::make_geometry(d.global.points, dual);
  d.local_to_global.resize(static_cast<std::size_t>(d.global.num_nodes()));
  for (std::size_t n = 0; n < d.local_to_global.size(); ++n)
    d.local_to_global[n] = static_cast<GlobalIndex>(n);
  d.fingerprint = node_fingerprint(d.global.points);
}

}  // namespace vehaero::flow
