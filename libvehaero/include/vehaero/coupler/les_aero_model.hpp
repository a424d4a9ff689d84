#pragma once
// The LES as the aerodynamic side of a coupled run (seed paper Sections 2.2.1–2.2.3): it owns the
// partitioned mesh, the flow solver in the non-inertial frame of the vehicle's CG, the yaw of the
// vehicle as a motion of the mesh (key frames of a blended rigid rotation) and the integration of
// the surface loads, and exchanges with the vehicle model once per step (explicit coupling).
//
// One advance(motion_{n+1}, dt) over [t_n, t_{n+1}]:
//   - the frame's earth-frame velocity V(t) = (Xdot, Ydot, 0) goes linearly from the motion at t_n
//     to the one at t_{n+1}, so the fictitious force's integral is exactly V_{n+1} - V_n;
//   - the yaw goes linearly from psi_n to psi_{n+1}; the mesh is put at psi_{n+1} through the key
//     frames, the vehicle wall moving with the mesh velocity (psi rate x r);
//   - the CG's earth position goes linearly from (X_n, Y_n) to (X_{n+1}, Y_{n+1}) (track(), for
//     earth-fixed boundary data such as the traversing gust);
//   - one flow step of exactly dt; the loads of the new state, about the CG (the fluid frame's
//     origin), rotated by -psi_{n+1} into body axes.
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "vehaero/aero/flow_loads.hpp"
#include "vehaero/aero/sectional_loads.hpp"
#include "vehaero/coupler/models.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/flow/partitioned_domain.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/halo_exchange.hpp"
#include "vehaero/motion/frame.hpp"
#include "vehaero/motion/mesh_deformation.hpp"
#include "vehaero/motion/moving_mesh.hpp"

namespace vehaero::coupler {

/// The CG's earth-frame position over the current step (linear in time), shared with boundary
/// conditions that are fixed in the earth frame.
class CgTrack {
 public:
  void set(Real t0, const Vec3& x0, Real t1, const Vec3& x1) {
    t0_ = t0;
    t1_ = t1;
    x0_ = x0;
    x1_ = x1;
  }
  Vec3 position(Real t) const {
    if (!(t1_ > t0_)) return x1_;
    return x0_ + (t - t0_) / (t1_ - t0_) * (x1_ - x0_);
  }

 private:
  Real t0_ = 0, t1_ = 0;
  Vec3 x0_ = Vec3::Zero(), x1_ = Vec3::Zero();
};

struct LesAeroOptions {
  std::vector<std::string> vehicle_patches{"vehicle"};  ///< loads are integrated over these
  std::string rotating_patch = "vehicle";               ///< the patch that turns rigidly with the yaw
  motion::KeyFrameOptions key_frames;                   ///< yaw range and spacing
  motion::BlendedYawOptions blend;                      ///< radii of the blended rotation (0: automatic)
  bool yaw_motion = true;                               ///< false: the mesh stays put (translation only)
  /// When given (edges not empty): the loads of each slice of the vehicle patches as well
  /// (sectional_loads()); a node's slice is that of its x in the mesh as given (yaw 0).
  aero::VehicleSlices slices;
};

class LesAerodynamicModel final : public AerodynamicModel {
 public:
  /// `global`: the whole mesh (identical on every rank, in the fluid frame: origin at the CG);
  /// `settings`: the flow case (its frame is replaced by the vehicle's); `track` (may be null): set
  /// every step to the CG's earth position, for earth-fixed boundary data built on it. Collective.
  LesAerodynamicModel(const mesh::Mesh& global, flow::FlowSettings settings, const LesAeroOptions& options,
                      const Communicator& comm, std::shared_ptr<CgTrack> track = nullptr);
  ~LesAerodynamicModel() override;

  /// Starts from air at rest in the earth frame (-V in the frame), the mesh at the motion's yaw. A
  /// model that already holds a state at motion.time (a precursor run through advance(), or a
  /// restored checkpoint) keeps its flow and only takes the motion.
  void initialize(const VehicleMotion& motion) override;
  AeroLoads loads() const override { return loads_body_; }
  void advance(const VehicleMotion& motion_at_new_time, double dt) override;
  double max_time_step() const override;
  std::string name() const override { return "LES"; }
  bool can_checkpoint() const override { return true; }
  /// This rank's part of the state (flow state with the mesh positions, the last motion).
  void save_state(std::ostream& out) const override;
  void restore_state(std::istream& in) override;

  /// Loads of each slice of LesAeroOptions::slices about the CG, body axes, of the last state (empty
  /// without slices); they add up to loads() to round-off.
  const std::vector<AeroLoads>& sectional_loads() const { return sections_body_; }
  /// Loads about the CG in the fluid frame's axes (not yawing), of the last state.
  const AeroLoads& loads_fluid_axes() const { return loads_fluid_; }
  const flow::FlowState& state() const { return state_; }
  const flow::StepReport& last_report() const { return report_; }
  /// Wall seconds of the last advance(): the whole call, and the load integration in it.
  Real last_advance_seconds() const { return advance_seconds_; }
  Real last_loads_seconds() const { return loads_seconds_; }
  const flow::IncompressibleFlow& flow() const { return *flow_; }
  const mesh::DistributedMesh& mesh() const { return domain_.dm; }
  const motion::MovingMesh& moving_mesh() const { return *moving_; }
  const Communicator& comm() const { return comm_; }

 private:
  void compute_loads();
  Communicator comm_;
  LesAeroOptions options_;
  std::shared_ptr<CgTrack> track_;
  std::shared_ptr<motion::CoupledFrame> frame_;
  flow::PartitionedDomain domain_;
  std::unique_ptr<motion::MovingMesh> moving_;
  std::shared_ptr<motion::KeyFrames> key_frames_;
  std::unique_ptr<flow::IncompressibleFlow> flow_;
  std::unique_ptr<aero::FlowLoadIntegrator> integrator_;
  std::vector<aero::SurfaceLoadIntegrator> slice_integrators_;
  std::vector<AeroLoads> sections_body_;
  flow::FlowState state_;
  flow::StepReport report_;
  VehicleMotion motion_;                  // at the state's time
  Real yaw0_ = 0, yaw1_ = 0, rate1_ = 0;  // over the current step
  Real t0_ = 0, t1_ = 0;
  bool initialized_ = false;
  Real advance_seconds_ = 0, loads_seconds_ = 0;
  AeroLoads loads_fluid_, loads_body_;
};

}  // namespace vehaero::coupler
