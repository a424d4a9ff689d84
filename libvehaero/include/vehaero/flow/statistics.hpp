#pragma once
// Statistics of a flow for the canonical LES benchmarks: volume averages over the domain (kinetic
// energy, its dissipation rates, enstrophy, mean velocity) at one instant, and time- and
// plane-averaged profiles (mean velocity, Reynolds stresses, nu_SGS) along one axis, the
// wall-normal direction of a channel.
//
// Averages are weighted by the dual volumes, so on a folded periodic mesh (mesh::fold_periodic)
// every point of the domain counts once, and on a graded mesh the average is the volume integral
// of the piecewise-constant field over the control volumes.
#include <string>
#include <vector>

#include "vehaero/core/parallel.hpp"
#include "vehaero/core/types.hpp"
#include "vehaero/fv/geometry.hpp"

namespace vehaero::flow {

/// Volume averages <f> = sum_i V_i f_i / sum_i V_i over the owned nodes of all ranks.
struct FlowIntegrals {
  Real volume = 0;                    ///< sum of the dual volumes [m^3]
  Real kinetic_energy = 0;            ///< <|u|^2> / 2 [m^2/s^2]
  Vec3 mean_velocity = Vec3::Zero();  ///< <u> [m/s]
  Real enstrophy = 0;                 ///< <|omega|^2> / 2 [1/s^2]
  Real dissipation = 0;               ///< molecular: 2 nu <S_ij S_ij> [m^2/s^3]
  Real subgrid_dissipation = 0;       ///< 2 <nu_SGS S_ij S_ij> [m^2/s^3]
};

/// Evaluates FlowIntegrals (velocity gradients by fv::least_squares_gradient, which needs the
/// ghost velocities current, as advance() leaves them). Keeps its gradient work array.
class FlowIntegrator {
 public:
  explicit FlowIntegrator(const fv::Geometry& geometry);
  /// `nu_sgs`: per node, or an empty view (no subgrid model). Collective over `comm`.
  FlowIntegrals evaluate(const fv::VectorField& velocity, const fv::ScalarField& nu_sgs,
                         Real kinematic_viscosity, const Communicator& comm);

 private:
  const fv::Geometry& geometry_;
  fv::TensorField grad_u_;
};

/// Time- and plane-averaged profiles along `axis` (0, 1, 2 = x, y, z): the nodes are grouped by
/// that coordinate (planes: coordinates that differ by less than 1e-9 of the domain's extent along
/// the axis are one plane), and every sample() adds the volume-weighted sums of u_i, u_i u_j and
/// nu_SGS of each plane. The profiles are <u_i> and the covariances <u_i u_j> - <u_i><u_j> over
/// the plane and the samples (for a statistically homogeneous plane: the Reynolds stresses).
class PlaneStatistics {
 public:
  /// `plane_coordinates`: the coordinate along `axis` of every node of the whole domain (all
  /// ranks; e.g. the global mesh's, or the folded points' on one rank), from which the planes are
  /// made; `owned_coordinates`: that of each owned node of this rank, in local order.
  PlaneStatistics(const std::vector<Real>& plane_coordinates, const std::vector<Real>& owned_coordinates,
                  int axis);

  /// Adds one sample of the owned nodes. `nu_sgs` may be an empty view.
  void sample(const fv::Geometry& geometry, const fv::VectorField& velocity, const fv::ScalarField& nu_sgs);

  long samples() const { return samples_; }
  Index num_planes() const { return static_cast<Index>(planes_.size()); }
  int axis() const { return axis_; }

  /// One profile row per plane: coordinate, then (column_names()) the means and covariances, the
  /// mean nu_SGS and the number of nodes of the plane (of all ranks). Collective (sums over ranks).
  std::vector<std::vector<double>> rows(const Communicator& comm) const;
  static std::vector<std::string> column_names();

 private:
  int axis_;
  std::vector<Real> planes_;       // sorted plane coordinates
  std::vector<Index> node_plane_;  // per owned node
  std::vector<double> sums_;       // per plane: V, V u_i (3), V u_i u_j (6), V nu_sgs, nodes
  long samples_ = 0;
};

}  // namespace vehaero::flow
