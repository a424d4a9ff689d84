#pragma once
// The time series of a crosswind run, shared by the quasi-steady and the coupled (LES) analyses so
// that their files can be compared column by column: motion, steering and driver, the relative air
// at the CG, the aerodynamic loads (about the CG, body axes) and the six wheels.
#include <cmath>
#include <string>
#include <vector>

#include "vehaero/aero/quasi_steady.hpp"
#include "vehaero/core/vehicle_motion.hpp"
#include "vehaero/vehicle/truck_model.hpp"

namespace vehaero::coupler {

/// Peak of |value| with its signed value and time (the summaries of crosswind runs).
struct Peak {
  double value = 0, time = 0;
  void offer(double v, double t) {
    if (std::abs(v) > std::abs(value)) value = v, time = t;
  }
};

/// Column names (angles in degrees, SI otherwise): t X Y psi_deg psi_dot_deg_s U V delta_deg A_deg
/// F_d eps driver_active beta_w_deg V_R V_cw Fx Fy Fz Mx My Mz, then per wheel (FL FR ML MR RL RR)
/// Fz_, alpha_deg_, Fx_, Fy_.
std::vector<std::string> crosswind_columns();

/// The peaks a crosswind run's summary reports (signed values at the largest magnitudes).
struct CrosswindPeaks {
  Peak Y, yaw, yaw_rate, A, Fy, Mz;
  /// Offers the truck's state and the loads at time t.
  void offer(const vehicle::TruckState& st, const AeroLoads& loads, double t);
  /// The summary's lines: peak_deviation_Y, peak_yaw_deg, ... with their times (TOML).
  std::string toml() const;
};

/// One row of crosswind_columns() at time t: the truck's state and report, the relative air at the
/// CG with the crosswind speed there, and the loads (body axes). `row` is resized.
void crosswind_row(double t, const vehicle::TruckModel& truck, const aero::RelativeAir& air, double crosswind,
                   const AeroLoads& loads, std::vector<double>& row);

/// The CSV's comment lines (what the columns mean), after a first line naming the program and case.
std::vector<std::string> crosswind_comments(const std::string& first_line);

}  // namespace vehaero::coupler
