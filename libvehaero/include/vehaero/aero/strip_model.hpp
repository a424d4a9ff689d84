#pragma once
// A gust-aware strip model of the vehicle's aerodynamics: the quasi-steady model of
// aero/quasi_steady.hpp applied slice by slice along the vehicle's length, with a first-order lag
// per slice.
//
// Slice k (aero/sectional_loads.hpp) sees the air at its own station x_k on the body x axis: the
// crosswind at its earth position X_k = X + x_k cos(psi) (the gust front reaches the cab first), or
// its mean over [X_k - w_k, X_k + w_k] with a wind window w_k (m) when the flow spreads the gust's
// influence along the road (an incompressible flow feels a crosswind before it arrives: in the LES the
// loads of a slice rise ahead of the gust's arrival at it), and the
// velocity of that point, (U, V + r x_k) in body axes (a yawing vehicle's front and rear move
// sideways in opposite directions). Its steady loads S_k follow from its sectional coefficients at
// its own aerodynamic yaw angle beta_k and relative speed V_R,k (Eqs. 12-13 with the vehicle's S
// and l: the sectional coefficients add up to the vehicle's). Its loads L_k lag behind them:
//     tau_k dL_k/dt = S_k - L_k,   tau_k = d_k / V_R,k,
// with a lag length d_k (m): the distance the relative air travels while the slice's flow builds
// up, so that the lag scales with the speed as an indicial response does. One step from t_n to
// t_n+1 holds S_k at its new value over the step (exact for a step in S_k):
//     L_k(t_n+1) = S_k(t_n+1) + (L_k(t_n) - S_k(t_n+1)) exp(-dt / tau_k(t_n+1)).
// The vehicle's loads are the sum of the slices'. One slice at x = 0 with the whole vehicle's
// coefficients and no lag is the quasi-steady model exactly.
//
// The wind windows and lag lengths are identified from an LES of a gust traversal at fixed vehicle
// motion (identify_slice_response): the pair that makes the lagged steady loads of a slice best match
// that slice's LES loads in the least-squares sense.
#include <memory>
#include <string>
#include <vector>

#include "vehaero/aero/coefficient_table.hpp"
#include "vehaero/aero/quasi_steady.hpp"
#include "vehaero/aero/sectional_loads.hpp"
#include "vehaero/aero/traversing_gust.hpp"

namespace vehaero::aero {

struct StripSlice {
  double station = 0;  ///< body x (m) where the slice sees the air
  AeroCoefficientTable table;
  double lag_length = 0;   ///< d_k (m); 0: no lag (quasi-steady slice)
  double wind_window = 0;  ///< w_k (m): the crosswind averaged over X_k +- w_k; 0: its value at X_k
};

/// What one slice computes at one instant (for output and calibration).
struct StripSliceState {
  double crosswind = 0;  ///< V_cw at the slice's earth position (m/s)
  RelativeAir air;       ///< at the slice's station
  AeroLoads steady;      ///< S_k, about the CG, body axes
};

class StripAerodynamics {
 public:
  using Parameters = QuasiSteadyAerodynamics::Parameters;

  /// Throws vehaero::Error on no slice, a null wind, a negative lag length, or a non-positive
  /// density, area or length.
  StripAerodynamics(std::vector<StripSlice> slices, std::shared_ptr<const GustShape> wind, Parameters p);

  /// The slices of a sectional table (stations at the slices' centres), fitted with `degrees`, with
  /// the given lag lengths and wind windows (one per slice, or empty: none). Throws when the counts
  /// differ.
  static StripAerodynamics from_table(const SectionalTable& table, const std::vector<double>& lag_lengths,
                                      std::shared_ptr<const GustShape> wind, Parameters p,
                                      FitDegrees degrees = {}, const std::vector<double>& wind_windows = {});

  /// The steady state of every slice for the motion `m` at m.time; throws vehaero::Error (naming the
  /// slice and the table) when a slice's |beta_k| leaves its table's range by more than the margin.
  std::vector<StripSliceState> steady(const VehicleMotion& m) const;
  /// The same for slice k alone.
  StripSliceState steady_slice(int k, const VehicleMotion& m) const;
  /// The same model with slice k's wind window replaced (for the identification).
  StripAerodynamics with_wind_window(int k, double window) const;

  /// One lag step of dt > 0 of slice k: from `loads` (at t_n) towards `steady` (S_k at t_n+1) with
  /// V_R,k at t_n+1.
  AeroLoads lag_step(int k, const AeroLoads& loads, const AeroLoads& steady, double relative_speed,
                     double dt) const;

  int count() const { return static_cast<int>(slices_.size()); }
  const std::vector<StripSlice>& slices() const { return slices_; }
  const Parameters& parameters() const { return p_; }
  const GustShape& wind() const { return *wind_; }

 private:
  std::vector<StripSlice> slices_;
  std::shared_ptr<const GustShape> wind_;
  Parameters p_;
};

/// The response of the lag to a series: y_0 = steady_0, then lag steps with tau_i = d / V_R,i (the
/// model's update). All series of the same length; times increasing.
std::vector<double> lagged_response(const std::vector<double>& t, const std::vector<double>& steady,
                                    const std::vector<double>& relative_speed, double lag_length);

struct LagFit {
  double lag_length = 0;       ///< d (m)
  double rms_residual = 0;     ///< rms of lagged_response - target over the samples used
  double rms_without_lag = 0;  ///< the same with d = 0 (the quasi-steady slice), for comparison
  int samples = 0;
};

/// The lag length d in [0, max_lag_length] that minimises sum_i (lagged_response_i - target_i)^2
/// over the samples with t_i in [t_from, t_to] (the response itself runs from the first sample):
/// a scan of 200 values, then golden-section refinement around the best. Throws vehaero::Error on
/// series of different lengths, fewer than 3 samples in the window, or non-finite values.
LagFit identify_lag_length(const std::vector<double>& t, const std::vector<double>& steady,
                           const std::vector<double>& relative_speed, const std::vector<double>& target,
                           double t_from, double t_to, double max_lag_length);

struct SliceFit {
  double wind_window = 0;     ///< w (m)
  LagFit lag;                 ///< the lag length at that window and the rms residual of the pair
  double rms_point_wind = 0;  ///< the rms residual of the best lag with no window (w = 0)
};

/// The wind window w in [0, max_window] (steps of window_step, then the best lag length for each by
/// identify_lag_length) that fits slice k's steady side force, lagged, to `target_side_force`
/// (the slice's LES side force at `motions`) over [t_from, t_to]. Errors as identify_lag_length's.
SliceFit identify_slice_response(const StripAerodynamics& model, int k,
                                 const std::vector<VehicleMotion>& motions,
                                 const std::vector<double>& target_side_force, double t_from, double t_to,
                                 double max_window, double window_step, double max_lag_length);

/// The calibration of the slices, a small TOML file:
///   lag_length = [d_0, d_1, ...]    # m
///   wind_window = [w_0, w_1, ...]   # m (optional: zeros)
/// plus information arrays rms_residual, rms_without_lag, rms_point_wind, samples. Errors name the
/// file and key.
struct StripCalibration {
  std::vector<double> lag_length, wind_window;
};
StripCalibration read_strip_calibration(const std::string& path);
void write_strip_calibration(const std::string& path, const std::vector<SliceFit>& fits,
                             const std::vector<std::string>& comments);

}  // namespace vehaero::aero
