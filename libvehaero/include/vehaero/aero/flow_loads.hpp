#pragma once
// Loads of a flow solution on a set of boundary patches (the body of a bluff-body or vehicle run):
// the nodal static pressure and the viscous traction of the fluid on the wall, integrated by
// SurfaceLoadIntegrator (linear quadrature), summed over the ranks.
//
// Viscous traction at a wall node: t = -rho (nu + nu_SGS) (grad u + grad u^T) n, with n the node's
// fluid-outward unit normal (its summed dual boundary area vector over the selected patches: at an
// edge of the body the mean of the faces' normals) and grad u the least-squares nodal gradient of
// the velocity (exact for a linear field, first order at a no-slip wall in general, where the
// scheme's own wall flux is too). With that n pointing out of the fluid, t is the force per area the
// fluid exerts on the wall: a fluid sliding over a wall in +x drags it in +x.
//
// Wall-modelled patches: there the resolved gradient at the wall is not the wall stress (the first
// cell is in the log layer); pass the wall model's traction (IncompressibleFlow::
// modelled_wall_traction) and it replaces the viscous traction at those nodes. A node on both a
// selected resolved patch and a wall-modelled one takes the modelled traction on all its area.
#include <string>
#include <vector>

#include "vehaero/aero/surface_loads.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/fv/geometry.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/mesh.hpp"

namespace vehaero::aero {

class FlowLoadIntegrator {
 public:
  /// `mesh` and `dual`: this rank's (local) mesh and its dual (the DistributedMesh's, or the
  /// global ones on one rank), `geometry` the fv geometry made of them (same node numbering), which
  /// must outlive this object. `num_owned`: the owned nodes [0, num_owned) whose loads this rank
  /// adds (-1: all). Errors as SurfaceLoadIntegrator's (unknown or repeated patch, ...).
  FlowLoadIntegrator(const mesh::Mesh& mesh, const mesh::DualGeometry& dual, const fv::Geometry& geometry,
                     const std::vector<std::string>& patches, const Vec3& reference_point, Real density,
                     Real kinematic_viscosity, Index num_owned = -1);

  /// Loads (pressure and friction parts) of the nodal velocity (ghosts up to date) and static
  /// pressure [Pa]; `subgrid_viscosity` per node or empty (laminar). Collective over `comm`.
  /// `modelled_nodes` / `modelled_traction` (same length, may be empty): nodes whose viscous
  /// traction is the given one (the wall model's, fluid on wall) [Pa].
  SurfaceLoads integrate(const fv::VectorField& velocity, const fv::ScalarField& pressure,
                         const fv::ScalarField& subgrid_viscosity, const Communicator& comm,
                         const std::vector<Index>& modelled_nodes = {},
                         const std::vector<Vec3>& modelled_traction = {});

  /// The mesh nodes moved (ALE): the surface weights from `points`, moments about `reference_point`.
  void update_geometry(const std::vector<Vec3>& points, const Vec3& reference_point) {
    surface_.update_geometry(points, reference_point);
  }
  /// The loads of the last integrate()'s pressure and traction over the nodes of `part`, an
  /// integrator of this mesh over some of the same patches' nodes (a slice of the vehicle).
  /// Collective over `comm`.
  SurfaceLoads integrate_last(const SurfaceLoadIntegrator& part, const Communicator& comm) const;
  /// The traction of the last integrate() per mesh node (zero away from the patches) [Pa].
  const std::vector<Vec3>& wall_traction() const { return traction_; }
  const SurfaceLoadIntegrator& surface() const { return surface_; }

 private:
  const fv::Geometry& geometry_;
  Real density_, nu_;
  SurfaceLoadIntegrator surface_;
  fv::TensorField grad_;
  std::vector<Vec3> traction_;
  std::vector<Real> pressure_;  // host copy of the last integrate()'s pressure
};

}  // namespace vehaero::aero
