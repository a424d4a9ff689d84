#include "vehaero/aero/flow_loads.hpp"

#include <Kokkos_Core.hpp>

#include "vehaero/fv/operators.hpp"

namespace vehaero::aero {

namespace {
SurfaceLoadOptions owned(Index num_owned) {
  SurfaceLoadOptions o;
  o.num_owned = num_owned;
  return o;
}
}  // namespace

FlowLoadIntegrator::FlowLoadIntegrator(const mesh::Mesh& mesh, const mesh::DualGeometry& dual,
                                       const fv::Geometry& geometry, const std::vector<std::string>& patches,
                                       const Vec3& reference_point, Real density, Real kinematic_viscosity,
                                       Index num_owned)
    : geometry_(geometry),
      density_(density),
      nu_(kinematic_viscosity),
      surface_(mesh, dual, patches, reference_point, owned(num_owned)),
      grad_(fv::make_tensor("aero::flow_loads_grad_u", geometry.num_nodes)),
      traction_(static_cast<std::size_t>(mesh.num_nodes()), Vec3::Zero()) {
  require(geometry.num_nodes == mesh.num_nodes(), "flow loads: the geometry has {} nodes, the mesh {}",
          geometry.num_nodes, mesh.num_nodes());
}

SurfaceLoads FlowLoadIntegrator::integrate(const fv::VectorField& velocity, const fv::ScalarField& pressure,
                                           const fv::ScalarField& subgrid_viscosity, const Communicator& comm,
                                           const std::vector<Index>& modelled_nodes,
                                           const std::vector<Vec3>& modelled_traction) {
  require(modelled_nodes.size() == modelled_traction.size(),
          "flow loads: {} wall-modelled nodes but {} tractions", modelled_nodes.size(),
          modelled_traction.size());
  fv::least_squares_gradient(geometry_, velocity, grad_);
  auto g = Kokkos::create_mirror_view(grad_);
  Kokkos::deep_copy(g, grad_);
  auto nu_t = Kokkos::create_mirror_view(subgrid_viscosity);
  Kokkos::deep_copy(nu_t, subgrid_viscosity);
  const bool les = nu_t.extent(0) == static_cast<std::size_t>(geometry_.num_nodes);
  const auto& nodes = surface_.nodes();
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const Index i = nodes[k];
    const Vec3& a = surface_.dual_area()[k];
    const Real area = a.norm();
    Vec3 t = Vec3::Zero();
    if (area > 0) {
      Eigen::Matrix3d G;
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) G(r, q) = g(i, r, q);
      const Real mu = density_ * (nu_ + (les ? nu_t(i) : 0.0));
      t = -mu * (G + G.transpose()) * (a / area);
    }
    traction_[static_cast<std::size_t>(i)] = t;
  }
  for (std::size_t k = 0; k < modelled_nodes.size(); ++k) {
    const Index i = modelled_nodes[k];
    require(i >= 0 && i < geometry_.num_nodes, "flow loads: wall-modelled node {} outside [0, {})", i,
            geometry_.num_nodes);
    traction_[static_cast<std::size_t>(i)] = modelled_traction[k];
  }
  auto p = Kokkos::create_mirror_view(pressure);
  Kokkos::deep_copy(p, pressure);
  pressure_.assign(p.data(), p.data() + p.extent(0));
  SurfaceFields f;
  f.pressure = pressure_.data();
  f.wall_shear = NodalVectors::aos(traction_.data());
  return surface_.integrate(f, comm);
}

SurfaceLoads FlowLoadIntegrator::integrate_last(const SurfaceLoadIntegrator& part,
                                                const Communicator& comm) const {
  require(!pressure_.empty(), "flow loads: integrate_last before any integrate");
  SurfaceFields f;
  f.pressure = pressure_.data();
  f.wall_shear = NodalVectors::aos(traction_.data());
  return part.integrate(f, comm);
}

}  // namespace vehaero::aero
