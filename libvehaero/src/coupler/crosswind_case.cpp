#include "vehaero/coupler/crosswind_case.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <fstream>
#include <limits>
#include <optional>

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

// The strip model's calibration: the LES of the truck held straight through the gust, each slice's
// loads next to its steady loads, and the lag length per slice that fits them best.
int calibrate_strip_lags(const CrosswindCase& c, const CrosswindRunOptions& options, const Communicator& comm,
                         LesAerodynamicModel& model, const vehicle::TruckModel& truck,
                         const aero::StripAerodynamics& strip) {
  const bool root = comm.rank() == 0;
  const auto n = static_cast<std::size_t>(strip.count());
  std::vector<double> time;
  std::vector<VehicleMotion> motions;
  std::vector<std::vector<double>> les_fy(n), steady_fy(n), speed(n), rows;
  std::vector<std::string> columns = {"t", "X", "U"};
  for (std::size_t k = 0; k < n; ++k)
    for (const char* q : {"Fx_les_", "Fy_les_", "Fz_les_", "Mx_les_", "My_les_", "Mz_les_", "Fy_steady_",
                          "Mz_steady_", "V_R_", "beta_deg_"})
      columns.push_back(fmt::format("{}{}", q, k));
  const auto record = [&] {
    const auto& sections = model.sectional_loads();
    if (sections.size() != n) return;  // a restored precursor: its slices come with the first step
    const VehicleMotion m = straight_motion(truck, c.initial_X, model.state().time);
    const auto steady = strip.steady(m);
    time.push_back(m.time);
    motions.push_back(m);
    std::vector<double> row = {m.time, m.X, m.U};
    for (std::size_t k = 0; k < n; ++k) {
      const AeroLoads& l = sections[k];
      les_fy[k].push_back(l.force.y());
      steady_fy[k].push_back(steady[k].steady.force.y());
      speed[k].push_back(steady[k].air.speed);
      for (int q = 0; q < 3; ++q) row.push_back(l.force[q]);
      for (int q = 0; q < 3; ++q) row.push_back(l.moment[q]);
      row.insert(row.end(), {steady[k].steady.force.y(), steady[k].steady.moment.z(), steady[k].air.speed,
                             steady[k].air.beta_w * kDeg});
    }
    rows.push_back(std::move(row));
  };
  const WallTimer wall;
  record();
  double next_progress = c.progress_interval;
  while (model.state().time < c.duration - 1e-9) {
    const double t = model.state().time;
    const double dt = std::min({c.max_time_step, model.max_time_step(), c.duration - t});
    model.advance(straight_motion(truck, c.initial_X, t + dt), dt);
    record();
    if (root && model.state().time >= next_progress - 1e-9) {
      fmt::print("  traversal t {:6.3f} s  Fy {:7.0f} N  Mz {:8.0f} N m  (wall {:.1f} min)\n",
                 model.state().time, model.loads().force.y(), model.loads().moment.z(), wall.seconds() / 60);
      std::fflush(stdout);
      next_progress += c.progress_interval;
    }
  }
  if (!root) return 0;
  std::vector<aero::SliceFit> fits;
  // Lags and wind windows up to four truck lengths (windows in steps of 0.5 m); the whole traversal
  // is the window of the fit.
  const double max_length = 4 * c.mesh.truck.length;
  for (std::size_t k = 0; k < n; ++k)
    fits.push_back(aero::identify_slice_response(strip, static_cast<int>(k), motions, les_fy[k], time.front(),
                                                 time.back(), max_length, 0.5, max_length));
  const fs::path csv_path = options.output_dir / "strip_traversal.csv";
  io::CsvWriter csv(
      csv_path.string(), columns,
      {fmt::format("vehaero-crosswind --calibrate-strip {}: the truck held straight at {} m/s through "
                   "the gust; per slice the LES loads (about the CG, body axes), the steady loads of "
                   "{}, the slice's V_R and beta_w",
                   c.path, truck.motion().U, c.reduced.sections)},
      io::CsvWriter::round_trip);
  for (const auto& r : rows) csv.write_row(r);
  csv.close();
  const fs::path lags = options.output_dir / "strip_lags.toml";
  aero::write_strip_calibration(
      lags.string(), fits,
      {fmt::format(
           "Lag length (m; tau = d / V_R) and wind window (m; the crosswind averaged over +- w) per slice "
           "of the strip model, identified by vehaero-crosswind --calibrate-strip {}",
           c.path),
       fmt::format(
           "from the LES of the truck held straight at {} m/s through the gust, {} nodes, t = {} .. {} s "
           "({} steps):",
           truck.motion().U, comm.sum(static_cast<long long>(model.mesh().num_owned)), time.front(),
           time.back(), time.size()),
       fmt::format("each slice's side force fitted by least squares with its steady loads of {} lagged.",
                   fs::path(c.reduced.sections).filename().string()),
       "rms_residual: of that fit (N); rms_point_wind: the best lag without a window; rms_without_lag: the "
       "window without a lag."});
  fmt::print("  strip calibration: {} slices, traversal {:.2f} s in {:.1f} min; wrote {} and {}\n", n,
             time.back() - time.front(), wall.seconds() / 60, csv_path.string(), lags.string());
  for (std::size_t k = 0; k < n; ++k)
    fmt::print(
        "    slice {} (x {:+.2f} m): wind window {:.1f} m, lag length {:.3f} m, rms residual {:.0f} N (no "
        "window: "
        "{:.0f} N)\n",
        k, strip.slices()[k].station, fits[k].wind_window, fits[k].lag.lag_length, fits[k].lag.rms_residual,
        fits[k].rms_point_wind);
  return 0;
}

}  // namespace

AeroKind parse_aero_kind(const std::string& name) {
  if (name == "les") return AeroKind::les;
  if (name == "quasi-steady") return AeroKind::quasi_steady;
  if (name == "strip") return AeroKind::strip;
  throw Error(fmt::format("unknown aerodynamic model '{}' (choose les, quasi-steady or strip)", name));
}

std::string aero_kind_name(AeroKind kind) {
  switch (kind) {
    case AeroKind::quasi_steady:
      return "quasi-steady";
    case AeroKind::strip:
      return "strip";
    default:
      return "les";
  }
}

void override_speeds(CrosswindCase& c, std::optional<double> vehicle_speed,
                     std::optional<double> crosswind_speed) {
  if (vehicle_speed) {
    require(*vehicle_speed > 0, "the vehicle speed must be positive (got {} m/s)", *vehicle_speed);
    c.truck.speed_control.target_speed = *vehicle_speed;
  }
  if (crosswind_speed) {
    const auto* step = dynamic_cast<const aero::StepGust*>(c.gust.get());
    require(step != nullptr, Location{c.path, 0, "crosswind"},
            "a crosswind speed override needs the step gust (shape = \"step\"), not '{}'", c.gust->name());
    aero::CrosswindProfile::Parameters p = step->profile().parameters();
    p.max_speed = *crosswind_speed;
    c.gust = std::make_shared<aero::StepGust>(aero::CrosswindProfile(p));
  }
}

aero::StripAerodynamics make_strip_aerodynamics(const CrosswindCase& c, bool with_lags) {
  require(!c.reduced.sections.empty(), Location{c.path, 0, "reduced_order"},
          "the strip model needs [reduced_order] sections (the yaw sweep's sweep_sections.csv)");
  const aero::SectionalTable table = aero::read_sectional_table(c.reduced.sections);
  aero::StripCalibration cal;
  if (with_lags) {
    require(!c.reduced.lags.empty(), Location{c.path, 0, "reduced_order"},
            "the strip model needs [reduced_order] lags (strip_lags.toml of vehaero-crosswind "
            "--calibrate-strip)");
    require(fs::exists(c.reduced.lags), Location{c.reduced.lags, 0, ""},
            "lag lengths not found (vehaero-crosswind --calibrate-strip writes them)");
    cal = aero::read_strip_calibration(c.reduced.lags);
    require(static_cast<int>(cal.lag_length.size()) == table.slices.count(),
            Location{c.reduced.lags, 0, "lag_length"}, "{} lag lengths for the {} slices of {}",
            cal.lag_length.size(), table.slices.count(), c.reduced.sections);
  }
  aero::StripAerodynamics::Parameters p;
  p.air_density = c.flow.density;
  p.reference = table.reference;
  p.extrapolation_margin = c.reduced.extrapolation_margin;
  return aero::StripAerodynamics::from_table(table, cal.lag_length, c.gust, p, c.reduced.degrees,
                                             cal.wind_window);
}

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
  bool has_length = false;
  if (const auto r = root.optional_table("reduced_order")) {
    ReducedOrderSettings& ro = c.reduced;
    const auto file = [&](const char* key) {
      return r->has(key) ? resolve_case_path(path, r->get_string(key)) : std::string();
    };
    ro.coefficients = file("coefficients");
    ro.sections = file("sections");
    ro.lags = file("lags");
    ro.degrees.odd = static_cast<int>(r->get_int("fit_degree_odd", ro.degrees.odd, Range::closed(1, 15)));
    ro.degrees.even = static_cast<int>(r->get_int("fit_degree_even", ro.degrees.even, Range::closed(0, 14)));
    ro.reference.area = r->get_real("reference_area", ro.reference.area, Range::positive());
    has_length = r->has("reference_length");
    if (has_length) ro.reference.length = r->get_real("reference_length", Range::positive());
    ro.extrapolation_margin =
        r->get_real("extrapolation_margin_deg", ro.extrapolation_margin * kDeg, Range::closed(0, 90)) / kDeg;
    ro.time_step = r->get_real("time_step", ro.time_step, Range{0.0, 0.1, true, false});
  }
  cf.check_no_unknown_keys();
  c.truck = vehicle::TruckParameters::from_file(c.vehicle_file);
  c.truck.validate();
  if (!has_length) {
    const auto& l = c.truck.axle_distance;
    c.reduced.reference.length = aero::ReferenceGeometry::paper_length(l[0], l[1], l[2]);
  }
  return c;
}

CrosswindAeroModel make_crosswind_aero_model(const CrosswindCase& c, const Communicator& comm,
                                             const LesAeroOptions& les) {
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
  CrosswindAeroModel out;
  out.model = std::make_unique<LesAerodynamicModel>(domain.mesh, settings, les, comm, track);
  out.global_mesh = std::move(domain.mesh);
  return out;
}

int run_crosswind(const CrosswindCase& c, const CrosswindRunOptions& options, const Communicator& comm) {
  if (options.aero != AeroKind::les) {
    require(!options.calibrate_strip, "the strip calibration runs the LES (--aero les)");
    require(options.restart.empty(), "--restart continues an LES run only");
    // The reduced-order models are serial and cheap: rank 0 runs them.
    return comm.rank() == 0 ? run_reduced_order_crosswind(c, options) : 0;
  }
  const bool root = comm.rank() == 0;
  const WallTimer wall;
  prepare_output_directory(options.output_dir.string());

  LesAeroOptions les_options = c.les;
  std::optional<aero::StripAerodynamics> strip;
  if (options.calibrate_strip) {  // the LES integrates the loads of the sectional table's slices
    strip.emplace(make_strip_aerodynamics(c, false));
    les_options.slices = aero::read_sectional_table(c.reduced.sections).slices;
  }
  CrosswindAeroModel les = make_crosswind_aero_model(c, comm, les_options);
  LesAerodynamicModel& model = *les.model;
  const mesh::Mesh& global_mesh = les.global_mesh;
  if (root)
    fmt::print("vehaero-crosswind: {}\n  {} nodes on {} rank(s); precursor {} s, coupled run {} s\n", c.title,
               global_mesh.num_nodes(), comm.size(), c.precursor, c.duration);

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
  if (options.calibrate_strip) return calibrate_strip_lags(c, options, comm, model, truck, *strip);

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
  CrosswindPeaks peaks;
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
    peaks.offer(st, r.loads, r.time);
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
      write_snapshot(snap, global_mesh, model, Vec3(r.motion.Xdot(), r.motion.Ydot(), 0), r.time, q_ref);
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
                     global_mesh.num_nodes(), comm.size(), run.steps(), run.time(), wall.seconds());
    o << peaks.toml();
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
    // The mesh moves every step: how often the pressure preconditioner had to be built anew.
    const auto use = model.flow().pressure_preconditioner_use();
    fmt::print("  pressure: {}; preconditioner built {} time(s), kept over {} re-assemblies\n",
               model.flow().pressure_solver_description(), use.builds, use.reuses);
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
