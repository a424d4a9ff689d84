// vehaero-quasi-steady: the seed paper's "conventional analysis" (Section 3.2) end to end. The
// three-axle truck with its steering system and predictive driver (vehicle module) runs at
// 25.1 m/s through an earth-fixed crosswind region; the aerodynamic loads are quasi-steady, from
// the steady coefficient polynomials at the aerodynamic yaw angle at the CG (aero module); the two
// are exchanged explicitly every step (coupler module).
//
//   vehaero-quasi-steady CASE.toml [-o DIR] [--no-plots] [--python EXE] [--duration T] [--time-step DT]
//                        [--ramp-length L] [--coefficients TABLE.csv]
//
// Writes DIR/quasi_steady.csv (time series, degrees for angles), DIR/summary.toml (peak values) and,
// when python3 with matplotlib is found, DIR/fig08_aero_loads.png, fig11_deviation_yaw.png,
// fig12_yaw_rate_steering.png through plot_crosswind.py, found relative to the executable
// (<prefix>/share/vehaero/scripts; the build tree has a copy at the same relative place). The
// whole case (including the vehicle parameter, tyre and coefficient files) is read and checked
// before any output is made: a bad key or value gives an error naming the file and line, exit code
// 1 and no output. Relative paths in the case file are taken relative to its directory.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "vehaero/aero/quasi_steady.hpp"
#include "vehaero/core/atomic_file.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/coupler/coupled_run.hpp"
#include "vehaero/coupler/crosswind_record.hpp"
#include "vehaero/coupler/quasi_steady_case.hpp"
#include "vehaero/coupler/quasi_steady_model.hpp"
#include "vehaero/coupler/truck_vehicle_model.hpp"
#include "vehaero/io/csv_writer.hpp"

namespace {

using namespace vehaero;
namespace fs = std::filesystem;
constexpr double pi = 3.14159265358979323846;
constexpr double deg = 180.0 / pi;  // rad -> deg, for files people read

using Case = coupler::QuasiSteadyCase;
using coupler::Peak;

struct Summary {
  Peak Y, yaw, yaw_rate, A, delta, Fy, Mz, beta;
  double driver_activation_time = -1;
  double cg_enters = -1, cg_leaves = -1;  // -1: not (yet)
  double end_Y = 0, end_yaw = 0;
  long steps = 0;
  double wall_seconds = 0;
  bool any_lifted = false;
};

// The plot script's place relative to this executable (share/vehaero/scripts beside bin/ in an
// install; the build tree holds a copy at the same relative place), so that it is found whatever
// the prefix, the build directory or the working directory.
fs::path plot_script_path(const char* argv0) {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) exe = fs::absolute(fs::path(argv0));
  return (exe.parent_path() / VEHAERO_SCRIPTS_FROM_BINDIR / "plot_crosswind.py").lexically_normal();
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += (ch == '\'') ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

// The first interpreter of `candidates` that can import matplotlib.
std::string find_python(const std::vector<std::string>& candidates) {
  for (const auto& py : candidates)
    if (std::system((quote(py) + " -c 'import matplotlib' >/dev/null 2>&1").c_str()) == 0) return py;
  return {};
}

void write_summary(const std::string& path, const Case& c, const Summary& s, const std::string& csv) {
  AtomicFile f(path);
  auto& o = f.stream();
  o << fmt::format("# Summary of {} ({}); angles in degrees, SI units otherwise.\n", c.path, c.title);
  o << fmt::format("time_series = \"{}\"\n", fs::path(csv).filename().string());
  o << fmt::format("steps = {}\ntime_step = {}\nduration = {}\nwall_seconds = {:.3f}\n", s.steps, c.time_step,
                   c.duration, s.wall_seconds);
  o << fmt::format("cg_enters_crosswind_t = {:.4f}\ncg_leaves_crosswind_t = {:.4f}\n", s.cg_enters,
                   s.cg_leaves);
  o << fmt::format("driver_activation_t = {:.4f}  # -1: never\n", s.driver_activation_time);
  o << fmt::format("peak_deviation_Y = {:.6f}\npeak_deviation_t = {:.4f}\n", s.Y.value, s.Y.time);
  o << fmt::format("peak_yaw_deg = {:.6f}\npeak_yaw_t = {:.4f}\n", s.yaw.value * deg, s.yaw.time);
  o << fmt::format("peak_yaw_rate_deg_s = {:.6f}\npeak_yaw_rate_t = {:.4f}\n", s.yaw_rate.value * deg,
                   s.yaw_rate.time);
  o << fmt::format("peak_steering_wheel_deg = {:.6f}\npeak_steering_wheel_t = {:.4f}\n", s.A.value * deg,
                   s.A.time);
  o << fmt::format("peak_road_wheel_deg = {:.6f}\n", s.delta.value * deg);
  o << fmt::format("peak_side_force_N = {:.3f}\npeak_side_force_t = {:.4f}\n", s.Fy.value, s.Fy.time);
  o << fmt::format("peak_yaw_moment_Nm = {:.3f}\npeak_yaw_moment_t = {:.4f}\n", s.Mz.value, s.Mz.time);
  o << fmt::format("peak_beta_w_deg = {:.6f}\n", s.beta.value * deg);
  o << fmt::format("final_Y = {:.6f}\nfinal_yaw_deg = {:.6f}\n", s.end_Y, s.end_yaw * deg);
  o << fmt::format("wheel_lifted = {}\n", s.any_lifted ? "true" : "false");
  f.commit();
}

int run(const Case& c, const std::string& out_dir, const std::string& python, const fs::path& script,
        bool plots) {
  WallTimer wall;
  const auto table = aero::AeroCoefficientTable::from_file(c.coefficient_file, c.degrees);
  coupler::QuasiSteadyAeroModel aero_model(aero::QuasiSteadyAerodynamics(table, c.wind, c.aero));

  vehicle::TruckModel truck(c.truck, *vehicle::make_tyre_model(c.truck.tyres));
  vehicle::TruckState start = truck.straight_running();
  start.X = c.initial_X;
  if (c.initial_speed) start.U = *c.initial_speed;
  truck.reset(start);
  // Start in steady straight running under the aerodynamic loads at t = 0 (drag outside the wind).
  const AeroLoads loads0 = aero_model.model().evaluate(truck.motion()).loads;
  truck.reset(start, loads0);
  truck.trim_speed_control(loads0);
  coupler::TruckVehicleModel vehicle_model(std::move(truck));
  const vehicle::TruckModel& tm = vehicle_model.truck();

  fmt::print("{}\n  case {}\n  vehicle {}\n  coefficients {} (fit degrees odd {}, even {})\n", c.title,
             c.path, c.vehicle_file, c.coefficient_file, c.degrees.odd, c.degrees.even);
  for (int k = 0; k < aero::num_coefficients; ++k) {
    const auto coeff = static_cast<aero::Coefficient>(k);
    fmt::print("    {:4s} rms residual of the fit {:.2e}\n", aero::coefficient_name(coeff),
               table.rms_residual(coeff));
  }
  const auto& wp = c.wind.parameters();
  fmt::print("  crosswind {:.1f} m/s towards +Y for X in [{:.1f}, {:.1f}] m (ramps {:.1f} m)\n", wp.max_speed,
             wp.start_X, wp.start_X + wp.length, wp.ramp_length);
  fmt::print("  S = {:.4f} m^2, l = {:.4f} m, rho = {:.4f} kg/m^3; dt = {} s for {} s\n",
             c.aero.reference.area, c.aero.reference.length, c.aero.air_density, c.time_step, c.duration);

  fs::create_directories(out_dir);
  const std::string csv_path = (fs::path(out_dir) / "quasi_steady.csv").string();
  io::CsvWriter csv(
      csv_path, coupler::crosswind_columns(),
      coupler::crosswind_comments(fmt::format("vehaero-quasi-steady time series of {}", c.path)));
  Summary s;
  std::vector<double> row(csv.columns().size());
  double next_progress = 0;
  const double end_time = start.time + c.duration;
  auto observe = [&](const coupler::StepRecord& r) {
    const auto& st = tm.state();
    const auto& rep = tm.report();
    const auto& qs = aero_model.state();
    s.Y.offer(st.Y - c.truck.driver.target_Y, r.time);
    s.yaw.offer(st.yaw, r.time);
    s.yaw_rate.offer(st.yaw_rate, r.time);
    s.A.offer(st.A, r.time);
    s.delta.offer(rep.delta, r.time);
    s.Fy.offer(qs.loads.force.y(), r.time);
    s.Mz.offer(qs.loads.moment.z(), r.time);
    s.beta.offer(qs.air.beta_w, r.time);
    s.any_lifted = s.any_lifted || rep.any_lifted;
    if (rep.driver_active && s.driver_activation_time < 0)
      s.driver_activation_time = tm.driver().activation_time();
    if (s.cg_enters < 0 && st.X >= wp.start_X) s.cg_enters = r.time;
    if (s.cg_leaves < 0 && st.X >= wp.start_X + wp.length) s.cg_leaves = r.time;
    const bool last = r.time >= end_time - 1e-9 * c.time_step;
    if (r.step % c.output_every == 0 || last) {
      coupler::crosswind_row(r.time, tm, qs.air, qs.crosswind, qs.loads, row);
      csv.write_row(row);
    }
    if (r.time >= next_progress - 1e-9 || last) {
      fmt::print(
          "  t = {:6.2f} s  X = {:7.2f} m  Y = {:7.3f} m  psi = {:6.2f} deg  A = {:7.2f} deg  beta_w = "
          "{:5.2f} deg  Fy = {:8.0f} N  Mz = {:8.0f} N m{}\n",
          r.time, st.X, st.Y, st.yaw * deg, st.A * deg, qs.air.beta_w * deg, qs.loads.force.y(),
          qs.loads.moment.z(), rep.driver_active ? "  (driver)" : "");
      std::fflush(stdout);
      next_progress += c.progress_interval;
    }
  };

  coupler::CoupledRun run(aero_model, vehicle_model, {c.time_step, end_time});
  run.add_observer(observe);
  run.run();
  csv.close();
  s.steps = run.steps();
  s.end_Y = tm.state().Y;
  s.end_yaw = tm.state().yaw;
  s.wall_seconds = wall.seconds();
  const std::string summary_path = (fs::path(out_dir) / "summary.toml").string();
  write_summary(summary_path, c, s, csv_path);

  fmt::print("summary ({} steps in {:.2f} s of wall time)\n", s.steps, s.wall_seconds);
  fmt::print("  CG in the crosswind      t = {:.3f} s to {:.3f} s\n", s.cg_enters, s.cg_leaves);
  if (s.driver_activation_time >= 0)
    fmt::print("  driver active from       t = {:.3f} s (|eps| > {} m)\n", s.driver_activation_time,
               c.truck.driver.activation_threshold);
  else
    fmt::print("  driver never active\n");
  fmt::print("  peak lateral deviation   Y = {:.3f} m at t = {:.3f} s\n", s.Y.value, s.Y.time);
  fmt::print("  peak yaw angle         psi = {:.3f} deg at t = {:.3f} s\n", s.yaw.value * deg, s.yaw.time);
  fmt::print("  peak yaw rate              {:.3f} deg/s at t = {:.3f} s\n", s.yaw_rate.value * deg,
             s.yaw_rate.time);
  fmt::print("  peak steering-wheel angle  A = {:.3f} deg at t = {:.3f} s\n", s.A.value * deg, s.A.time);
  fmt::print(
      "  peak side force         Fy = {:.0f} N at t = {:.3f} s; peak yaw moment Mz = {:.0f} N m at t = "
      "{:.3f} s\n",
      s.Fy.value, s.Fy.time, s.Mz.value, s.Mz.time);
  if (s.any_lifted) fmt::print("  warning: a wheel lifted off during the run\n");
  fmt::print("  wrote {}\n  wrote {}\n", csv_path, summary_path);

  if (!plots) return 0;
  if (!fs::exists(script) || python.empty()) {
    fmt::print("  plots skipped: {}\n", !fs::exists(script)
                                            ? script.string() + " not found"
                                            : "no python3 with matplotlib found (try --python)");
    return 0;
  }
  const std::string cmd =
      fmt::format("{} {} {} --output-dir {} --title {}", quote(python), quote(script.string()),
                  quote(csv_path), quote(out_dir), quote(c.title));
  std::fflush(stdout);  // our lines before the script's
  if (std::system(cmd.c_str()) != 0) {
    fmt::print(stderr, "vehaero-quasi-steady: warning: the plot script failed ({})\n", cmd);
    return 0;  // the run itself succeeded; its data are complete
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Quasi-steady (conventional) crosswind analysis of the seed paper's truck"};
  std::string case_path, out_dir = "quasi_steady_output", python;
  bool no_plots = false;
  std::optional<double> duration, time_step, ramp_length;
  std::string coefficients;
  app.add_option("case,--case", case_path, "TOML case file (examples/crosswind_truck/quasi_steady.toml)")
      ->required();
  app.add_option("-o,--output-dir", out_dir, "directory for the CSV, the summary and the plots")
      ->capture_default_str();
  app.add_flag("--no-plots", no_plots, "do not call plot_crosswind.py (share/vehaero/scripts)");
  app.add_option("--python", python,
                 "python interpreter with matplotlib (default: python3, then /usr/bin/python3)");
  app.add_option("--duration", duration, "override [run] duration (s)")->check(CLI::PositiveNumber);
  app.add_option("--time-step", time_step, "override [run] time_step (s)")->check(CLI::PositiveNumber);
  app.add_option("--coefficients", coefficients,
                 "override [aerodynamics] coefficients: a table in the same format (e.g. a yaw sweep's)");
  app.add_option("--ramp-length", ramp_length,
                 "override [crosswind] ramp_length (m), e.g. to see the wind of a coupled case")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    Case c = coupler::read_quasi_steady_case(case_path);
    if (duration) c.duration = *duration;
    if (time_step) c.time_step = *time_step;
    if (!coefficients.empty()) {
      require(fs::exists(coefficients), Location{coefficients, 0, ""}, "coefficient table not found");
      c.coefficient_file = coefficients;
    }
    if (ramp_length) {
      aero::CrosswindProfile::Parameters w = c.wind.parameters();
      w.ramp_length = *ramp_length;
      c.wind = aero::CrosswindProfile(w);  // checks the ramp against the region's length
    }
    std::string py;
    const fs::path script = plot_script_path(argv[0]);
    if (!no_plots) {
      py = find_python(python.empty() ? std::vector<std::string>{"python3", "/usr/bin/python3"}
                                      : std::vector<std::string>{python});
    }
    return run(c, out_dir, py, script, !no_plots);
  } catch (const std::exception& e) {
    std::fflush(stdout);
    fmt::print(stderr, "vehaero-quasi-steady: error: {}\n", e.what());
    return 1;
  }
}
