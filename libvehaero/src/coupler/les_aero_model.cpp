#include "vehaero/coupler/les_aero_model.hpp"

#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>

#include "vehaero/aero/surface_loads.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/flow/flow_checkpoint.hpp"

namespace vehaero::coupler {
namespace {

constexpr char kMagic[8] = {'V', 'A', 'L', 'E', 'S', 'M', '0', '1'};

Vec3 earth_velocity(const VehicleMotion& m) {
  return Vec3(m.Xdot(), m.Ydot(), 0.0);
}
Vec3 earth_position(const VehicleMotion& m) {
  return Vec3(m.X, m.Y, 0.0);
}

template <class T>
void put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
void get(std::istream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof v);
  require(static_cast<bool>(in), "LES model checkpoint: truncated");
}
}  // namespace

LesAerodynamicModel::LesAerodynamicModel(const mesh::Mesh& global, flow::FlowSettings settings,
                                         const LesAeroOptions& options, const Communicator& comm,
                                         std::shared_ptr<CgTrack> track)
    : comm_(comm),
      options_(options),
      track_(std::move(track)),
      frame_(std::make_shared<motion::CoupledFrame>()),
      domain_(global, comm) {
  settings.frame = frame_;
  const Real rho = settings.density, nu = settings.kinematic_viscosity;
  flow_ =
      std::make_unique<flow::IncompressibleFlow>(domain_.geometry, std::move(settings), domain_.layout.get());
  if (flow_->settings().les.model || flow_->settings().les.wall_patches.size() > 0)
    flow_->set_wall_geometry(domain_.dm);
  moving_ = std::make_unique<motion::MovingMesh>(domain_.dm.mesh, domain_.dm.geometry, domain_.geometry,
                                                 domain_.exchange.get());
  if (options_.yaw_motion) {
    // The blend's radii from the whole mesh (every rank the same); each rank keeps its nodes' frames.
    motion::BlendedYawOptions blend = options_.blend;
    blend.vehicle_patch = options_.rotating_patch;
    const motion::BlendedYawRotation rotation(global, blend);
    std::vector<Index> nodes(domain_.dm.local_to_global.begin(), domain_.dm.local_to_global.end());
    key_frames_ = std::make_shared<motion::KeyFrames>(rotation, nodes, options_.key_frames);
  }
  integrator_ = std::make_unique<aero::FlowLoadIntegrator>(domain_.dm.mesh, domain_.dm.geometry,
                                                           domain_.geometry, options_.vehicle_patches,
                                                           Vec3::Zero(), rho, nu, domain_.dm.num_owned);
  if (!options_.slices.edges.empty()) {
    options_.slices.validate("LES model slices");
    const auto& points = domain_.dm.mesh.points;
    for (int k = 0; k < options_.slices.count(); ++k) {
      aero::SurfaceLoadOptions o;
      o.num_owned = domain_.dm.num_owned;
      o.owned_mask.resize(points.size());
      for (std::size_t i = 0; i < points.size(); ++i)
        o.owned_mask[i] = options_.slices.slice_of(points[i].x()) == k ? 1 : 0;
      slice_integrators_.emplace_back(domain_.dm.mesh, domain_.dm.geometry, options_.vehicle_patches,
                                      Vec3::Zero(), std::move(o));
    }
  }
}

LesAerodynamicModel::~LesAerodynamicModel() = default;

void LesAerodynamicModel::initialize(const VehicleMotion& motion) {
  if (initialized_ && std::abs(motion.time - state_.time) <= 1e-9 * (1 + std::abs(state_.time))) {
    // Already at this time (after a precursor, or restored from a checkpoint): keep the flow, take
    // the vehicle's motion.
    motion_ = motion;
    yaw0_ = yaw1_ = motion.yaw;
    rate1_ = motion.yaw_rate;
    frame_->set_state(motion.time, earth_velocity(motion), Vec3::Zero());
    if (track_) track_->set(motion.time, earth_position(motion), motion.time, earth_position(motion));
    // The loads are those of the state already held (a restored mesh is only put back at the next
    // step, so they are not recomputed here).
    loads_body_ = aero::fluid_to_body_axes(loads_fluid_, motion.yaw);
    return;
  }
  initialized_ = true;
  motion_ = motion;
  t0_ = t1_ = motion.time;
  yaw0_ = yaw1_ = motion.yaw;
  rate1_ = motion.yaw_rate;
  const Vec3 v = earth_velocity(motion);
  frame_->set_state(motion.time, v, Vec3::Zero());
  if (track_) track_->set(motion.time, earth_position(motion), motion.time, earth_position(motion));
  if (key_frames_) {
    // The yaw over the step: linear from yaw0 at t0 to yaw1 at t1, the rate of the new motion.
    auto attitude = [this](Real t) {
      motion::Attitude a;
      a.yaw = t1_ > t0_ ? yaw0_ + (t - t0_) / (t1_ - t0_) * (yaw1_ - yaw0_) : yaw1_;
      return a;
    };
    auto rate = [this](Real) {
      motion::Attitude a;
      a.yaw = rate1_;
      return a;
    };
    flow_->set_mesh_motion(*moving_, std::make_shared<motion::AttitudeMotion>(key_frames_, attitude, rate),
                           motion.time);
  }
  // Air at rest in the earth frame: -V in the vehicle's frame (the walls take their own values).
  state_ = flow_->make_state([v](const Vec3&) { return Vec3(-v); }, motion.time);
  compute_loads();
}

void LesAerodynamicModel::advance(const VehicleMotion& m1, double dt) {
  require(dt > 0, "LES model: the step must be positive (got {})", dt);
  const WallTimer timer;
  t0_ = state_.time;
  t1_ = state_.time + dt;
  yaw0_ = motion_.yaw;
  yaw1_ = m1.yaw;
  rate1_ = m1.yaw_rate;
  const Vec3 v0 = earth_velocity(motion_), v1 = earth_velocity(m1);
  frame_->set_state(t0_, v0, (v1 - v0) / dt);
  if (track_) track_->set(t0_, earth_position(motion_), t1_, earth_position(m1));
  report_ = flow_->advance(state_, dt);
  motion_ = m1;
  const WallTimer loads_timer;
  compute_loads();
  loads_seconds_ = loads_timer.seconds();
  advance_seconds_ = timer.seconds();
}

double LesAerodynamicModel::max_time_step() const {
  return flow_->next_dt(state_);
}

void LesAerodynamicModel::compute_loads() {
  integrator_->update_geometry(moving_->positions(), Vec3::Zero());
  std::vector<Index> nodes;
  std::vector<Vec3> traction;
  flow_->modelled_wall_traction(nodes, traction);
  const aero::SurfaceLoads l = integrator_->integrate(state_.velocity, state_.pressure,
                                                      flow_->subgrid_viscosity(), comm_, nodes, traction);
  loads_fluid_ = l.total();
  loads_body_ = aero::fluid_to_body_axes(loads_fluid_, motion_.yaw);
  sections_body_.clear();
  for (auto& slice : slice_integrators_) {
    if (options_.yaw_motion) slice.update_geometry(moving_->positions(), Vec3::Zero());
    sections_body_.push_back(
        aero::fluid_to_body_axes(integrator_->integrate_last(slice, comm_).total(), motion_.yaw));
  }
}

void LesAerodynamicModel::save_state(std::ostream& out) const {
  out.write(kMagic, sizeof kMagic);
  const long long sizes[4] = {domain_.geometry.num_nodes, domain_.geometry.num_edges,
                              domain_.geometry.num_boundary, state_.step};
  put(out, sizes);
  put(out, motion_);
  put(out, state_.time);
  put(out, state_.previous_dt);
  put(out, state_.has_previous_rhs);
  put(out, loads_fluid_);
  put(out, loads_body_);
  flow::write_state_fields(out, state_);  // sizes checked by the header above
  const long long np = static_cast<long long>(state_.mesh_positions.size());
  put(out, np);
  out.write(reinterpret_cast<const char*>(state_.mesh_positions.data()),
            static_cast<std::streamsize>(state_.mesh_positions.size() * sizeof(Vec3)));
  require(static_cast<bool>(out), "LES model checkpoint: cannot write");
}

void LesAerodynamicModel::restore_state(std::istream& in) {
  char magic[sizeof kMagic];
  in.read(magic, sizeof magic);
  require(in && std::memcmp(magic, kMagic, sizeof magic) == 0,
          "not a checkpoint of the LES aerodynamic model");
  long long sizes[4];
  get(in, sizes);
  require(sizes[0] == domain_.geometry.num_nodes && sizes[1] == domain_.geometry.num_edges &&
              sizes[2] == domain_.geometry.num_boundary,
          "LES model checkpoint of {} nodes, {} edges, {} boundary entries; this run has {}, {}, {} (same "
          "mesh and "
          "rank count needed)",
          sizes[0], sizes[1], sizes[2], domain_.geometry.num_nodes, domain_.geometry.num_edges,
          domain_.geometry.num_boundary);
  state_.step = static_cast<long>(sizes[3]);
  get(in, motion_);
  get(in, state_.time);
  get(in, state_.previous_dt);
  get(in, state_.has_previous_rhs);
  get(in, loads_fluid_);
  get(in, loads_body_);
  flow::read_state_fields(in, state_, true, "LES model checkpoint");
  long long np = 0;
  get(in, np);
  require(np == static_cast<long long>(state_.mesh_positions.size()),
          "LES model checkpoint of {} mesh positions, this run has {}", np, state_.mesh_positions.size());
  in.read(reinterpret_cast<char*>(state_.mesh_positions.data()),
          static_cast<std::streamsize>(state_.mesh_positions.size() * sizeof(Vec3)));
  require(static_cast<bool>(in), "LES model checkpoint: truncated");
  initialized_ = true;
  t0_ = t1_ = state_.time;
  yaw0_ = yaw1_ = motion_.yaw;
  rate1_ = motion_.yaw_rate;
  flow_->restore_mesh(state_);  // the time step and the outputs need the geometry of these positions
  integrator_->update_geometry(moving_->positions(), Vec3::Zero());
}

}  // namespace vehaero::coupler
