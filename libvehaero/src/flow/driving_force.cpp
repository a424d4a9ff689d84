#include "vehaero/flow/driving_force.hpp"

#include <Kokkos_Core.hpp>
#include <vector>

#include "vehaero/core/error.hpp"

namespace vehaero::flow {

DrivingForce::DrivingForce(const DrivingSpec& spec, const fv::Geometry& geometry,
                           const FlowSettings& settings, const Communicator& comm)
    : spec_(spec), geometry_(geometry), comm_(comm), frame_(std::make_shared<motion::CoupledFrame>()) {
  // Nodes whose velocity the solver prescribes (walls; inlets are refused with a driving force):
  // the force does not move them, so a force a changes the bulk velocity by phi a per unit time.
  std::vector<char> prescribed(static_cast<std::size_t>(geometry.num_nodes), 0);
  const auto node = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geometry.boundary_node);
  for (int p = 0; p < geometry.num_patches(); ++p) {
    const auto it = settings.boundary.find(geometry.patch_names[static_cast<std::size_t>(p)]);
    require(it != settings.boundary.end(), "driving force: patch '{}' has no boundary condition",
            geometry.patch_names[static_cast<std::size_t>(p)]);
    require(it->second.kind != BoundaryCondition::Kind::velocity_inlet,
            "a driving force is for periodic flows: patch '{}' is a velocity inlet", it->first);
    if (it->second.kind != BoundaryCondition::Kind::wall ||
        it->second.wall_model != BoundaryCondition::WallModel::no_slip)
      continue;
    for (Index b = geometry.patch_begin(p); b < geometry.patch_end(p); ++b)
      prescribed[static_cast<std::size_t>(node(b))] = 1;
  }
  const auto vol = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geometry.volume);
  Real free = 0, total = 0;
  for (Index n = 0; n < geometry.num_owned; ++n) {
    total += vol(n);
    if (!prescribed[static_cast<std::size_t>(n)]) free += vol(n);
  }
  free_fraction_ = comm_.sum(free) / comm_.sum(total);
  require(free_fraction_ > 0, "driving force: every node's velocity is prescribed");
}

Real DrivingForce::bulk_velocity(const fv::VectorField& velocity) const {
  const fv::ScalarField vol = geometry_.volume;
  const fv::VectorField u = velocity;
  const Real ex = spec_.direction[0], ey = spec_.direction[1], ez = spec_.direction[2];
  Real flux = 0, volume = 0;
  Kokkos::parallel_reduce(
      "flow::bulk_flux", Kokkos::RangePolicy<fv::ExecSpace>(0, geometry_.num_owned),
      KOKKOS_LAMBDA(Index n, Real & acc) { acc += vol(n) * (u(n, 0) * ex + u(n, 1) * ey + u(n, 2) * ez); },
      flux);
  Kokkos::parallel_reduce(
      "flow::bulk_volume", Kokkos::RangePolicy<fv::ExecSpace>(0, geometry_.num_owned),
      KOKKOS_LAMBDA(Index n, Real & acc) { acc += vol(n); }, volume);
  return comm_.sum(flux) / comm_.sum(volume);
}

Vec3 DrivingForce::before_step(const FlowState& state, Real dt) {
  require(dt > 0, "driving force: the step must be positive, not {}", dt);
  if (spec_.mode == DrivingSpec::Mode::acceleration) {
    acceleration_ = spec_.acceleration;
  } else if (spec_.mode == DrivingSpec::Mode::bulk_velocity) {
    const Real ub = bulk_velocity(state.velocity);
    Real deceleration = 0;
    if (primed_)
      deceleration = free_fraction_ * acceleration_.dot(spec_.direction) - (ub - last_bulk_) / last_dt_;
    acceleration_ = ((deceleration + (spec_.bulk_velocity - ub) / dt) / free_fraction_) * spec_.direction;
    primed_ = true;
    last_bulk_ = ub;
    last_dt_ = dt;
  }
  // The frame's velocity falls by a dt over the step: the solver adds a dt to the free nodes.
  frame_->set_state(state.time, frame_velocity_, -acceleration_);
  frame_velocity_ -= dt * acceleration_;
  return acceleration_;
}

}  // namespace vehaero::flow
