// vehaero-crosswind: the seed paper's coupled analysis (Sections 2.1, 2.3, 3) end to end: the LES of
// the truck in the duct with the traversing gust, coupled every step with the truck's dynamics,
// steering and driver, after a precursor with the truck held straight (coupler/crosswind_case.hpp).
//
//   vehaero-crosswind CASE.toml [--output-dir D] [--size S] [--end-time T] [--restart CHECKPOINT]
//                     [--aero les|quasi-steady|strip] [--calibrate-strip]
//                     [--vehicle-speed U] [--crosswind-speed V]
//
// Writes D/coupled.csv (the columns of vehaero-quasi-steady's quasi_steady.csv), D/coupled_summary.toml,
// CGNS snapshots of the moved mesh (pressure, Cp, earth-frame lateral velocity), D/precursor.checkpoint.*
// (reused by the next run in D) and D/coupled.checkpoint.* (for --restart). SIGINT / SIGTERM stop after
// the step in progress with everything written. Runs on any number of MPI ranks.
// --aero quasi-steady | strip: the same case with a reduced-order model of [reduced_order] instead of
// the LES (no mesh; D/coupled_<model>.csv and its summary). --calibrate-strip: the LES of the truck
// held straight through the gust and the strip model's wind window and lag per slice (D/strip_traversal.csv,
// D/strip_lags.toml). --vehicle-speed, --crosswind-speed: override the truck's target speed and the
// step gust's V_CW,max (the speed maps of the strip model).
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>

#include "vehaero/core/error.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/coupler/crosswind_case.hpp"

int main(int argc, char** argv) {
  using namespace vehaero;
  CLI::App app{"Coupled LES + vehicle dynamics crosswind run of the seed paper's truck"};
  std::string case_path, out_dir = "crosswind_output", restart;
  std::optional<double> size, end_time, vehicle_speed, crosswind_speed;
  std::string aero = "les";
  bool calibrate_strip = false;
  app.add_option("case,--case", case_path, "TOML case file (examples/crosswind_truck/coupled.toml)")
      ->required();
  app.add_option("-o,--output-dir", out_dir, "directory for the outputs")->capture_default_str();
  app.add_option("--size", size, "mesh size factor (nodes grow about as size^3)")->check(CLI::PositiveNumber);
  app.add_option("--end-time", end_time, "end of the coupled run (s)")->check(CLI::PositiveNumber);
  app.add_option("--restart", restart, "continue from this checkpoint (D/coupled.checkpoint)");
  app.add_option("--aero", aero, "aerodynamic model")
      ->check(CLI::IsMember({"les", "quasi-steady", "strip"}))
      ->capture_default_str();
  app.add_flag("--calibrate-strip", calibrate_strip,
               "LES gust traversal at fixed motion and the strip model's window and lag per slice");
  app.add_option("--vehicle-speed", vehicle_speed, "override the truck's target speed (m/s)")
      ->check(CLI::PositiveNumber);
  app.add_option("--crosswind-speed", crosswind_speed, "override the gust's max_speed (m/s)")
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    Environment env(argc, argv);
    const Communicator comm = env.world();
    try {
      coupler::CrosswindCase c = coupler::read_crosswind_case(case_path);
      if (size) c.mesh.spacing.size = *size;
      if (end_time) c.duration = *end_time;
      coupler::override_speeds(c, vehicle_speed, crosswind_speed);
      coupler::CrosswindRunOptions options;
      options.output_dir = out_dir;
      options.restart = restart;
      options.aero = coupler::parse_aero_kind(aero);
      options.calibrate_strip = calibrate_strip;
      return coupler::run_crosswind(c, options, comm);
    } catch (const std::exception& e) {
      std::fflush(stdout);
      fmt::print(stderr, "vehaero-crosswind: error: {}\n", e.what());
      if (comm.size() > 1) Environment::abort_all(e.what());
      return 1;
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "vehaero-crosswind: error: {}\n", e.what());
    return 1;
  }
}
