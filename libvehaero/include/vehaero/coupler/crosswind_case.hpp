#pragma once
// The seed paper's coupled crosswind study as a library call (Sections 2.1, 2.3, 3): the truck in
// the duct (mesh::make_truck_in_duct), the LES in the truck's non-inertial frame with the traversing
// gust on the windward wall and the inlet (aero/traversing_gust.hpp), the three-axle truck with its
// steering and driver, a precursor with the truck held straight, then the explicit coupling every
// step (CoupledRun), with the outputs of the quasi-steady analysis (the same CSV columns) plus CGNS
// snapshots. vehaero-crosswind is a thin driver of it; another code can assemble the same case
// through read_crosswind_case() and CrosswindRun.
//
// Case file (unknown keys are refused; errors name the file, line and key):
//   title = "..."
//   [mesh]        keys of mesh::read_truck_in_duct_options (size, elements, ...)
//   [flow]        density, kinematic_viscosity, courant (0.5), rtol (1e-6), wall_model = "spalding" |
//                 "no_slip", upwind_box = true (limited 3rd-order upwind ahead of the truck)
//   [les]         as vehaero-flow's (model = "smagorinsky", ...); [wall_model] kappa, B
//   [crosswind]   aero::read_gust_shape (shape = "step", start_X, length, max_speed, ramp_length, ...)
//   [vehicle]     parameters = "../vehicles/truck_9t.toml", initial_X = 0
//   [motion]      yaw_min, yaw_max, yaw_spacing (deg): the key frames (motion::read_motion_options)
//   [run]         precursor = 1.5 (s, truck held straight, ends at t = 0), duration = 6.0 (s of coupled
//                 run), max_time_step = 0.01 (s; the flow's Courant limit may take less),
//                 output_interval = 0.01 (s), progress_interval = 0.1 (s)
//   [output]      snapshots = [0.2, 0.88, 2.0, 2.87, 4.0] (s; CGNS files of the moved mesh)
//   [reduced_order]  the models of the same case without the LES (CrosswindRunOptions::aero) and the
//                 strip model's calibration: coefficients (the whole vehicle's table, quasi-steady),
//                 sections (the yaw sweep's sweep_sections.csv, strip), lags (the wind windows and lag
//                 lengths per slice that calibrate_strip writes), fit_degree_odd = 5, fit_degree_even = 4,
//                 reference_area = 9.525 (m^2, the quasi-steady table's), reference_length (m; default
//                 the paper's l of the vehicle), extrapolation_margin_deg = 10, time_step = 1e-3 (s)
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vehaero/aero/strip_model.hpp"
#include "vehaero/aero/traversing_gust.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/coupler/les_aero_model.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"
#include "vehaero/vehicle/truck_parameters.hpp"

namespace vehaero::coupler {

/// The [reduced_order] table: files (resolved against the case file; read when a run needs them).
struct ReducedOrderSettings {
  std::string coefficients, sections, lags;
  aero::FitDegrees degrees;
  aero::ReferenceGeometry reference{9.525, 0};                          ///< of the whole-vehicle table
  double extrapolation_margin = 10.0 * 3.14159265358979323846 / 180.0;  ///< rad
  double time_step = 1e-3;                                              ///< s
};

struct CrosswindCase {
  std::string path, title;
  mesh::TruckInDuctOptions mesh;
  flow::FlowSettings flow;  ///< fluid, time step, pressure, LES; the boundary conditions are the case's
  bool wall_model = true;
  bool upwind_box = true;
  std::shared_ptr<const aero::GustShape> gust;
  std::string vehicle_file;
  vehicle::TruckParameters truck;
  double initial_X = 0;
  LesAeroOptions les;
  double precursor = 1.5, duration = 6.0, max_time_step = 0.01, output_interval = 0.01,
         progress_interval = 0.1;
  std::vector<double> snapshots{0.2, 0.88, 2.0, 2.87, 4.0};
  ReducedOrderSettings reduced;
};

/// Reads and checks the case (and the vehicle file it names) before anything is written.
CrosswindCase read_crosswind_case(const std::string& path);

/// The case's LES as an aerodynamic model (what run_crosswind couples, and the C API's
/// vehaero_aero_create_les): the truck-in-duct mesh in the truck's frame, renumbered; the paper's
/// boundary conditions with the gust on the CG's earth track; the limited upwind box. Collective.
struct CrosswindAeroModel {
  mesh::Mesh global_mesh;  ///< the whole mesh (every rank), for snapshots
  std::unique_ptr<LesAerodynamicModel> model;
};
/// `les` defaults to the case's own LES options (the strip calibration adds the slices).
CrosswindAeroModel make_crosswind_aero_model(const CrosswindCase& c, const Communicator& comm,
                                             const LesAeroOptions& les);
inline CrosswindAeroModel make_crosswind_aero_model(const CrosswindCase& c, const Communicator& comm) {
  return make_crosswind_aero_model(c, comm, c.les);
}

/// The aerodynamic side of a crosswind run: the LES, or a reduced-order model of [reduced_order].
enum class AeroKind { les, quasi_steady, strip };
/// "les" | "quasi-steady" | "strip" (throws vehaero::Error naming the choices otherwise).
AeroKind parse_aero_kind(const std::string& name);
std::string aero_kind_name(AeroKind kind);

/// The case with the vehicle's target speed and the step gust's V_CW,max replaced (either may be
/// absent); throws vehaero::Error when the gust is not a step and a crosswind speed is given.
void override_speeds(CrosswindCase& c, std::optional<double> vehicle_speed,
                     std::optional<double> crosswind_speed);

/// The strip model of the case: the sectional table of [reduced_order] sections with its reference
/// S, l, the case's air density and gust, and (when `with_lags`) the wind windows and lag lengths of
/// [reduced_order] lags. Errors name the files.
aero::StripAerodynamics make_strip_aerodynamics(const CrosswindCase& c, bool with_lags);

struct CrosswindRunOptions {
  std::filesystem::path output_dir = "crosswind_output";
  /// A checkpoint to continue from (the base name, without ".<rank>of<size>"); empty: the precursor's
  /// checkpoint in output_dir is reused when it belongs to this case, else the precursor runs.
  std::string restart;
  AeroKind aero = AeroKind::les;
  /// The strip model's calibration instead of the coupled run: the LES of the truck held straight at
  /// its speed through the gust (no driver, no yaw), the loads of the sectional table's slices every
  /// step (strip_traversal.csv), and the wind window and lag length per slice identified from them
  /// (aero::identify_slice_response on each slice's side force: strip_lags.toml).
  bool calibrate_strip = false;
};

/// Runs the case; returns the process exit status (0, or 128 + signal when stopped by SIGINT /
/// SIGTERM after writing a checkpoint). Collective over `comm`.
int run_crosswind(const CrosswindCase& c, const CrosswindRunOptions& options, const Communicator& comm);

/// The coupled run with a reduced-order model (options.aero quasi-steady or strip): no mesh, no
/// precursor; the truck starts straight under the model's loads at t = 0 and runs for the case's
/// duration with [reduced_order] time_step. Writes coupled_<model>.csv (the columns of coupled.csv)
/// and coupled_<model>_summary.toml (peaks, wall time). Returns 0. run_crosswind calls it for those
/// models.
int run_reduced_order_crosswind(const CrosswindCase& c, const CrosswindRunOptions& options);

}  // namespace vehaero::coupler
