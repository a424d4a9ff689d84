#pragma once
// The uniform force per unit mass that drives a periodic flow (a channel): a prescribed
// acceleration, i.e. the mean pressure gradient -grad(p_mean) / rho that a periodic pressure cannot
// carry, or one adjusted every step so that the bulk velocity stays at a target (constant mass
// flow).
//
// It is applied through the solver's frame (FlowSettings::frame, motion/frame.hpp): a frame whose
// velocity changes by -a dt over a step carries the fictitious force +a on every node whose
// velocity is not prescribed, inside the predictor, so the projection sees it. In a periodic
// domain whose walls are at rest in the frame and that has no inlets this is exactly a uniform
// body force (the frame's velocity enters only inlets and earth-fixed walls), and the velocities
// are those relative to the walls.
#include <memory>

#include "vehaero/core/parallel.hpp"
#include "vehaero/core/types.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/fv/geometry.hpp"
#include "vehaero/motion/frame.hpp"

namespace vehaero::flow {

/// [flow.driving] of a case file (flow/flow_case.hpp).
struct DrivingSpec {
  enum class Mode { none, acceleration, bulk_velocity };
  Mode mode = Mode::none;
  Vec3 acceleration = Vec3::Zero();  ///< acceleration mode [m/s^2]
  Real bulk_velocity = 0;            ///< bulk_velocity mode: the target [m/s]
  Vec3 direction = Vec3::UnitX();    ///< bulk_velocity mode: unit vector of the driven component
};

class DrivingForce {
 public:
  /// `geometry`: the solver's; `settings`: its boundary conditions tell which nodes are walls
  /// (their velocity is prescribed, so the force does not act on them).
  DrivingForce(const DrivingSpec& spec, const fv::Geometry& geometry, const FlowSettings& settings,
               const Communicator& comm);

  /// The frame to put into FlowSettings::frame before the solver is made.
  std::shared_ptr<const motion::FrameMotion> frame() const { return frame_; }

  /// Sets the force of the step from `state` (at its start) to state.time + dt, and returns it
  /// [m/s^2]. For a target bulk velocity: the bulk velocity changes over a step by dt (phi a - D),
  /// phi the share of the volume whose velocity is free, D the deceleration by the walls and the
  /// scheme, which varies slowly; D is measured from the last step, and a chosen so that the bulk
  /// velocity reaches the target at the end of this one (dead-beat). The controller's memory is not
  /// in FlowState: after a restart its first step assumes D = 0 and the next corrects it.
  /// Collective.
  Vec3 before_step(const FlowState& state, Real dt);

  /// The force set by the last before_step() (zero before the first).
  const Vec3& acceleration() const { return acceleration_; }

  /// Volume average of u . direction over the domain, wall nodes included [m/s]. Collective.
  Real bulk_velocity(const fv::VectorField& velocity) const;

 private:
  DrivingSpec spec_;
  const fv::Geometry& geometry_;
  Communicator comm_;
  std::shared_ptr<motion::CoupledFrame> frame_;
  Real free_fraction_ = 1;
  Vec3 frame_velocity_ = Vec3::Zero();
  Vec3 acceleration_ = Vec3::Zero();
  bool primed_ = false;
  Real last_bulk_ = 0, last_dt_ = 0;
};

}  // namespace vehaero::flow
