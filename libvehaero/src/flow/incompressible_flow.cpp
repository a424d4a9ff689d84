#include "vehaero/flow/incompressible_flow.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "boundary_conditions.hpp"
#include "momentum_terms.hpp"
#include "phase_clock.hpp"
#include "pressure_projection.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/fv/edge_loop.hpp"
#include "vehaero/fv/operators.hpp"
#include "vehaero/fv/reconstruction.hpp"
#include "vehaero/les/wall_model.hpp"
#include "vehaero/les/wall_units.hpp"

namespace vehaero::flow {

using Kind = BoundaryCondition::Kind;
using detail::is_wall_modelled;

struct IncompressibleFlow::Impl {
  const fv::Geometry* g = nullptr;
  const ParallelLayout* layout = nullptr;  // null on one rank
  fv::FieldHalo halo;
  Communicator comm = Communicator::self();
  FlowSettings s;
  detail::PatchConditions patch_bc;  // per patch

  // Boundary conditions (built per geometry).
  std::vector<int> node_patch;  // per node: the patch whose condition rules it (-1: interior)
  detail::PrescribedVelocity prescribed;
  detail::SlipProjection slip;
  detail::OutletBalance outlets;

  // Momentum terms and the pressure correction.
  std::unique_ptr<detail::ConvectionTerm> convection;
  std::unique_ptr<detail::DiffusionTerm> diffusion;
  std::unique_ptr<detail::PressureProjection> projection;

  // Host copy of the node coordinates (for velocity callbacks).
  Kokkos::View<Real* [3], Kokkos::LayoutLeft, Kokkos::HostSpace> coords_host;

  Real max_diffusion_rate = 0;  // max_i sum_j alpha_ij / V_i

  // LES closure and wall model (LesSettings, BoundaryCondition::WallModel).
  bool wall_modelled_patches = false;
  fv::ScalarField alpha_sum;        // per node sum_j alpha_ij (diffusion number with nu_SGS)
  fv::ScalarField nu_sgs;           // per node, last closure evaluation
  fv::ScalarField wall_node_u_tau;  // per node: u_tau at wall nodes (0 elsewhere)
  Real max_nu_rate = 0;             // max_i (nu + nu_SGS)_i sum_j alpha_ij / V_i
  bool wall_geometry_set = false;
  std::unique_ptr<les::WallUnits> wall_units;  // with a model that needs wall data
  std::vector<Real> no_wall_distance;          // +inf per node: no walls, no damping
  std::vector<Real> node_u_tau;
  les::WallModelStencil modelled, resolved;  // wall-modelled patches; resolved LES walls
  std::vector<Vec3> modelled_wall_velocity, resolved_wall_velocity;
  les::WallModelResult modelled_result;
  // Periodic (folded) geometry: unfolded node -> folded node, and per folded node the class
  // member nearest to a wall, whose distance and u_tau the node takes.
  std::vector<Index> folded_node_map, wall_member;
  std::vector<Real> folded_wall_distance, unfolded_work;

  // Moving mesh (set_mesh_motion): the geometry *g is moving->geometry(); the mesh velocity at the
  // nodes, host, component-major (what walls moving with the mesh take).
  motion::MovingMesh* moving = nullptr;
  std::shared_ptr<const motion::MeshMotion> law;
  std::vector<Vec3> positions_work, velocity_work;
  std::vector<Real> mesh_velocity;
  void set_mesh_velocity(Real t);
  void refresh_geometry();  // what follows the geometry, the pressure matrix included
  void geometry_moved();
  void move_mesh(Real t1);
  void restore_mesh(const FlowState& st);

  // Phase timing of advance() (StepTimes, phase_clock.hpp).
  detail::PhaseClock clock;
  detail::TimedHalo timed_halo;
  StepTimes* times = nullptr;  // the running step's, while one runs
  Real assembly_seconds = 0;
  template <class Field>
  void update_halo(const Field& f) const {
    timed_halo.update(f);
  }

  bool closure_active() const { return s.les.model != nullptr || wall_modelled_patches; }
  std::vector<std::string> les_wall_patches() const;
  void set_wall_stencils(const std::vector<Vec3>& points, const mesh::DualGeometry& dual);
  void update_closure(const fv::VectorField& u);

  // Work arrays.
  fv::ScalarField nu, node_work, div;
  // Per edge: the weight w_e of the carried flux discrepancy (FlowSettings::skew_flux_memory),
  // and w_e (mdot^n - rho u^n_ij . A) of the current step.
  fv::ScalarField flux_memory_weight, flux_memory;
  fv::VectorField grad_p, grad_p_old, conv, lap, rhs_now;
  fv::TensorField grad_u;

  // Set-up per geometry.
  void build_boundary_conditions();
  void compute_diffusion_rate();
  void compute_flux_memory_weight();
  void set_up_geometry();
  /// Prescribed velocities at time t, then the slip projection.
  void impose_velocity(const fv::VectorField& u, Real t) const;

  // The steps of advance(), in order (incompressible_flow.hpp, steps 1-5).
  void remember_flux_discrepancy(const FlowState& st);
  void explicit_momentum(const FlowState& st, Real dt);
  void predict_velocity(FlowState& st, Real dt, Real t1);
  void predict_mass_flux(FlowState& st, Real dt);
  void correct_velocity(FlowState& st, Real dt);
  void report_balance(const FlowState& st, StepReport& rep);

  // Divergence guard (FlowSettings::max_speed_ratio): the largest squared imposed speed so far, the
  // squared largest speed of the first state advanced (< 0 before the first step), and the check
  // after each step.
  Real imposed_speed2 = 0, initial_speed2 = -1;
  void check_divergence(const FlowState& st);
};

void IncompressibleFlow::Impl::build_boundary_conditions() {
  node_patch = detail::ruling_patches(*g, patch_bc);
  prescribed.build(*g, patch_bc, node_patch);
  slip.build(*g, patch_bc, prescribed.mask());
  outlets.build(*g, patch_bc);
}

void IncompressibleFlow::Impl::compute_diffusion_rate() {
  const fv::Geometry& geo = *g;
  const fv::ScalarField alpha = geo.edge_alpha, vol = geo.volume;
  fv::scatter_edges<1, fv::EdgeScatter::symmetric, fv::EdgeOutput::overwrite>(
      "flow::diffusion_rate", geo, node_work,
      KOKKOS_LAMBDA(Index e, Index, Index, Real * f) { f[0] = alpha(e); });
  Kokkos::deep_copy(alpha_sum, node_work);
  const fv::ScalarField w = node_work;
  Real rate = 0;
  Kokkos::parallel_reduce(
      "flow::max_diffusion_rate", Kokkos::RangePolicy<fv::ExecSpace>(0, geo.num_owned),
      KOKKOS_LAMBDA(Index n, Real & acc) {
        const Real r = w(n) / vol(n);
        if (r > acc) acc = r;
      },
      Kokkos::Max<Real>(rate));
  max_diffusion_rate = comm.max(rate);
}

void IncompressibleFlow::Impl::compute_flux_memory_weight() {
  // w_e = memory * sin(theta_e), theta_e the angle between the dual face's area vector and the
  // edge: |A - alpha d| / (alpha |d|) = tan(theta) cos(theta) for alpha = |A|^2 / (A . d).
  const fv::VectorField area = g->edge_area, delta = g->edge_delta;
  const fv::ScalarField alpha = g->edge_alpha, w = flux_memory_weight;
  const Real memory = s.skew_flux_memory;
  fv::for_each_edge(
      "flow::flux_memory_weight", *g, KOKKOS_LAMBDA(Index e, Index, Index) {
        Real kk = 0, dd = 0;
        for (int c = 0; c < 3; ++c) {
          const Real k = area(e, c) - alpha(e) * delta(e, c);
          kk += k * k;
          dd += delta(e, c) * delta(e, c);
        }
        // Below 1e-6 the face is orthogonal up to the round-off of k (about 1e-16 |A|, magnified
        // by the cancellation in A - alpha d): no memory, so orthogonal meshes run exactly the
        // memoryless scheme on any partition.
        const Real sine = std::sqrt(kk / dd) / alpha(e);
        w(e) = sine < 1e-6 ? 0.0 : memory * sine;
      });
}

// Everything derived from the geometry but the pressure matrix (the constructor and
// update_geometry() assemble that).
void IncompressibleFlow::Impl::set_up_geometry() {
  coords_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g->coords);
  build_boundary_conditions();  // normals and outlet shares change with the geometry
  compute_diffusion_rate();
  compute_flux_memory_weight();
}

void IncompressibleFlow::Impl::impose_velocity(const fv::VectorField& u, Real t) const {
  detail::VelocityFrame frame;
  frame.time = t;
  if (s.frame) frame.frame_velocity = s.frame->velocity(t);
  if (moving) frame.mesh_velocity = &mesh_velocity;
  prescribed.apply(u, frame);
  slip.apply(u);
}

IncompressibleFlow::IncompressibleFlow(const fv::Geometry& geometry, FlowSettings settings,
                                       const ParallelLayout* layout)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.g = &geometry;
  m.layout = layout;
  if (layout) {
    m.halo = layout->halo;
    m.comm = layout->comm;
  } else {
    require(geometry.num_owned == geometry.num_nodes,
            "IncompressibleFlow: a geometry with ghosts needs a layout");
  }
  m.timed_halo = detail::TimedHalo{&m.halo, &m.clock, nullptr};
  m.s = std::move(settings);
  const FlowSettings& s = m.s;
  require(s.density > 0, Location{"", 0, "density"}, "the density must be positive (got {})", s.density);
  require(s.kinematic_viscosity >= 0, Location{"", 0, "kinematic_viscosity"},
          "the kinematic viscosity must not be negative (got {})", s.kinematic_viscosity);
  require(s.upwind_fraction >= 0 && s.upwind_fraction <= 1, Location{"", 0, "upwind_fraction"},
          "the upwind fraction must be in [0, 1] (got {})", s.upwind_fraction);
  if (s.time_step.mode == TimeStepSettings::Mode::fixed)
    require(s.time_step.dt > 0, Location{"", 0, "dt"}, "the time step must be positive (got {})",
            s.time_step.dt);
  else
    require(s.time_step.target_courant > 0 && s.time_step.max_diffusion_number > 0 && s.time_step.max_dt > 0,
            Location{"", 0, "courant"},
            "target Courant number, diffusion number and max_dt must be positive");
  require(s.skew_flux_memory >= 0 && s.skew_flux_memory <= 1, Location{"", 0, "skew_flux_memory"},
          "the skew flux memory must be in [0, 1] (got {})", s.skew_flux_memory);
  require(s.nonorthogonal_correctors >= 0, Location{"", 0, "nonorthogonal_correctors"},
          "the number of non-orthogonal correctors must not be negative (got {})",
          s.nonorthogonal_correctors);
  for (const auto& [name, bc] : s.boundary) {
    geometry.patch_index(name);  // throws, naming the patch, if the mesh has none of that name
    if (bc.kind == Kind::velocity_inlet)
      require(static_cast<bool>(bc.inlet), Location{"", 0, name},
              "velocity inlet '{}' has no velocity function", name);
  }
  for (const auto& name : geometry.patch_names) {
    const auto it = s.boundary.find(name);
    require(it != s.boundary.end(), Location{"", 0, name}, "no boundary condition for patch '{}'", name);
    m.patch_bc.push_back(&it->second);
  }

  const Index nn = geometry.num_nodes;
  m.nu = fv::make_scalar("nu", nn);
  Kokkos::deep_copy(m.nu, s.kinematic_viscosity);
  m.div = fv::make_scalar("div", nn);
  m.node_work = fv::make_scalar("node_work", nn);
  m.flux_memory_weight = fv::make_scalar("flux_memory_weight", geometry.num_edges);
  m.flux_memory = fv::make_scalar("flux_memory", geometry.num_edges);
  m.grad_p = fv::make_vector("grad_p", nn);
  m.conv = fv::make_vector("convection", nn);
  m.lap = fv::make_vector("diffusion", nn);
  m.rhs_now = fv::make_vector("explicit_rhs", nn);
  m.grad_u = fv::make_tensor("grad_u", nn);
  m.convection = std::make_unique<detail::ConvectionTerm>(geometry, s, &m.halo);
  m.diffusion = std::make_unique<detail::DiffusionTerm>(m.s);
  m.alpha_sum = fv::make_scalar("alpha_sum", nn);
  m.nu_sgs = fv::make_scalar("nu_sgs", nn);
  m.wall_node_u_tau = fv::make_scalar("wall_node_u_tau", nn);
  m.node_u_tau.assign(static_cast<std::size_t>(nn), 0.0);
  m.no_wall_distance.assign(static_cast<std::size_t>(nn), std::numeric_limits<Real>::infinity());
  for (const auto& name : s.les.wall_patches) geometry.patch_index(name);  // throws naming it
  for (const auto& [name, bc] : s.boundary) m.wall_modelled_patches |= is_wall_modelled(bc);

  const WallTimer assembly;
  m.set_up_geometry();
  m.projection = std::make_unique<detail::PressureProjection>(geometry, m.outlets.fixed_nodes(), s, layout);
  m.assembly_seconds = assembly.seconds();
}

IncompressibleFlow::~IncompressibleFlow() = default;

std::vector<std::string> IncompressibleFlow::Impl::les_wall_patches() const {
  std::vector<std::string> names = s.les.wall_patches;
  if (names.empty())
    for (const auto& [name, bc] : s.boundary)
      if (bc.kind == Kind::wall) names.push_back(name);
  for (const auto& [name, bc] : s.boundary)  // a wall-modelled patch is a wall for the damping too
    if (is_wall_modelled(bc) && std::find(names.begin(), names.end(), name) == names.end())
      names.push_back(name);
  return names;
}

void IncompressibleFlow::Impl::set_wall_stencils(const std::vector<Vec3>& points,
                                                 const mesh::DualGeometry& dual) {
  std::vector<std::string> modelled_names, resolved_names;
  for (const auto& [name, bc] : s.boundary)
    if (is_wall_modelled(bc)) modelled_names.push_back(name);
  if (s.les.model && s.les.model->needs_wall_data())
    for (const auto& name : les_wall_patches())
      if (!is_wall_modelled(s.boundary.at(name))) resolved_names.push_back(name);
  modelled = modelled_names.empty() ? les::WallModelStencil{}
                                    : les::build_wall_model_stencil(dual, points, modelled_names);
  resolved = resolved_names.empty() ? les::WallModelStencil{}
                                    : les::build_wall_model_stencil(dual, points, resolved_names);
  // The wall velocity each wall node sees: that of the condition ruling the node if it is a wall.
  const auto wall_velocity_of = [&](const les::WallModelStencil& st) {
    std::vector<Vec3> v(st.wall_node.size(), Vec3::Zero());
    for (std::size_t k = 0; k < v.size(); ++k) {
      const int p = node_patch[static_cast<std::size_t>(st.wall_node[k])];
      if (p >= 0 && patch_bc[static_cast<std::size_t>(p)]->kind == Kind::wall)
        v[k] = patch_bc[static_cast<std::size_t>(p)]->wall_velocity;
    }
    return v;
  };
  modelled_wall_velocity = wall_velocity_of(modelled);
  resolved_wall_velocity = wall_velocity_of(resolved);
  modelled_result = {};
  wall_geometry_set = true;
}

void IncompressibleFlow::Impl::update_closure(const fv::VectorField& u) {
  const fv::Geometry& geo = *g;
  const Index nn = geo.num_nodes;
  const Real nu_mol = s.kinematic_viscosity;
  fv::least_squares_gradient(geo, u, grad_u);
  update_halo(grad_u);
  const les::NodalVector velocity = les::NodalVector::component_major(u.data(), nn);
  if (wall_modelled_patches) {
    require(wall_geometry_set,
            "IncompressibleFlow: a patch uses the wall model (wall_model = \"spalding\"): call "
            "set_wall_geometry() with the mesh before advance()");
    if (modelled.size() > 0)
      les::evaluate_wall_model(s.les.wall_law, modelled, velocity, modelled_wall_velocity.data(), nu_mol,
                               s.density, modelled_result);
  }
  if (!s.les.model) return;
  const les::SubgridModel& model = *s.les.model;
  les::SubgridInputs in;
  in.num_nodes = nn;
  in.velocity_gradient = les::NodalTensor::component_major(grad_u.data(), nn);
  in.volume = geo.volume.data();
  in.kinematic_viscosity = nu_mol;
  if (model.needs_wall_data()) {
    const bool has_walls = !les_wall_patches().empty();
    require(!has_walls || wall_geometry_set,
            "IncompressibleFlow: the subgrid model '{}' needs the wall distance: call set_wall_geometry() "
            "with the mesh before advance()",
            model.describe());
    if (wall_units) {
      // u_tau at the wall nodes: the wall model's on wall-modelled patches, the linear-sublayer
      // value sqrt(nu |du_t/dn|) from the first off-wall node on resolved walls.
      auto hw = Kokkos::create_mirror_view(wall_node_u_tau);
      Kokkos::deep_copy(hw, 0.0);
      for (Index k = 0; k < resolved.size(); ++k) {
        const auto kk = static_cast<std::size_t>(k);
        const Vec3 rel = velocity.at(resolved.off_wall_node[kk]) - resolved_wall_velocity[kk];
        const Vec3& n = resolved.normal[kk];
        const Real ut = (rel - rel.dot(n) * n).norm();
        hw(resolved.wall_node[kk]) = les::sublayer_friction_velocity(ut, resolved.distance[kk], nu_mol);
      }
      for (Index k = 0; k < modelled.size(); ++k) {
        const auto kk = static_cast<std::size_t>(k);
        hw(modelled.wall_node[kk]) = modelled_result.friction_velocity[kk];
      }
      Kokkos::deep_copy(wall_node_u_tau, hw);
      update_halo(wall_node_u_tau);  // faces at a partition boundary have ghost nodes
      if (folded_node_map.empty()) {
        wall_units->friction_velocity(wall_units->face_mean(wall_node_u_tau.data()), node_u_tau.data());
        in.wall_distance = wall_units->wall_distance().data();
      } else {  // periodic: WallUnits lives on the unfolded mesh
        for (std::size_t n = 0; n < folded_node_map.size(); ++n) unfolded_work[n] = hw(folded_node_map[n]);
        wall_units->friction_velocity(wall_units->face_mean(unfolded_work.data()), unfolded_work.data());
        for (std::size_t f = 0; f < wall_member.size(); ++f)
          node_u_tau[f] = unfolded_work[static_cast<std::size_t>(wall_member[f])];
        in.wall_distance = folded_wall_distance.data();
      }
    } else {
      in.wall_distance = no_wall_distance.data();  // no walls: y+ = inf, no damping
    }
    in.friction_velocity = node_u_tau.data();
  }
  model.compute(in, nu_sgs.data());
  const fv::ScalarField nu_eff = nu, sgs = nu_sgs, asum = alpha_sum, vol = geo.volume;
  Kokkos::parallel_for(
      "flow::effective_viscosity", Kokkos::RangePolicy<fv::ExecSpace>(0, nn),
      KOKKOS_LAMBDA(Index n) { nu_eff(n) = nu_mol + sgs(n); });
  Real rate = 0;
  Kokkos::parallel_reduce(
      "flow::max_les_diffusion_rate", Kokkos::RangePolicy<fv::ExecSpace>(0, geo.num_owned),
      KOKKOS_LAMBDA(Index n, Real & acc) {
        // nu (sum alpha / V) as in the laminar limit, so nu_SGS = 0 gives its dt to the bit.
        const Real r = nu_eff(n) * (asum(n) / vol(n));
        if (r > acc) acc = r;
      },
      Kokkos::Max<Real>(rate));
  max_nu_rate = comm.max(rate);
}

void IncompressibleFlow::set_wall_geometry(const mesh::Mesh& mesh, const mesh::DualGeometry& dual) {
  auto& m = *impl_;
  require(mesh.num_nodes() == m.g->num_nodes && dual.num_nodes() == m.g->num_nodes,
          "set_wall_geometry: the mesh has {} nodes, the flow geometry {} (a folded periodic mesh is not "
          "supported)",
          mesh.num_nodes(), m.g->num_nodes);
  require(m.layout == nullptr, "set_wall_geometry: a partitioned run needs the DistributedMesh overload");
  m.wall_units.reset();
  m.folded_node_map.clear();
  if (m.s.les.model && m.s.les.model->needs_wall_data() && !m.les_wall_patches().empty())
    m.wall_units = std::make_unique<les::WallUnits>(mesh, m.les_wall_patches());
  m.set_wall_stencils(mesh.points, dual);
}

void IncompressibleFlow::set_wall_geometry(const mesh::Mesh& unfolded_mesh,
                                           const mesh::FoldedDualGeometry& folded) {
  auto& m = *impl_;
  require(
      folded.num_nodes() == m.g->num_nodes && unfolded_mesh.num_nodes() == folded.num_unfolded_nodes(),
      "set_wall_geometry: the folded geometry has {} nodes (the flow geometry {}), the mesh {} (the fold {})",
      folded.num_nodes(), m.g->num_nodes, unfolded_mesh.num_nodes(), folded.num_unfolded_nodes());
  require(m.layout == nullptr, "set_wall_geometry: periodic meshes run on one rank");
  m.wall_units.reset();
  m.folded_node_map.clear();
  if (m.s.les.model && m.s.les.model->needs_wall_data() && !m.les_wall_patches().empty()) {
    m.wall_units = std::make_unique<les::WallUnits>(unfolded_mesh, m.les_wall_patches());
    m.folded_node_map = folded.node_map;
    m.unfolded_work.assign(folded.node_map.size(), 0.0);
    const auto nf = static_cast<std::size_t>(folded.num_nodes());
    m.folded_wall_distance.assign(nf, std::numeric_limits<Real>::infinity());
    m.wall_member.assign(nf, 0);
    for (std::size_t f = 0; f < nf; ++f) m.wall_member[f] = folded.representative[f];
    const auto& d = m.wall_units->wall_distance();
    for (std::size_t n = 0; n < folded.node_map.size(); ++n) {
      const auto f = static_cast<std::size_t>(folded.node_map[n]);
      if (d[n] < m.folded_wall_distance[f]) {
        m.folded_wall_distance[f] = d[n];
        m.wall_member[f] = static_cast<Index>(n);
      }
    }
  }
  // The folded dual's edges join the periodic images; an edge across the periodic boundary has a
  // stored displacement of a box length, which the stencil's normal alignment rejects.
  m.set_wall_stencils(folded.points, folded.dual);
}

void IncompressibleFlow::set_wall_geometry(const mesh::DistributedMesh& dmesh) {
  auto& m = *impl_;
  require(dmesh.num_nodes() == m.g->num_nodes,
          "set_wall_geometry: the mesh has {} nodes, the flow geometry {}", dmesh.num_nodes(),
          m.g->num_nodes);
  m.wall_units.reset();
  if (m.s.les.model && m.s.les.model->needs_wall_data() && !m.les_wall_patches().empty())
    m.wall_units = std::make_unique<les::WallUnits>(dmesh, m.les_wall_patches());
  m.set_wall_stencils(dmesh.mesh.points, dmesh.geometry);
}

const fv::ScalarField& IncompressibleFlow::subgrid_viscosity() const {
  return impl_->nu_sgs;
}
const std::vector<Real>& IncompressibleFlow::friction_velocity() const {
  return impl_->node_u_tau;
}
void IncompressibleFlow::modelled_wall_traction(std::vector<Index>& nodes,
                                                std::vector<Vec3>& traction) const {
  const auto& m = *impl_;
  nodes.clear();
  traction.clear();
  // shear_force is the wall's force on the fluid in the node's dual cell, -rho u_tau^2 t |A|: the
  // fluid's traction on the wall is its opposite per unit wall area.
  if (m.modelled_result.shear_force.size() != m.modelled.wall_node.size()) return;  // not evaluated yet
  for (std::size_t k = 0; k < m.modelled.wall_node.size(); ++k) {
    const Real area = m.modelled.area[k].norm();
    if (!(area > 0)) continue;
    nodes.push_back(m.modelled.wall_node[k]);
    traction.push_back(-m.modelled_result.shear_force[k] / area);
  }
}

const FlowSettings& IncompressibleFlow::settings() const {
  return impl_->s;
}
const fv::Geometry& IncompressibleFlow::geometry() const {
  return *impl_->g;
}

void IncompressibleFlow::update_geometry(const fv::Geometry& geometry) {
  auto& m = *impl_;
  require(geometry.num_nodes == m.g->num_nodes && geometry.num_edges == m.g->num_edges &&
              geometry.num_boundary == m.g->num_boundary,
          "update_geometry: the new geometry has a different topology");
  m.g = &geometry;
  m.refresh_geometry();
}

Real IncompressibleFlow::assembly_seconds() const {
  return impl_->assembly_seconds;
}

std::string IncompressibleFlow::pressure_solver_description() const {
  return impl_->projection->poisson().describe();
}

Real IncompressibleFlow::pressure_couplings_per_row() const {
  return impl_->projection->poisson().couplings_per_row();
}

PreconditionerUse IncompressibleFlow::pressure_preconditioner_use() const {
  return impl_->projection->poisson().preconditioner_use();
}

void StepTimes::accumulate(PhaseTimers& timers) const {
  timers.add("flow.closure", closure);
  timers.add("flow.mesh_motion", mesh_motion);
  timers.add("flow.momentum", momentum);
  timers.add("flow.predictor", predictor);
  timers.add("flow.pressure_rhs", pressure_rhs);
  timers.add("flow.pressure_solve", pressure_solve);
  timers.add("flow.correction", correction);
  timers.add("flow.halo", halo);
  timers.add("flow.total", total);
}

FlowState IncompressibleFlow::make_state(const std::function<Vec3(const Vec3&)>& u0, Real t0) const {
  const auto& m = *impl_;
  const fv::Geometry& geo = *m.g;
  FlowState st;
  st.velocity = fv::make_vector("velocity", geo.num_nodes);
  st.pressure = fv::make_scalar("pressure", geo.num_nodes);
  st.mass_flux = fv::make_scalar("mass_flux", geo.num_edges);
  st.boundary_mass_flux = fv::make_scalar("boundary_mass_flux", geo.num_boundary);
  st.previous_rhs = fv::make_vector("previous_rhs", geo.num_nodes);
  st.pressure_correction = fv::make_scalar("pressure_correction", geo.num_nodes);
  if (m.moving) st.mesh_positions = m.moving->positions();
  st.time = t0;
  auto hu = Kokkos::create_mirror_view(st.velocity);
  for (Index n = 0; n < geo.num_nodes; ++n) {
    const Vec3 v = u0(Vec3(m.coords_host(n, 0), m.coords_host(n, 1), m.coords_host(n, 2)));
    for (int c = 0; c < 3; ++c) hu(n, c) = v[c];
  }
  Kokkos::deep_copy(st.velocity, hu);
  m.impose_velocity(st.velocity, t0);
  m.halo.update(st.velocity);
  auto hp = Kokkos::create_mirror_view(st.pressure);
  const Real level = m.outlets.fixed_values().empty() ? 0.0 : m.outlets.fixed_values().front();
  Kokkos::deep_copy(hp, level);
  for (std::size_t k = 0; k < m.outlets.fixed_nodes().size(); ++k)
    hp(m.outlets.fixed_nodes()[k]) = m.outlets.fixed_values()[k];
  Kokkos::deep_copy(st.pressure, hp);
  m.halo.update(st.pressure);
  fv::edge_flux_of(geo, st.velocity, m.s.density, st.mass_flux);
  fv::boundary_flux_of(geo, st.velocity, m.s.density, st.boundary_mass_flux);
  return st;
}

Real IncompressibleFlow::courant_number(const FlowState& st, Real dt) const {
  const auto& m = *impl_;
  const fv::Geometry& geo = *m.g;
  const fv::ScalarField w = m.node_work, mdot = st.mass_flux, mb = st.boundary_mass_flux, vol = geo.volume;
  fv::scatter_edges<1, fv::EdgeScatter::symmetric, fv::EdgeOutput::overwrite>(
      "flow::courant_edges", geo, w,
      KOKKOS_LAMBDA(Index e, Index, Index, Real * f) { f[0] = mdot(e) < 0 ? -mdot(e) : mdot(e); });
  fv::scatter_boundary<1>(
      "flow::courant_boundary", geo, 0, geo.num_boundary, w,
      KOKKOS_LAMBDA(Index b, Index, Real * f) { f[0] = mb(b) < 0 ? -mb(b) : mb(b); });
  Real rate = 0;
  const Real rho = m.s.density;
  Kokkos::parallel_reduce(
      "flow::courant_max", Kokkos::RangePolicy<fv::ExecSpace>(0, geo.num_owned),
      KOKKOS_LAMBDA(Index n, Real & acc) {
        const Real r = w(n) / (2 * rho * vol(n));
        if (r > acc) acc = r;
      },
      Kokkos::Max<Real>(rate));
  return m.comm.max(rate) * dt;
}

Real IncompressibleFlow::next_dt(const FlowState& st) const {
  const auto& ts = impl_->s.time_step;
  if (ts.mode == TimeStepSettings::Mode::fixed) return ts.dt;
  const Real rate = courant_number(st, 1.0);
  Real dt = ts.max_dt;
  if (rate > 0) dt = std::min(dt, ts.target_courant / rate);
  // With the closure, the diffusion number of nu + nu_SGS of the last closure evaluation (before
  // the first one, of nu alone).
  const Real laminar_diff = impl_->s.kinematic_viscosity * impl_->max_diffusion_rate;
  const Real diff = impl_->s.les.model ? std::max(impl_->max_nu_rate, laminar_diff) : laminar_diff;
  if (diff > 0) dt = std::min(dt, ts.max_diffusion_number / diff);
  require(std::isfinite(dt) && dt < 1e29,
          "no time step from a Courant number for a fluid at rest without viscosity: set max_dt");
  return dt;
}

void IncompressibleFlow::set_mesh_motion(motion::MovingMesh& mesh,
                                         std::shared_ptr<const motion::MeshMotion> law, Real t0) {
  auto& m = *impl_;
  require(&mesh.geometry() == m.g,
          "set_mesh_motion: the moving mesh's geometry is not the one of this solver");
  require(static_cast<bool>(law), "set_mesh_motion: no motion");
  m.moving = &mesh;
  m.law = std::move(law);
  m.law->positions(t0, m.positions_work);
  mesh.reset(m.positions_work);
  m.set_mesh_velocity(t0);
  m.geometry_moved();
}

void IncompressibleFlow::restore_mesh(const FlowState& state) {
  if (impl_->moving) impl_->restore_mesh(state);
}

void IncompressibleFlow::Impl::set_mesh_velocity(Real t) {
  law->velocities(t, velocity_work);
  const std::size_t nn = velocity_work.size();
  mesh_velocity.resize(3 * nn);
  for (std::size_t n = 0; n < nn; ++n)
    for (std::size_t c = 0; c < 3; ++c) mesh_velocity[c * nn + n] = velocity_work[n][static_cast<int>(c)];
}

// What follows the geometry: boundary normals and shares, diffusion rates, skewness weights, the
// pressure matrix, the limiter region and the wall-model stencils (their normals turn with the
// wall). The wall distance of the Van Driest damping is kept from the reference mesh: it is exact
// where the mesh moves rigidly around the vehicle.
void IncompressibleFlow::Impl::refresh_geometry() {
  const WallTimer assembly;
  set_up_geometry();
  projection->assemble(*g);
  convection->update_geometry(*g);
  assembly_seconds = assembly.seconds();
}

void IncompressibleFlow::Impl::geometry_moved() {
  refresh_geometry();
  if (wall_geometry_set && (!modelled.wall_node.empty() || !resolved.wall_node.empty())) {
    const les::WallModelResult kept = modelled_result;
    set_wall_stencils(moving->positions(), moving->dual());
    modelled_result = kept;  // the stress of the last evaluation, still to be used
  }
}

void IncompressibleFlow::Impl::move_mesh(Real t1) {
  if (!moving) return;
  law->positions(t1, positions_work);
  moving->move_to(positions_work);
  set_mesh_velocity(t1);
  geometry_moved();
}

void IncompressibleFlow::Impl::restore_mesh(const FlowState& st) {
  if (st.mesh_positions.empty() || st.mesh_positions == moving->positions()) return;
  moving->reset(st.mesh_positions);
  set_mesh_velocity(st.time);
  geometry_moved();
}

// ---- The SMAC step (incompressible_flow.hpp, steps 1-5) -------------------------------------

void IncompressibleFlow::Impl::remember_flux_discrepancy(const FlowState& st) {
  // What the mass fluxes of the last step hold beyond the interpolated velocity, to be carried into
  // this step's fluxes on skewed edges: taken before the mesh moves (mdot^n belongs to A^n).
  const fv::VectorField u = st.velocity, area = g->edge_area;
  const fv::ScalarField mdot = st.mass_flux, memory = flux_memory, memory_weight = flux_memory_weight;
  const Real rho = s.density;
  fv::for_each_edge(
      "flow::flux_memory", *g, KOKKOS_LAMBDA(Index e, Index i, Index j) {
        Real flux = 0;
        for (int c = 0; c < 3; ++c) flux += 0.5 * (u(i, c) + u(j, c)) * area(e, c);
        memory(e) = memory_weight(e) * (mdot(e) - rho * flux);
      });
  // Moving mesh: the old pressure's gradient on the geometry of t^n too (see predict_velocity).
  if (moving) {
    if (grad_p_old.extent(0) != grad_p.extent(0)) grad_p_old = fv::make_vector("grad_p_old", g->num_nodes);
    fv::least_squares_gradient(*g, st.pressure, grad_p_old);
  }
}

void IncompressibleFlow::Impl::explicit_momentum(const FlowState& st, Real dt) {
  // H = -C + rho L (integrated, in N), plus the modelled wall shear.
  const fv::Geometry& geo = *g;
  const fv::VectorField u = st.velocity;
  if (!closure_active()) {  // update_closure() has computed them
    fv::least_squares_gradient(geo, u, grad_u);
    update_halo(grad_u);  // the diffusion's correction reads gradients at both edge ends
  }
  diffusion->evaluate(geo, nu, u, grad_u, lap);
  convection->evaluate(geo, st.mass_flux, st.boundary_mass_flux, u, grad_u, dt, conv);
  const fv::VectorField h = rhs_now, c_out = conv, l_out = lap;
  const Real rho = s.density;
  fv::for_each_node(
      "flow::explicit_rhs", geo, KOKKOS_LAMBDA(Index n) {
        for (int c = 0; c < 3; ++c) h(n, c) = -c_out(n, c) + rho * l_out(n, c);
      });
  // Wall model: the modelled wall shear force on the wall nodes' dual cells replaces the viscous
  // wall flux (which laplacian() leaves out on every boundary face anyway).
  if (!modelled.wall_node.empty()) {
    auto hh = Kokkos::create_mirror_view(h);  // host space (shear force is a host vector)
    Kokkos::deep_copy(hh, h);
    for (Index k = 0; k < modelled.size(); ++k) {
      const auto kk = static_cast<std::size_t>(k);
      for (int c = 0; c < 3; ++c) hh(modelled.wall_node[kk], c) += modelled_result.shear_force[kk][c];
    }
    Kokkos::deep_copy(h, hh);
  }
}

void IncompressibleFlow::Impl::predict_velocity(FlowState& st, Real dt, Real t1) {
  // u* = u^n + dt/(rho V) [(1 + r/2) H^n - (r/2) H^{n-1}] - dt/rho grad p^n (Euler on the first step).
  const fv::Geometry& geo = *g;
  fv::least_squares_gradient(geo, st.pressure, grad_p);
  if (moving) {
    // The Adams–Bashforth terms are centred at t^{n+1/2}; on a turning mesh the nodal vectors turn
    // with the nodes, so grad p^n on the new geometry alone would point half a step's rotation away
    // from them (a first-order error in time, tests/motion_rotation): take the mean of its values
    // on the geometries of t^n and t^{n+1}. A linear p has the same gradient on both.
    const fv::VectorField now = grad_p, old = grad_p_old;
    fv::for_each_node(
        "flow::centred_pressure_gradient", geo, KOKKOS_LAMBDA(Index n) {
          for (int c = 0; c < 3; ++c) now(n, c) = 0.5 * (now(n, c) + old(n, c));
        });
  }
  update_halo(grad_p);
  Real a_now = 1, a_old = 0;
  if (st.has_previous_rhs) {
    const Real r = dt / st.previous_dt;
    a_now = 1 + 0.5 * r;
    a_old = -0.5 * r;
  }
  const fv::VectorField u = st.velocity, h = rhs_now, hold = st.previous_rhs, gp = grad_p;
  const fv::ScalarField vol = geo.volume;
  const auto fixed = prescribed.mask();
  const Real rho = s.density;
  // The frame's fictitious force -a as its exact integral over the step (motion/frame.hpp); zero
  // in the inertial frame, where subtracting it changes no bit.
  Vec3 dv = Vec3::Zero();
  if (s.frame) dv = s.frame->velocity(t1) - s.frame->velocity(st.time);
  const Real dvx = dv[0], dvy = dv[1], dvz = dv[2];
  fv::for_each_node(
      "flow::predictor", geo, KOKKOS_LAMBDA(Index n) {
        if (fixed(n)) return;
        const Real f = dt / (rho * vol(n));
        const Real frame_change[3] = {dvx, dvy, dvz};
        for (int c = 0; c < 3; ++c)
          u(n, c) += f * (a_now * h(n, c) + a_old * hold(n, c)) - dt / rho * gp(n, c) - frame_change[c];
      });
  impose_velocity(u, t1);
  update_halo(u);
}

void IncompressibleFlow::Impl::predict_mass_flux(FlowState& st, Real dt) {
  // mdot* = rho u*_ij . A + dt alpha [grad p^n_ij . d - (p^n_j - p^n_i)] + carried discrepancy: the
  // pressure-weighted interpolation couples neighbouring pressures (it vanishes for a linear p).
  const fv::Geometry& geo = *g;
  const fv::VectorField u = st.velocity, gp = grad_p, area = geo.edge_area, delta = geo.edge_delta;
  const fv::ScalarField p = st.pressure, mdot = st.mass_flux, alpha = geo.edge_alpha, memory = flux_memory;
  const Real rho = s.density;
  fv::for_each_edge(
      "flow::predicted_mass_flux", geo, KOKKOS_LAMBDA(Index e, Index i, Index j) {
        Real flux = 0, gd = 0;
        for (int c = 0; c < 3; ++c) {
          flux += 0.5 * (u(i, c) + u(j, c)) * area(e, c);
          gd += 0.5 * (gp(i, c) + gp(j, c)) * delta(e, c);
        }
        mdot(e) = rho * flux + dt * alpha(e) * (gd - (p(j) - p(i))) + memory(e);
      });
  fv::boundary_flux_of(geo, u, rho, st.boundary_mass_flux);
}

void IncompressibleFlow::Impl::correct_velocity(FlowState& st, Real dt) {
  // p = p^n + p', u = u* - dt/rho grad p'.
  const fv::Geometry& geo = *g;
  const fv::ScalarField p = st.pressure, pc = st.pressure_correction;
  const fv::VectorField u = st.velocity, gp = grad_p;
  const auto fixed = prescribed.mask();
  const Real rho = s.density;
  fv::for_each_node(
      "flow::correct_pressure", geo, KOKKOS_LAMBDA(Index n) { p(n) += pc(n); });
  fv::least_squares_gradient(geo, pc, grad_p);
  fv::for_each_node(
      "flow::correct_velocity", geo, KOKKOS_LAMBDA(Index n) {
        if (fixed(n)) return;
        for (int c = 0; c < 3; ++c) u(n, c) -= dt / rho * gp(n, c);
      });
  slip.apply(u);
  update_halo(u);
}

void IncompressibleFlow::Impl::report_balance(const FlowState& st, StepReport& rep) {
  // Divergence left after the correction and the global balance.
  const fv::Geometry& geo = *g;
  const fv::ScalarField mb = st.boundary_mass_flux, d = div, vol = geo.volume;
  const Real rho = s.density;
  fv::divergence(geo, st.mass_flux, mb, div);
  Real max_div = 0;
  Kokkos::parallel_reduce(
      "flow::max_divergence", Kokkos::RangePolicy<fv::ExecSpace>(0, geo.num_owned),
      KOKKOS_LAMBDA(Index n, Real & acc) {
        const Real a = (d(n) < 0 ? -d(n) : d(n)) / (rho * vol(n));
        if (a > acc) acc = a;
      },
      Kokkos::Max<Real>(max_div));
  rep.max_divergence = comm.max(max_div);
  rep.net_outflow = comm.sum(fv::sum(mb));  // boundary entries are owned: no double counting
  Real inflow = 0;
  Kokkos::parallel_reduce(
      "flow::inflow", Kokkos::RangePolicy<fv::ExecSpace>(0, geo.num_boundary),
      KOKKOS_LAMBDA(Index b, Real & acc) { acc += mb(b) < 0 ? -mb(b) : 0.0; }, inflow);
  rep.inflow = comm.sum(inflow);
}

namespace {

// Per node: |u|^2, or +inf where a velocity component or the pressure is not finite (NaN compares
// false), so that one Max reduction finds both kinds of divergence.
struct SpeedScore {
  fv::VectorField u;
  fv::ScalarField p;
  KOKKOS_INLINE_FUNCTION Real operator()(Index n) const {
    constexpr Real largest = std::numeric_limits<Real>::max();
    const Real s2 = u(n, 0) * u(n, 0) + u(n, 1) * u(n, 1) + u(n, 2) * u(n, 2);
    const Real pa = p(n) < 0 ? -p(n) : p(n);
    return (s2 <= largest && pa <= largest) ? s2 : std::numeric_limits<Real>::infinity();
  }
};

Real max_score(const fv::VectorField& u, const fv::ScalarField& p, Index num_owned) {
  const SpeedScore score{u, p};
  Real worst = 0;
  Kokkos::parallel_reduce(
      "flow::divergence_guard", Kokkos::RangePolicy<fv::ExecSpace>(0, num_owned),
      KOKKOS_LAMBDA(Index n, Real & acc) {
        const Real s = score(n);
        if (s > acc) acc = s;
      },
      Kokkos::Max<Real>(worst));
  return worst;
}

}  // namespace

void IncompressibleFlow::Impl::check_divergence(const FlowState& st) {
  const fv::Geometry& geo = *g;
  const SpeedScore score{st.velocity, st.pressure};
  const auto fixed = prescribed.mask();
  // The velocity scale: the largest imposed speed of this step (finite values only).
  Real imposed = 0;
  Kokkos::parallel_reduce(
      "flow::imposed_speed", Kokkos::RangePolicy<fv::ExecSpace>(0, geo.num_owned),
      KOKKOS_LAMBDA(Index n, Real & acc) {
        const Real s = fixed(n) ? score(n) : 0.0;
        if (s > acc && s <= std::numeric_limits<Real>::max()) acc = s;
      },
      Kokkos::Max<Real>(imposed));
  imposed_speed2 = std::max(imposed_speed2, comm.max(imposed));
  // The imposed speeds when there are any: they do not depend on where a run (re)started.
  const Real velocity_scale2 = imposed_speed2 > 0 ? imposed_speed2 : initial_speed2;
  const Real local_worst = max_score(st.velocity, st.pressure, geo.num_owned);
  const Real worst = comm.max(local_worst);
  const Real ratio = s.max_speed_ratio;
  const Real limit2 =
      ratio > 0 && velocity_scale2 > 0 ? ratio * ratio * velocity_scale2 : std::numeric_limits<Real>::max();
  if (worst <= limit2) return;

  // Rare path: the lowest rank holding the worst node describes it to all (host copies).
  const int reporter = static_cast<int>(comm.min(local_worst == worst ? comm.rank() : comm.size()));
  // kind (1 velocity component, 2 pressure, 3 speed above the limit, 4 |u|^2 overflows), component,
  // value, x, y, z, u_x, u_y, u_z
  std::vector<double> info(9, 0.0);
  if (comm.rank() == reporter) {
    auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.velocity);
    auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.pressure);
    auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geo.coords);
    for (Index n = 0; n < geo.num_owned; ++n) {
      const Real s2 = u(n, 0) * u(n, 0) + u(n, 1) * u(n, 1) + u(n, 2) * u(n, 2);
      if (std::isfinite(s2) && std::isfinite(p(n)) && !(s2 > limit2)) continue;
      int c = 0;
      while (c < 3 && std::isfinite(u(n, c))) ++c;
      if (c < 3) {
        info[0] = 1;
        info[1] = c;
        info[2] = u(n, c);
      } else if (!std::isfinite(p(n))) {
        info[0] = 2;
        info[2] = p(n);
      } else {
        info[0] = std::isfinite(s2) ? 3 : 4;
        info[2] = std::sqrt(s2);
      }
      for (int k = 0; k < 3; ++k) {
        info[static_cast<std::size_t>(3 + k)] = x(n, k);
        info[static_cast<std::size_t>(6 + k)] = u(n, k);
      }
      break;
    }
  }
  comm.sum_in_place(info);  // zeros elsewhere: every rank gets the reporter's values
  const int kind = static_cast<int>(info[0]);
  const std::string where =
      fmt::format("at the node at ({:.6g}, {:.6g}, {:.6g}) m", info[3], info[4], info[5]);
  std::string what;
  if (kind == 1)
    what = fmt::format("field velocity: u_{} = {} {}", "xyz"[static_cast<int>(info[1])], info[2], where);
  else if (kind == 2)
    what = fmt::format("field pressure: p = {} {}", info[2], where);
  else if (kind == 4)
    what = fmt::format("field velocity: |u| overflows (u = ({:.3g}, {:.3g}, {:.3g}) m/s) {}", info[6],
                       info[7], info[8], where);
  else
    what = fmt::format(
        "field velocity: |u| = {:.4g} m/s {}, more than {:g} times the flow's velocity scale "
        "{:.4g} m/s (the largest imposed speed)",
        info[2], where, ratio, std::sqrt(velocity_scale2));
  throw DivergenceError(
      fmt::format("the flow diverged at step {} (t = {:.9g} s): {}", st.step, st.time, what));
}

StepReport IncompressibleFlow::advance(FlowState& st, Real given_dt) {
  auto& m = *impl_;
  StepReport rep;
  StepTimes& times = rep.times;
  const WallTimer total_timer;
  const detail::StepTiming timing(m.clock);
  m.timed_halo.seconds = &times.halo;
  if (st.pressure_correction.extent(0) != static_cast<std::size_t>(m.g->num_nodes))  // a state made by hand
    st.pressure_correction = fv::make_scalar("pressure_correction", m.g->num_nodes);
  if (m.initial_speed2 < 0) {
    // The velocity scale of a flow without imposed speeds (a decaying vortex): its first state's.
    const Real initial = m.comm.max(max_score(st.velocity, st.pressure, m.g->num_owned));
    m.initial_speed2 = std::isfinite(initial) ? initial : 0;
  }
  if (m.moving) {
    const auto phase = m.clock.enter(times.mesh_motion);
    m.restore_mesh(st);
  }
  {
    // LES closure (nu_SGS from grad u^n) and wall model before the time step, which depends on
    // nu_SGS through the diffusion number.
    const auto phase = m.clock.enter(times.closure);
    if (m.closure_active()) m.update_closure(st.velocity);
  }
  {
    const auto phase = m.clock.enter(times.momentum);
    rep.dt = given_dt > 0 ? given_dt : next_dt(st);
    rep.courant = courant_number(st, rep.dt);
  }
  const Real dt = rep.dt, t1 = st.time + dt;
  {
    const auto phase = m.clock.enter(times.predictor);
    m.remember_flux_discrepancy(st);
  }
  {
    const auto phase = m.clock.enter(times.mesh_motion);
    m.move_mesh(t1);
  }
  {
    const auto phase = m.clock.enter(times.momentum);
    m.explicit_momentum(st, dt);
  }
  {
    const auto phase = m.clock.enter(times.predictor);
    m.predict_velocity(st, dt, t1);
    m.predict_mass_flux(st, dt);
  }
  rep.pressure = m.projection->project(*m.g, st.mass_flux, st.boundary_mass_flux, dt, st.pressure_correction,
                                       m.clock, times, m.timed_halo);
  {
    const auto phase = m.clock.enter(times.correction);
    m.correct_velocity(st, dt);
    m.outlets.close(*m.g, st.mass_flux, st.boundary_mass_flux, m.div);
    m.report_balance(st, rep);
    Kokkos::deep_copy(st.previous_rhs, m.rhs_now);
  }
  if (m.moving) st.mesh_positions = m.moving->positions();
  st.has_previous_rhs = true;
  st.previous_dt = dt;
  st.time = t1;
  ++st.step;
  rep.step = st.step;
  rep.time = st.time;
  {
    const auto phase = m.clock.enter(times.correction);
    m.check_divergence(st);
  }
  m.clock.stop();
  times.total = total_timer.seconds();
  return rep;
}

}  // namespace vehaero::flow
