// The coupled crosswind run of a case with a reduced-order aerodynamic model instead of the LES.
#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "vehaero/core/atomic_file.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/coupler/coupled_run.hpp"
#include "vehaero/coupler/crosswind_case.hpp"
#include "vehaero/coupler/crosswind_record.hpp"
#include "vehaero/coupler/quasi_steady_model.hpp"
#include "vehaero/coupler/strip_aero_model.hpp"
#include "vehaero/coupler/truck_vehicle_model.hpp"
#include "vehaero/io/csv_writer.hpp"

namespace vehaero::coupler {
namespace fs = std::filesystem;
namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;

std::unique_ptr<AerodynamicModel> make_model(const CrosswindCase& c, AeroKind kind) {
  if (kind == AeroKind::strip) return std::make_unique<StripAeroModel>(make_strip_aerodynamics(c, true));
  require(!c.reduced.coefficients.empty(), Location{c.path, 0, "reduced_order"},
          "the quasi-steady model needs [reduced_order] coefficients (a yaw-sweep coefficient table)");
  const auto* step = dynamic_cast<const aero::StepGust*>(c.gust.get());
  require(step != nullptr, Location{c.path, 0, "crosswind"},
          "the quasi-steady model takes the step gust (shape = \"step\"), not '{}'", c.gust->name());
  aero::QuasiSteadyAerodynamics::Parameters p;
  p.air_density = c.flow.density;
  p.reference = c.reduced.reference;
  p.extrapolation_margin = c.reduced.extrapolation_margin;
  return std::make_unique<QuasiSteadyAeroModel>(aero::QuasiSteadyAerodynamics(
      aero::AeroCoefficientTable::from_file(c.reduced.coefficients, c.reduced.degrees), step->profile(), p));
}
}  // namespace

int run_reduced_order_crosswind(const CrosswindCase& c, const CrosswindRunOptions& options) {
  require(options.aero != AeroKind::les, "run_reduced_order_crosswind: the LES is run by run_crosswind");
  const std::string kind = aero_kind_name(options.aero);
  const std::string stem = kind == "quasi-steady" ? "quasi_steady" : kind;
  fs::create_directories(options.output_dir);
  const std::unique_ptr<AerodynamicModel> model = make_model(c, options.aero);

  vehicle::TruckModel truck(c.truck, *vehicle::make_tyre_model(c.truck.tyres));
  vehicle::TruckState start = truck.straight_running();
  start.X = c.initial_X;
  start.time = 0;
  truck.reset(start);
  model->initialize(truck.motion());  // the truck starts straight under the model's loads
  truck.reset(start, model->loads());
  truck.trim_speed_control(model->loads());
  TruckVehicleModel vehicle(std::move(truck));
  const vehicle::TruckModel& tm = vehicle.truck();
  CoupledRun run(*model, vehicle, {c.reduced.time_step, c.duration});

  const fs::path csv_path = options.output_dir / fmt::format("coupled_{}.csv", stem);
  io::CsvWriter csv(
      csv_path.string(), crosswind_columns(),
      crosswind_comments(fmt::format("vehaero-crosswind --aero {} time series of {}", kind, c.path)),
      io::CsvWriter::round_trip);
  CrosswindPeaks peaks;
  Peak beta;
  long rows = 0;
  std::vector<double> row;
  run.add_observer([&](const StepRecord& r) {
    const auto& st = tm.state();
    const double vcw = c.gust->velocity(st.X, r.time);
    const aero::RelativeAir air = aero::relative_air(r.motion, 0.0, vcw);
    beta.offer(air.beta_w, r.time);
    peaks.offer(st, r.loads, r.time);
    // Rows at the first step at or after k * output_interval, as the LES run's.
    if (r.time >= static_cast<double>(rows) * c.output_interval - 1e-9 || r.time >= c.duration - 1e-9) {
      crosswind_row(r.time, tm, air, vcw, r.loads, row);
      csv.write_row(row);
      ++rows;
    }
  });
  const WallTimer wall;
  run.run();
  const double seconds = wall.seconds();
  csv.close();
  const fs::path summary = options.output_dir / fmt::format("coupled_{}_summary.toml", stem);
  AtomicFile f(summary.string());
  auto& o = f.stream();
  o << fmt::format("# Summary of the {} run of {} ({}); angles in degrees, SI units otherwise.\n", kind,
                   c.path, c.title);
  o << fmt::format("model = \"{}\"\nsteps = {}\nend_time = {}\ntime_step = {}\n", kind, run.steps(),
                   run.time(), c.reduced.time_step);
  o << fmt::format("vehicle_speed = {}\n", c.truck.speed_control.target_speed);
  o << fmt::format("wall_seconds = {:.4f}  # the coupled loop with its outputs\n", seconds);
  o << peaks.toml();
  o << fmt::format("peak_beta_w_deg = {:.4f}  # at the CG\npeak_beta_w_t = {:.4f}\n", beta.value * kDeg,
                   beta.time);
  f.commit();
  fmt::print("vehaero-crosswind --aero {}: {} steps of {} s in {:.3f} s; wrote {} and {}\n", kind,
             run.steps(), c.reduced.time_step, seconds, csv_path.string(), summary.string());
  fmt::print("  peak deviation {:.3f} m at {:.2f} s, peak yaw moment {:.0f} N m at {:.2f} s\n", peaks.Y.value,
             peaks.Y.time, peaks.Mz.value, peaks.Mz.time);
  return 0;
}

}  // namespace vehaero::coupler
