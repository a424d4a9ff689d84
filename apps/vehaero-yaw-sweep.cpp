// vehaero-yaw-sweep: the steady yaw sweep of the seed paper (Section 3.1): per yaw angle a steady LES
// of the truck in the duct with uniform oblique inflow, its loads about the CG averaged with
// batch-means standard errors, as the coefficient table of the quasi-steady model (aero/yaw_sweep.hpp).
//   vehaero-yaw-sweep CASE [--output-dir D] [--size S] [--angles 0,5,...] [--restart] [--petsc OPTS]
//
// In D: per angle yaw_<deg>deg/{loads.csv, checkpoint.<rank>of<ranks>, summary.csv}; then, from every
// finished angle in D, sweep_coefficients.csv, sweep_summary.csv (standard errors) and a plot. With
// [sweep] slices = N also per angle section_loads.csv (each slice's loads per step) and sections.csv,
// and sweep_sections.csv: the steady loads of N equal slices of the truck along its length
// (aero/sectional_loads.hpp, the strip model's table).
// SIGINT / SIGTERM: checkpoint, exit 128 + signal; --restart continues unfinished angles and skips
// finished ones (with a summary.csv), so angles may also run as separate jobs (--angles 10).
//
// Case file (unknown keys are errors naming file, line and key):
//   [mesh]   the keys of mesh::read_truck_in_duct_options (size, elements, [mesh.spacing], ...)
//   [flow]   flow/case_settings.hpp without [[flow.boundary]] (the sweep sets the boundaries)
//   [les], [wall_model]   the LES closure and wall law (flow::read_les_settings)
//   [sweep]  speed, angles_deg, skip_flow_throughs, average_flow_throughs, batches, wall_model
//            ("spalding" | "no_slip"), upwind_box, upwind_gap, reference_area, reference_length,
//            slices (0: none)
//   [output] directory, progress_interval, checkpoint_interval, plot_script, provisional
#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "vehaero/aero/sectional_loads.hpp"
#include "vehaero/aero/yaw_sweep.hpp"
#include "vehaero/core/atomic_file.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/coupler/les_aero_model.hpp"
#include "vehaero/flow/case_settings.hpp"
#include "vehaero/io/csv_writer.hpp"
#include "vehaero/mesh/renumber.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"

namespace {
using namespace vehaero;
namespace fs = std::filesystem;
constexpr double deg = 3.14159265358979323846 / 180.0;

struct SweepCase {
  std::string path;
  mesh::TruckInDuctOptions mesh;
  flow::FlowSettings flow;
  std::vector<double> angles_deg;
  int slices = 0;
  aero::YawSweepProvenance how;  // inflow, window (flow-through times of L), batches, reference
  std::string output_dir = "yaw_sweep", plot_script, provisional;
  long progress_interval = 50, checkpoint_interval = 500;
};

SweepCase read_case(const std::string& path) {
  require(fs::exists(path), Location{path, 0, ""}, "case file not found");
  const CaseFile cf = CaseFile::from_file(path);
  const CaseTable root = cf.root();
  SweepCase c;
  c.path = path;
  c.mesh = mesh::read_truck_in_duct_options(root.table("mesh"));
  c.flow = flow::read_flow_settings(root.table("flow"), {});  // no patches: the sweep sets them
  flow::read_les_settings(root, c.flow);
  const CaseTable s = root.table("sweep");
  aero::YawSweepProvenance& h = c.how;
  h.inflow.speed = s.get_real("speed", h.inflow.speed, Range::positive());
  c.angles_deg = s.get_reals("angles_deg", 0, Range::closed(-90, 90));
  if (c.angles_deg.empty()) s.fail("angles_deg", "give at least one angle");
  h.skip_flow_throughs = s.get_real("skip_flow_throughs", h.skip_flow_throughs, Range::non_negative());
  h.average_flow_throughs = s.get_real("average_flow_throughs", h.average_flow_throughs, Range::positive());
  h.batches = static_cast<int>(s.get_int("batches", h.batches, Range::closed(2, 1000)));
  h.inflow.wall_model = s.get_choice("wall_model", {"spalding", "no_slip"}, "spalding") == "spalding";
  h.inflow.upwind_box = s.get_bool("upwind_box", true);
  h.inflow.leeward_outlet = s.get_choice("leeward_wall", {"outlet", "free_slip"}, "outlet") == "outlet";
  h.inflow.upwind_gap = s.get_real("upwind_gap", h.inflow.upwind_gap, Range::non_negative());
  h.reference.area = s.get_real("reference_area", h.reference.area, Range::positive());
  h.reference.length = s.get_real("reference_length", h.reference.length, Range::positive());
  c.slices = static_cast<int>(s.get_int("slices", 0, Range::closed(0, 100)));
  if (const auto o = root.optional_table("output")) {
    c.output_dir = o->get_string("directory", c.output_dir);
    c.progress_interval = o->get_int("progress_interval", c.progress_interval, Range::at_least(1));
    c.checkpoint_interval = o->get_int("checkpoint_interval", c.checkpoint_interval, Range::at_least(0));
    const auto in_case = [&](const std::string& p) { return p.empty() ? p : resolve_case_path(path, p); };
    c.plot_script = in_case(o->get_string("plot_script", ""));
    c.provisional = in_case(o->get_string("provisional", ""));
  }
  cf.check_no_unknown_keys();
  return c;
}

volatile std::sig_atomic_t g_stop = 0;
extern "C" void request_stop(int signal) {
  g_stop = signal;
}

std::string hms(double s) {
  return s < 120 ? fmt::format("{:.0f} s", s) : fmt::format("{:.1f} min", s / 60);
}

std::string angle_dir(const SweepCase& c, double a) {
  return (fs::path(c.output_dir) / fmt::format("yaw_{:g}deg", a)).string();
}

// Equal slices over the truck's length (its front at the largest x).
aero::VehicleSlices truck_slices(const mesh::TruckInDuct& duct, int count) {
  return aero::VehicleSlices::uniform(duct.truck.hi.x(), duct.truck.lo.x(), count);
}

void write_slice_row(io::CsvWriter& out, const std::vector<aero::LoadSeries>& slices, std::size_t i) {
  std::vector<double> row = {slices[0].time[i]};
  for (const auto& s : slices)
    for (const auto& comp : s.component) row.push_back(comp[i]);
  out.write_row(row);
}

// The rows of an earlier segment's section_loads.csv (or of its ".partial", when newer) up to a
// checkpoint's time.
std::vector<aero::LoadSeries> earlier_slice_series(const std::string& history, int count, double up_to) {
  std::string from = fs::exists(history) ? history : "";
  const std::string partial = history + ".partial";
  if (fs::exists(partial) && (from.empty() || fs::last_write_time(partial) > fs::last_write_time(from)))
    from = partial;
  std::vector<aero::LoadSeries> s(static_cast<std::size_t>(count));
  if (from.empty()) return s;
  const io::CsvTable t = io::read_csv(from);
  require(t.columns == aero::sectional_history_columns(count), Location{from, 0, ""},
          "not the sectional history of {} slices", count);
  for (const auto& r : t.rows) {
    if (r[0] > up_to) break;
    for (std::size_t k = 0; k < s.size(); ++k) {
      AeroLoads l;
      for (int q = 0; q < 3; ++q) {
        l.force[q] = r[1 + 6 * k + static_cast<std::size_t>(q)];
        l.moment[q] = r[4 + 6 * k + static_cast<std::size_t>(q)];
      }
      s[k].add(r[0], l);
    }
  }
  return s;
}

struct Progress {
  std::size_t angles_left = 0;  // after this one
  double sweep_wall = 0;        // wall seconds so far
};

/// One angle; returns 0, or 128 + signal when stopped (checkpoint written).
int run_angle(const SweepCase& c, const mesh::TruckInDuct& duct, double a, bool restart,
              const Communicator& comm, Progress& progress) {
  const std::string dir = angle_dir(c, a),
                    ck = fmt::format("{}/checkpoint.{}of{}", dir, comm.rank(), comm.size());
  if (comm.is_root() && !fs::create_directories(dir) && !restart)
    fs::remove(dir + "/summary.csv");  // an earlier result must not outlive a new start
  flow::FlowSettings settings = c.flow;
  const VehicleMotion motion =
      aero::set_oblique_inflow_in_truck_frame(settings, a * deg, c.how.inflow, duct.domain, duct.truck,
                                              c.mesh.spacing.near_spacing / c.mesh.spacing.size);
  const Vec3 u = aero::oblique_inflow_velocity(a * deg, c.how.inflow.speed);
  const double rho = settings.density;
  coupler::LesAeroOptions options;
  options.yaw_motion = false;  // the truck is not yawed: body axes = duct axes
  if (c.slices > 0) options.slices = truck_slices(duct, c.slices);
  coupler::LesAerodynamicModel model(duct.mesh, std::move(settings), options, comm);
  model.initialize(motion);
  aero::LoadSeries series;
  std::vector<aero::LoadSeries> slice_series(static_cast<std::size_t>(c.slices));
  const std::string history = dir + "/loads.csv", slice_history = dir + "/section_loads.csv";
  if (restart && fs::exists(ck)) {
    std::ifstream in(ck, std::ios::binary);
    model.restore_state(in);
    series = aero::earlier_load_series(history, model.state().time);
    if (c.slices > 0) slice_series = earlier_slice_series(slice_history, c.slices, model.state().time);
  }
  std::optional<aero::LoadHistoryWriter> out;
  std::optional<io::CsvWriter> slice_out;
  if (comm.is_root()) {
    out.emplace(history, rho, c.how.reference,
                std::vector<std::string>{fmt::format(
                    "vehaero-yaw-sweep {}: yaw {:g} deg, U = {} m/s, loads about the CG, body = duct axes",
                    c.path, a, c.how.inflow.speed)});
    for (std::size_t i = 0; i < series.size(); ++i)
      out->write(series.time[i], series.loads(i), c.how.inflow.speed);
    if (c.slices > 0) {
      slice_out.emplace(
          slice_history, aero::sectional_history_columns(c.slices),
          std::vector<std::string>{fmt::format(
              "vehaero-yaw-sweep {}: yaw {:g} deg, loads of each slice about the CG, body axes", c.path, a)},
          io::CsvWriter::round_trip);
      const std::size_t kept = slice_series.empty() ? 0 : slice_series[0].size();
      for (std::size_t i = 0; i < kept; ++i) write_slice_row(*slice_out, slice_series, i);
    }
  }
  const double flow_through = c.mesh.truck.length / c.how.inflow.speed;
  const double t_skip = c.how.skip_flow_throughs * flow_through,
               t_end = (c.how.skip_flow_throughs + c.how.average_flow_throughs) * flow_through;
  const long long nodes = comm.sum(static_cast<long long>(model.mesh().num_owned));
  if (comm.is_root())
    fmt::print("yaw {:g} deg: {} nodes, U = ({:.4f}, {:.4f}, 0) m/s, average over ({:.4g}, {:.4g}] s{}\n", a,
               nodes, u.x(), u.y(), t_skip, t_end,
               series.size() == 0 ? "" : fmt::format(", continued at t = {:.6g} s", model.state().time));
  const auto save = [&]() {
    AtomicFile f(ck, std::ios::out | std::ios::trunc | std::ios::binary);
    model.save_state(f.stream());
    f.commit();
    if (out) out->flush();
    if (slice_out) slice_out->flush();
  };
  WallTimer interval;
  long steps = 0;
  int stop = 0;
  while (model.state().time < t_end * (1 - 1e-12)) {
    VehicleMotion m = motion;
    const double dt = std::min(model.max_time_step(), t_end - model.state().time);
    m.time = model.state().time + dt;
    model.advance(m, dt);
    ++steps;
    const AeroLoads& l = model.loads();
    series.add(model.state().time, l);
    if (out) out->write(model.state().time, l, c.how.inflow.speed);
    for (std::size_t k = 0; k < slice_series.size(); ++k)
      slice_series[k].add(model.state().time, model.sectional_loads()[k]);
    if (slice_out) write_slice_row(*slice_out, slice_series, slice_series[0].size() - 1);
    stop = static_cast<int>(comm.max(static_cast<long long>(g_stop)));
    const long step = model.state().step;
    if (c.checkpoint_interval > 0 && step % c.checkpoint_interval == 0 && stop == 0) save();
    if (step % c.progress_interval == 0 || stop != 0) {
      const double wall = interval.seconds(), per_step = wall / static_cast<double>(steps);
      progress.sweep_wall += wall;
      interval.restart();
      steps = 0;
      const auto& r = model.last_report();
      const double left = (t_end - model.state().time) / r.dt * per_step;
      if (comm.is_root())
        fmt::print(
            "yaw {:g}  step {:>6d}  t {:.4f} s  dt {:.3e}  Co {:.3f}  p_iter {:>4d}  wall/step {:.3e} s  ETA "
            "{} (sweep {})\n",
            a, step, model.state().time, r.dt, r.courant, r.pressure.iterations, per_step, hms(left),
            hms(left + progress.angles_left * t_end / r.dt * per_step));
      std::fflush(stdout);
    }
    if (stop != 0) break;
  }
  progress.sweep_wall += interval.seconds();
  if (stop != 0 || c.checkpoint_interval > 0) save();
  if (out) out->close();
  if (slice_out) slice_out->close();
  if (stop != 0) {
    if (comm.is_root())
      fmt::print(
          "vehaero-yaw-sweep: stopped by signal {} at yaw {:g} deg, t = {:.6g} s; continue with --restart\n",
          stop, a, model.state().time);
    return 128 + stop;
  }
  const aero::SweepPoint p = aero::average_sweep_point(a * deg, series, t_skip, t_end, c.how.batches, rho,
                                                       c.how.inflow.speed, c.how.reference);
  if (comm.is_root()) {
    aero::write_yaw_sweep_summary(dir + "/summary.csv", {p},
                                  {fmt::format("vehaero-yaw-sweep {}, yaw {:g} deg", c.path, a)});
    fmt::print("yaw {:g} deg done: {} (batch lag-1 correlation <= {:.2f})\n", a, aero::describe(p),
               p.max_lag1);
    if (c.slices > 0) {
      std::vector<aero::SweepPoint> sections;
      for (const auto& ss : slice_series)
        sections.push_back(aero::average_sweep_point(a * deg, ss, t_skip, t_end, c.how.batches, rho,
                                                     c.how.inflow.speed, c.how.reference));
      aero::write_sectional_table(dir + "/sections.csv", options.slices, {sections}, c.how.reference,
                                  {fmt::format("vehaero-yaw-sweep {}, yaw {:g} deg, per slice", c.path, a)});
    }
  }
  return 0;
}

/// The table from every finished angle in the output directory (rank 0).
void write_tables(const SweepCase& c, const std::string& command, Index nodes) {
  const std::vector<aero::SweepPoint> points = aero::collect_yaw_sweep_summaries(c.output_dir);
  if (points.empty()) return;  // none finished yet
  aero::YawSweepProvenance how = c.how;
  how.command = command;
  how.mesh_size = c.mesh.spacing.size;
  how.nodes = nodes;
  how.flow_through_time = c.mesh.truck.length / c.how.inflow.speed;
  how.air_density = c.flow.density;
  const std::vector<std::string> notes = aero::yaw_sweep_notes(how, points);
  const std::string table = c.output_dir + "/sweep_coefficients.csv";
  aero::write_yaw_sweep_table(table, points, notes);
  aero::write_yaw_sweep_summary(c.output_dir + "/sweep_summary.csv", points, notes);
  if (c.slices > 0) {  // the sectional table from every finished angle's sections.csv
    std::vector<std::vector<aero::SweepPoint>> sections;
    aero::VehicleSlices slices;
    for (const auto& e : fs::directory_iterator(c.output_dir))
      if (e.is_directory() && fs::exists(e.path() / "sections.csv")) {
        aero::SectionalTable t = aero::read_sectional_table((e.path() / "sections.csv").string());
        slices = t.slices;
        for (auto& angle : t.sections) sections.push_back(std::move(angle));
      }
    if (!sections.empty()) {
      std::vector<std::string> section_notes = notes;
      section_notes.push_back(fmt::format(
          "Per slice: {} equal slices of the truck along x (slice 0 at the front), each slice's loads about "
          "the CG as coefficients with the vehicle's S and l; they add up to the table's.",
          slices.count()));
      aero::write_sectional_table(c.output_dir + "/sweep_sections.csv", slices, sections, c.how.reference,
                                  section_notes);
      fmt::print("  sectional loads of {} slices at {} angle(s) in {}/sweep_sections.csv\n", slices.count(),
                 sections.size(), c.output_dir);
    }
  }
  fmt::print("vehaero-yaw-sweep: {} angle(s) in {}\n", points.size(), table);
  fmt::print("  {}\n", aero::describe_fits(table));  // the quasi-steady model's reader and fits
  if (!c.plot_script.empty()) {
    const std::string cmd =
        // Debian's python3 has matplotlib (scripts/setup.sh); one earlier on PATH may not.
        fmt::format("{} '{}' '{}' --summary '{}' {} -o '{}/sweep_coefficients.png'",
                    fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3", c.plot_script, table,
                    c.output_dir + "/sweep_summary.csv",
                    c.provisional.empty() ? "" : "--provisional '" + c.provisional + "'", c.output_dir);
    if (std::system(cmd.c_str()) != 0) fmt::print("  plot failed: {}\n", cmd);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Steady LES yaw sweep of the truck in the duct (coefficient table for the quasi-steady model)"};
  std::string case_path, output_dir, petsc;
  double size = 0;
  std::vector<double> angles;
  bool restart = false;
  app.add_option("case", case_path, "TOML case file (e.g. examples/crosswind_truck/sweep.toml)")->required();
  app.add_option("--output-dir", output_dir, "override [output] directory");
  app.add_option("--size", size, "override [mesh] size")->check(CLI::PositiveNumber);
  app.add_option("--angles", angles, "yaw angles in degrees, e.g. 0,5,10")
      ->delimiter(',')
      ->check(CLI::Range(-90.0, 90.0));
  app.add_flag("--restart", restart, "continue unfinished angles from their checkpoints, skip finished ones");
  app.add_option("--petsc", petsc, "PETSc options (the pressure prefix)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::string command = "vehaero-yaw-sweep";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  Environment env(argc, argv);
  const Communicator world = env.world();
  if (!petsc.empty()) Environment::add_petsc_options(petsc);
  SweepCase c;
  try {  // the same on every rank, so each exits
    c = read_case(case_path);
    if (size > 0) c.mesh.spacing.size = size;
    if (!output_dir.empty()) c.output_dir = output_dir;
    if (!angles.empty()) c.angles_deg = angles;
  } catch (const Error& e) {
    if (world.is_root()) fmt::print(stderr, "vehaero-yaw-sweep: error: {}\n", e.what());
    return 1;
  }
  try {
    // Handlers first: a signal during the mesh generation (seconds on a loaded machine) then stops
    // the run after its first step with a checkpoint instead of killing it without one.
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
    mesh::TruckInDuct duct = mesh::make_truck_in_duct(c.mesh);
    mesh::renumber_nodes(duct.mesh, mesh::reverse_cuthill_mckee(duct.mesh));
    Progress progress;
    for (std::size_t i = 0; i < c.angles_deg.size(); ++i) {
      const double a = c.angles_deg[i];
      if (restart && fs::exists(angle_dir(c, a) + "/summary.csv")) {
        if (world.is_root()) fmt::print("yaw {:g} deg: finished earlier, skipped\n", a);
        continue;
      }
      progress.angles_left = c.angles_deg.size() - i - 1;
      const int rc = run_angle(c, duct, a, restart, world, progress);
      if (rc != 0) return rc;
    }
    if (world.is_root()) {
      write_tables(c, command, duct.mesh.num_nodes());
      fmt::print("vehaero-yaw-sweep: wall time {}\n", hms(progress.sweep_wall));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    fmt::print(stderr, "vehaero-yaw-sweep: error: {}\n", e.what());
    if (world.size() > 1) Environment::abort_all(e.what());
    return 1;
  }
}
