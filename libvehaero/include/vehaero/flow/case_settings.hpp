#pragma once
// FlowSettings from a case file's [flow] table:
//
//   [flow]
//   density = 1.2                  # kg/m^3
//   kinematic_viscosity = 1.5e-5   # m^2/s
//   upwind_fraction = 0.05         # first-order upwind share of the convective flux
//   nonorthogonal_correctors = 0
//   [flow.convection]               # optional (fv/reconstruction.hpp)
//   scheme = "upwind3_limited"     # or "central_upwind" (default)
//   limiter_K = 5.0                # Venkatakrishnan: eps^2 = (K dx)^3
//   region = { min = [-1, -2, 0], max = [0, 2, 4] }   # or "everywhere"; required for upwind3_limited
//   upwind_fraction = 0.05         # here or in [flow], not both: the scheme outside the region
//   [flow.time_step]
//   mode = "courant"               # or "fixed" (then dt = ...)
//   courant = 0.5
//   max_diffusion_number = 0.4
//   max_dt = 1.0
//   [flow.pressure]
//   mode = "tolerance"             # or "fixed_iterations" (then iterations = 200)
//   rtol = 1e-8
//   max_iterations = 10000
//   preconditioner = "automatic"   # or "icc", "gamg", "boomeramg" (automatic: pressure_poisson.hpp)
//   prefix = "pressure_"           # PETSc options prefix
//   options = "-pressure_pc_type gamg"
//   neumann = "null_space"         # or "reference_node" (closed domains)
//   [[flow.boundary]]
//   patch = "xmin"
//   type = "velocity_inlet"        # no_slip | moving_wall | free_slip | outlet
//   velocity = [25.1, 0, 0]        # velocity_inlet (uniform) and moving_wall
//   pressure = 0.0                 # outlet
//   wall_model = "spalding"        # no_slip / moving_wall only: log-law wall model (default "none")
//
//   les_wall_patches = ["floor"]   # in [flow]: walls for the LES wall distance (default: all walls)
//
//   [[flow.periodic]]               # periodic patch pair (mesh::fold_periodic): x_b = x_a + translation
//   patches = ["xmin", "xmax"]     # [a, b]; a periodic patch takes no [[flow.boundary]] entry
//   translation = [6.2832, 0, 0]
//
// Every value is range-checked; errors name the file, line and key. Time- or space-dependent
// inlets (gusts) are set in code on the returned settings (BoundaryCondition::inlet).
#include <string>
#include <vector>

#include "vehaero/core/case_file.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/mesh/periodic.hpp"

namespace vehaero::flow {

/// Reads `flow_table`. `patch_names`: the mesh's patches; each needs exactly one [[flow.boundary]]
/// entry and every entry must name one of them.
FlowSettings read_flow_settings(const CaseTable& flow_table, const std::vector<std::string>& patch_names);

/// Reads the LES closure of a case into `settings.les` (call after read_flow_settings) from the
/// root table: [les] selects the subgrid model (les::make_subgrid_model: model = "smagorinsky" |
/// "wale" | "none", coefficient, filter_width, wall_damping, van_driest_a_plus; no [les] table =
/// no LES, the laminar solver), [wall_model] the constants kappa, B of the Spalding law used on
/// the patches with wall_model = "spalding" (les::SpaldingLaw::from_case). Errors name the file,
/// line and key.
void read_les_settings(const CaseTable& root, FlowSettings& settings);

/// Reads the [[flow.periodic]] entries of `flow_table` (none: an empty list). `patch_names`: the
/// patches of the unfolded mesh; each entry must name two different ones, no patch may be in two
/// pairs, and the translation must not be zero. Fold the mesh's dual with the result and pass the
/// folded patch names (the non-periodic ones) to read_flow_settings().
std::vector<mesh::PeriodicPair> read_periodic_pairs(const CaseTable& flow_table,
                                                    const std::vector<std::string>& patch_names);

}  // namespace vehaero::flow
