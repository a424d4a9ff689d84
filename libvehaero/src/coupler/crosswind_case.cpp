#include "vehaero/coupler/crosswind_case.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <fstream>
#include <limits>

#include <fmt/format.h>

#include "vehaero/core/atomic_file.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/coupler/coupled_run.hpp"
#include "vehaero/coupler/crosswind_record.hpp"
#include "vehaero/coupler/truck_vehicle_model.hpp"
#include "vehaero/flow/case_settings.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/io/cgns.hpp"
#include "vehaero/io/csv_writer.hpp"
#include "vehaero/io/gather.hpp"
#include "vehaero/mesh/renumber.hpp"
#include "vehaero/motion/mesh_deformation.hpp"

namespace vehaero::coupler {
namespace fs = std::filesystem;
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void request_stop(int signal) {
  g_stop_signal = signal;
}

std::string rank_file(const fs::path& base, const Communicator& comm) {
  return fmt::format("{}.{}of{}", base.string(), comm.rank(), comm.size());
}

// The truck running straight at its speed through X = initial_X at t = 0 (the precursor's motion).
VehicleMotion straight_motion(const vehicle::TruckModel& truck, double initial_X, double t) {
  VehicleMotion m = truck.motion();
  m.time = t;
  m.X = initial_X + m.U * t;
  m.Y = 0;
  m.yaw = m.yaw_rate = m.V = 0;
  m.ax_earth = m.ay_earth = m.yaw_acceleration = 0;
  return m;
}

// One CGNS file of the moved mesh at a snapshot instant (rank 0 writes what every rank gathers).
void write_snapshot(const fs::path& path, const mesh::Mesh& global, const LesAerodynamicModel& model,
                    const Vec3& frame_velocity, double time, double q_ref) {
  const auto& dm = model.mesh();
  const auto& st = model.state();
  const Index nl = dm.num_nodes();
  const auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.velocity);
  const auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.pressure);
  std::vector<Real> u(static_cast<std::size_t>(3 * nl)), x(static_cast<std::size_t>(3 * nl)),
      p(static_cast<std::size_t>(nl));
  const auto& pos = model.moving_mesh().positions();
  for (Index n = 0; n < nl; ++n) {
    const auto k = static_cast<std::size_t>(n);
    for (int c = 0; c < 3; ++c) {
      u[3 * k + static_cast<std::size_t>(c)] = hu(n, c);
      x[3 * k + static_cast<std::size_t>(c)] = pos[k][c];
    }
    p[k] = hp(n);
  }
  const auto gu = io::gather_node_field(dm, u.data(), 3), gx = io::gather_node_field(dm, x.data(), 3),
             gp = io::gather_node_field(dm, p.data(), 1);
  if (dm.comm.rank() != 0) return;
  mesh::Mesh moved = global;
  const auto ng = static_cast<std::size_t>(moved.num_nodes());
  std::vector<Vec3> velocity(ng), earth(ng);
  std::vector<Real> v2(ng), cp(ng);
  for (std::size_t n = 0; n < ng; ++n) {
    moved.points[n] = Vec3(gx[3 * n], gx[3 * n + 1], gx[3 * n + 2]);
    velocity[n] = Vec3(gu[3 * n], gu[3 * n + 1], gu[3 * n + 2]);
    earth[n] = velocity[n] + frame_velocity;  // the rest frame's velocity (the paper's v_2 is its y)
    v2[n] = earth[n][1];
    cp[n] = gp[n] / q_ref;
  }
  io::CgnsSolutionWriter w(path.string(), moved);
  w.begin_step(time, 0);
  w.write_scalar("Pressure", gp);
  w.write_scalar("Cp", cp);
  w.write_scalar("LateralVelocityEarth", v2);
  w.write_vector("Velocity", velocity);
  w.write_vector("VelocityEarth", earth);
  w.finalize();
}

}  // namespace

CrosswindCase read_crosswind_case(const std::string& path) {
  require(fs::exists(path), Location{path, 0, ""}, "case file not found");
  const CaseFile cf = CaseFile::from_file(path);
  const CaseTable root = cf.root();
  CrosswindCase c;
  c.path = path;
  c.title = root.get_string("title", "coupled crosswind run");
  c.mesh = mesh::read_truck_in_duct_options(root.table("mesh"));

  const CaseTable f = root.table("flow");
  c.flow.density = f.get_real("density", 1.225, Range::positive());
  c.flow.kinematic_viscosity = f.get_real("kinematic_viscosity", 1.5e-5, Range::non_negative());
  c.flow.upwind_fraction = f.get_real("upwind_fraction", 0.05, Range::closed(0, 1));
  c.flow.time_step.target_courant = f.get_real("courant", 0.5, Range::positive());
  c.flow.pressure.rtol = f.get_real("rtol", 1e-6, Range::positive());
  c.wall_model = f.get_choice("wall_model", {"spalding", "no_slip"}, "spalding") == "spalding";
  c.upwind_box = f.get_bool("upwind_box", true);
  flow::read_les_settings(root, c.flow);

  c.gust = aero::read_gust_shape(root.table("crosswind"));
  const CaseTable veh = root.table("vehicle");
  c.vehicle_file = resolve_case_path(path, veh.get_string("parameters"));
  c.initial_X = veh.get_real("initial_X", 0.0);
  if (const auto m = root.optional_table("motion")) {
    const motion::MotionOptions mo = motion::read_motion_options(*m);
    c.les.key_frames = mo.key_frames;
    c.les.blend = mo.blend;
  }
  const CaseTable run = root.table("run");
  c.precursor = run.get_real("precursor", c.precursor, Range::non_negative());
  c.duration = run.get_real("duration", c.duration, Range::positive());
  c.max_time_step = run.get_real("max_time_step", c.max_time_step, Range::positive());
  c.output_interval = run.get_real("output_interval", c.output_interval, Range::positive());
  c.progress_interval = run.get_real("progress_interval", c.progress_interval, Range::positive());
  if (const auto out = root.optional_table("output"))
    if (out->has("snapshots")) c.snapshots = out->get_reals("snapshots", 0, Range::non_negative());
  cf.check_no_unknown_keys();
  c.truck = vehicle::TruckParameters::from_file(c.vehicle_file);
  c.truck.validate();
  return c;
}

int run_crosswind(const CrosswindCase& c, const CrosswindRunOptions& options, const Communicator& comm) {
  const bool root = comm.rank() == 0;
  const WallTimer wall;
  prepare_output_directory(options.output_dir.string());

  // The mesh in the truck's frame (origin at the CG), renumbered for cache locality.
  mesh::TruckInDuct domain = mesh::make_truck_in_duct(c.mesh);
  mesh::renumber_nodes(domain.mesh, mesh::reverse_cuthill_mckee(domain.mesh));

  // The paper's boundary conditions: inlet and windward wall take the earth-frame air (the gust),
  // which the frame shifts by -V(t); free-slip top and road; gradient-free outlet behind the truck.
  // The leeward wall is an outlet too (the paper's Fig. 4 does not say): the crosswind that enters
  // through the windward wall leaves there, instead of being turned round to the rear outlet.
  flow::FlowSettings settings = c.flow;
  const auto track = std::make_shared<CgTrack>();
  const auto air = aero::gust_inlet_velocity(c.gust, [track](Real t) { return track->position(t); });
  settings.boundary["inlet"] = flow::BoundaryCondition::velocity_inlet(air);
  settings.boundary["side_windward"] = flow::BoundaryCondition::velocity_inlet(air);
  settings.boundary["outlet"] = flow::BoundaryCondition::outlet();
  settings.boundary["side_leeward"] = flow::BoundaryCondition::outlet();
  for (const char* p : {"top", "bottom"}) settings.boundary[p] = flow::BoundaryCondition::free_slip();
  settings.boundary["vehicle"] =
      c.wall_model ? flow::BoundaryCondition::wall_modelled() : flow::BoundaryCondition::no_slip();
  if (c.upwind_box) settings.convection = aero::upwind_region_ahead_of_truck(domain.domain, domain.truck);
  LesAerodynamicModel model(domain.mesh, settings, c.les, comm, track);
  if (root)
    fmt::print("vehaero-crosswind: {}\n  {} nodes on {} rank(s); precursor {} s, coupled run {} s\n", c.title,
               domain.mesh.num_nodes(), comm.size(), c.precursor, c.duration);

  vehicle::TruckModel truck(c.truck, *vehicle::make_tyre_model(c.truck.tyres));
  vehicle::TruckState start = truck.straight_running();
  start.X = c.initial_X;
  start.time = 0;
  truck.reset(start);

  const fs::path precursor_ckpt = options.output_dir / "precursor.checkpoint";
  const fs::path coupled_ckpt = options.output_dir / "coupled.checkpoint";
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  const auto stop_requested = [&] { return comm.max(static_cast<double>(g_stop_signal)) > 0; };
  const auto progress = [&](const char* phase, double t, double t_end, double step_wall, double elapsed) {
    if (!root) return;
    const auto& r = model.last_report();
    const double eta = r.dt > 0 ? (t_end - t) / r.dt * step_wall : 0.0;
    const AeroLoads& l = model.loads();
    fmt::print(
        "  {} t {:7.3f} s  dt {:.3e}  Co {:.2f}  p_iter {:4d}  wall/step {:.3e} s  ETA {:.1f} min  Fx "
        "{:7.0f} N  Fy "
        "{:7.0f} N  Mz {:8.0f} N m  (wall {:.1f} min)\n",
        phase, t, r.dt, r.courant, r.pressure.iterations, step_wall, eta / 60, l.force.x(), l.force.y(),
        l.moment.z(), elapsed / 60);
    std::fflush(stdout);
  };

  // 1. Precursor (or its checkpoint, or a coupled checkpoint to continue from).
  const bool continuing = !options.restart.empty();
  if (continuing) {
    std::ifstream in(rank_file(options.restart, comm), std::ios::binary);
    require(in.good(), Location{rank_file(options.restart, comm), 0, ""}, "cannot open the checkpoint");
    model.initialize(straight_motion(truck, c.initial_X, -c.precursor));
    try {
      model.restore_state(in);
      truck.restore(in);
    } catch (const Error& e) {  // name the file: a checkpoint of another case, size or rank count
      throw Error(Location{rank_file(options.restart, comm), 0, ""}, e.what());
    }
    if (root)
      fmt::print("  restarted at t = {} s from {}\n", model.state().time, rank_file(options.restart, comm));
  } else if (std::ifstream in(rank_file(precursor_ckpt, comm), std::ios::binary); in.good()) {
    model.initialize(straight_motion(truck, c.initial_X, -c.precursor));
    try {
      model.restore_state(in);
    } catch (const Error& e) {
      throw Error(Location{rank_file(precursor_ckpt, comm), 0, ""},
                  fmt::format("{} (remove it to run the precursor again)", e.what()));
    }
    require(std::abs(model.state().time) < 1e-9, Location{rank_file(precursor_ckpt, comm), 0, ""},
            "the precursor checkpoint ends at t = {} s, not 0", model.state().time);
    if (root) fmt::print("  precursor: reused {}\n", rank_file(precursor_ckpt, comm));
  } else {
    model.initialize(straight_motion(truck, c.initial_X, -c.precursor));
    double t = -c.precursor, next = t;
    WallTimer step_timer;
    while (t < -1e-12 && !g_stop_signal) {
      // Equal steps to t = 0 (a last sliver of a step would make the pressure jump by div / dt).
      const double limit = std::min(c.max_time_step, model.max_time_step());
      const double dt = -t / std::ceil(-t / limit - 1e-9);
      step_timer.restart();
      try {
        model.advance(straight_motion(truck, c.initial_X, t + dt), dt);
      } catch (const flow::DivergenceError& e) {
        throw flow::DivergenceError(e.where(), "precursor: " + e.message() +
                                                   "; no checkpoint was written (the precursor's is written "
                                                   "at its end)");
      }
      t = model.state().time;
      if (t >= next - 1e-12) {
        progress("precursor", t, 0.0, step_timer.seconds(), wall.seconds());
        next += c.progress_interval;
      }
      if (stop_requested()) break;
    }
    if (t < -1e-12) {
      if (root)
        fmt::print("  stopped during the precursor (signal {}); run again to start it anew\n", g_stop_signal);
      return 128 + static_cast<int>(g_stop_signal);
    }
    AtomicFile f(rank_file(precursor_ckpt, comm), std::ios::out | std::ios::trunc | std::ios::binary);
    model.save_state(f.stream());
    f.commit();
  }
  if (!continuing) {  // the truck starts straight under the precursor's loads
    truck.reset(start, model.loads());
    truck.trim_speed_control(model.loads());
  }

  // 2. The coupled run.
  TruckVehicleModel vehicle(std::move(truck));
  const vehicle::TruckModel& tm = vehicle.truck();
  CoupledRun run(model, vehicle, {c.max_time_step, c.duration});
  std::unique_ptr<io::CsvWriter> csv;
  const fs::path csv_path = options.output_dir / "coupled.csv";
  std::vector<std::vector<double>> kept_rows;
  if (root && continuing && fs::exists(csv_path)) {
    const io::CsvTable old = io::read_csv(csv_path.string());
    for (const auto& r : old.rows)
      if (r[0] <= tm.state().time + 1e-9) kept_rows.push_back(r);
  }
  if (root) {
    csv = std::make_unique<io::CsvWriter>(
        csv_path.string(), crosswind_columns(),
        crosswind_comments(fmt::format("vehaero-crosswind (coupled LES) time series of {}", c.path)),
        io::CsvWriter::round_trip);
    for (const auto& r : kept_rows) csv->write_row(r);
  }
  Peak Y, yaw, yaw_rate, A, Fy, Mz;
  // Rows at the first step at or after k * output_interval (a product, not a running sum, so a
  // continued run writes the rows an uninterrupted one would).
  long rows = static_cast<long>(kept_rows.size());
  double next_progress = tm.state().time;
  std::size_t next_snapshot = 0;
  while (next_snapshot < c.snapshots.size() && c.snapshots[next_snapshot] < tm.state().time - 1e-9)
    ++next_snapshot;
  const double q_ref = 0.5 * c.flow.density * tm.state().U * tm.state().U;
  std::vector<double> row;
  WallTimer step_timer;
  // Where a coupled step's time goes: the flow by phase, the loads, and the rest of the step (the
  // truck's RK4 step, the exchange, outputs), summed over the coupled steps.
  PhaseTimers split;
  run.add_observer([&](const StepRecord& r) {
    if (r.step > 0) {
      model.last_report().times.accumulate(split);
      split.add("loads", model.last_loads_seconds());
      split.add("vehicle and outputs", step_timer.seconds() - model.last_advance_seconds());
    }
    const auto& st = tm.state();
    const double vcw = c.gust->velocity(st.X, r.time);
    const aero::RelativeAir rel = aero::relative_air(r.motion, 0.0, vcw);
    Y.offer(st.Y, r.time);
    yaw.offer(st.yaw, r.time);
    yaw_rate.offer(st.yaw_rate, r.time);
    A.offer(st.A, r.time);
    Fy.offer(r.loads.force.y(), r.time);
    Mz.offer(r.loads.moment.z(), r.time);
    const bool last = r.time >= c.duration - 1e-9;
    if (root && (r.time >= static_cast<double>(rows) * c.output_interval - 1e-9 || last) &&
        !(continuing && r.step == 0)) {
      crosswind_row(r.time, tm, rel, vcw, r.loads, row);
      csv->write_row(row);
      ++rows;
    }
    if (next_snapshot < c.snapshots.size() && r.time >= c.snapshots[next_snapshot] - 1e-9) {
      const fs::path snap =
          options.output_dir / fmt::format("snapshot_t{:.2f}.cgns", c.snapshots[next_snapshot]);
      write_snapshot(snap, domain.mesh, model, Vec3(r.motion.Xdot(), r.motion.Ydot(), 0), r.time, q_ref);
      ++next_snapshot;
    }
    if (root && (r.time >= next_progress - 1e-9 || last)) {
      progress("coupled  ", r.time, c.duration, step_timer.seconds(), wall.seconds());
      fmt::print("             X {:7.2f} m  Y {:7.3f} m  psi {:6.2f} deg  A {:7.2f} deg{}\n", st.X, st.Y,
                 st.yaw * kDeg, st.A * kDeg, tm.report().driver_active ? "  (driver)" : "");
      next_progress += c.progress_interval;
    }
    step_timer.restart();
  });
  run.initialize();
  bool stopped = false;
  const std::string good_checkpoint =
      rank_file(continuing ? fs::path(options.restart) : precursor_ckpt, comm);
  while (run.ongoing()) {
    try {
      run.step();
    } catch (const flow::DivergenceError& e) {
      // The coupled checkpoint is written at the end only: the last good one is where this run began.
      throw flow::DivergenceError(
          e.where(), fmt::format("coupled run: {}; the last good checkpoint is {}, written before it "
                                 "(no coupled checkpoint of this run is written)",
                                 e.message(), good_checkpoint));
    }
    if (stop_requested()) {
      stopped = true;
      break;
    }
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  {
    AtomicFile f(rank_file(coupled_ckpt, comm), std::ios::out | std::ios::trunc | std::ios::binary);
    model.save_state(f.stream());
    vehicle.save_state(f.stream());
    f.commit();
  }
  if (root) {
    csv->close();
    AtomicFile f((options.output_dir / "coupled_summary.toml").string());
    auto& o = f.stream();
    o << fmt::format("# Summary of the coupled LES run of {} ({}); angles in degrees, SI units otherwise.\n",
                     c.path, c.title);
    o << fmt::format("nodes = {}\nranks = {}\nsteps = {}\nend_time = {}\nwall_seconds = {:.1f}\n",
                     domain.mesh.num_nodes(), comm.size(), run.steps(), run.time(), wall.seconds());
    o << fmt::format("peak_deviation_Y = {:.6f}\npeak_deviation_t = {:.4f}\n", Y.value, Y.time);
    o << fmt::format("peak_yaw_deg = {:.6f}\npeak_yaw_t = {:.4f}\n", yaw.value * kDeg, yaw.time);
    o << fmt::format("peak_yaw_rate_deg_s = {:.6f}\npeak_yaw_rate_t = {:.4f}\n", yaw_rate.value * kDeg,
                     yaw_rate.time);
    o << fmt::format("peak_steering_wheel_deg = {:.6f}\npeak_steering_wheel_t = {:.4f}\n", A.value * kDeg,
                     A.time);
    o << fmt::format("peak_side_force_N = {:.3f}\npeak_side_force_t = {:.4f}\n", Fy.value, Fy.time);
    o << fmt::format("peak_yaw_moment_Nm = {:.3f}\npeak_yaw_moment_t = {:.4f}\n", Mz.value, Mz.time);
    const double per = run.steps() > 0 ? 1.0 / static_cast<double>(run.steps()) : 0.0;
    o << "\n[seconds_per_coupled_step]  # wall time per step of the coupled run, rank 0\n";
    fmt::print("  per coupled step:");
    for (const auto& [name, phase] : split.phases()) {
      std::string key = name;
      std::replace(key.begin(), key.end(), '.', '_');
      std::replace(key.begin(), key.end(), ' ', '_');
      o << fmt::format("{} = {:.4e}\n", key, phase.seconds * per);
      fmt::print(" {} {:.2e} s;", name, phase.seconds * per);
    }
    fmt::print("\n");
    f.commit();
    fmt::print("  {} at t = {:.3f} s after {:.1f} min: wrote {}, {} and the checkpoint {}\n",
               stopped ? fmt::format("stopped by signal {}", static_cast<int>(g_stop_signal))
                       : std::string("finished"),
               run.time(), wall.seconds() / 60, csv_path.string(),
               (options.output_dir / "coupled_summary.toml").string(), coupled_ckpt.string());
    if (stopped) fmt::print("  continue with --restart {}\n", coupled_ckpt.string());
  }
  return stopped ? 128 + static_cast<int>(g_stop_signal) : 0;
}

}  // namespace vehaero::coupler
