#pragma once
// Loads per slice of the vehicle along its length: the vehicle surface cut by planes x = const
// (body axes) into slices, each slice's loads about the CG, and the table of sectional steady
// coefficients per yaw angle that the steady yaw sweep writes (the strip model's database,
// coupler/strip_model.hpp).
//
// A surface node belongs to exactly one slice (by its body-axis x at yaw 0), so the slices' loads
// add up to the whole vehicle's to round-off. The slice boundaries are as sharp as the surface
// mesh: a node's dual piece straddles its neighbours' slices by half a cell.
#include <string>
#include <vector>

#include "vehaero/aero/coefficient_table.hpp"
#include "vehaero/aero/yaw_sweep.hpp"

namespace vehaero::aero {

/// Stations along the body x axis: slice k lies between edges[k] (towards the front) and
/// edges[k + 1]; slice 0 is the front one.
struct VehicleSlices {
  std::vector<double> edges;  ///< strictly decreasing, at least two
  /// `count` equal slices from x = front to x = rear (front > rear). Throws on count < 1.
  static VehicleSlices uniform(double front, double rear, int count);
  int count() const { return static_cast<int>(edges.size()) - 1; }
  /// The slice of a point at body x (points ahead of the front belong to slice 0, behind the rear
  /// to the last one).
  int slice_of(double x) const;
  double centre(int k) const {
    return 0.5 * (edges[static_cast<std::size_t>(k)] + edges[static_cast<std::size_t>(k) + 1]);
  }
  /// Throws vehaero::Error (naming `what`) unless the edges decrease strictly.
  void validate(const std::string& what) const;
};

/// The steady sectional coefficients of one yaw sweep: per slice the yaw-sweep points of its loads
/// about the CG as coefficients with the whole vehicle's reference S and l (so that the slices'
/// coefficients add up to the vehicle's).
struct SectionalTable {
  VehicleSlices slices;
  std::vector<YawSweepPoints> points;  ///< one per slice
  /// The rows as written, [angle][slice] (coefficients, standard errors, mean loads).
  std::vector<std::vector<SweepPoint>> sections;
  ReferenceGeometry reference;
  std::string source;
};

/// Writes the table: comment lines, then yaw_deg,slice,x_front,x_rear, the six coefficients, their
/// standard errors se_<name>, the mean loads Fx..Mz (N, N m) and the reference S, l, one row per
/// angle and slice, round-trip digits. `sections[a][k]` is angle a's slice k.
void write_sectional_table(const std::string& path, const VehicleSlices& slices,
                           const std::vector<std::vector<SweepPoint>>& sections,
                           const ReferenceGeometry& reference, const std::vector<std::string>& comments);

/// Reads a table of write_sectional_table (errors name the file, line and missing column; every
/// angle must have every slice, with the same edges).
SectionalTable read_sectional_table(const std::string& path);

/// The columns of a per-step sectional history (time, then Fx_<k> .. Mz_<k> for each slice k).
std::vector<std::string> sectional_history_columns(int slices);

}  // namespace vehaero::aero
