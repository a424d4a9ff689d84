#include "vehaero/flow/incompressible_flow.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

#include "vehaero/core/error.hpp"
#include "vehaero/fv/edge_loop.hpp"
#include "vehaero/fv/operators.hpp"
#include "vehaero/fv/reconstruction.hpp"
#include "vehaero/les/wall_model.hpp"
#include "vehaero/les/wall_units.hpp"

namespace vehaero::flow {
namespace {

using Kind = BoundaryCondition::Kind;

bool is_wall_modelled(const BoundaryCondition& bc) {
  return bc.kind == Kind::wall && bc.wall_model == BoundaryCondition::WallModel::spalding;
}

// Priority of a patch's condition for the nodes it shares with other patches (higher wins).
// A wall-modelled wall ranks below a resolved (no-slip) wall, so a node shared with a no-slip
// patch stays no-slip, and above the inlets like the other walls.
int priority(const BoundaryCondition& bc) {
  switch (bc.kind) {
    case Kind::wall:
      if (is_wall_modelled(bc)) return 3;
      return bc.wall_velocity.squaredNorm() == 0 ? 5 : 4;
    case Kind::velocity_inlet:
      return 2;
    case Kind::free_slip:
      return 1;
    default:
      return 0;
  }
}

}  // namespace

struct IncompressibleFlow::Impl {
  const fv::Geometry* g = nullptr;
  const ParallelLayout* layout = nullptr;  // null on one rank
  fv::FieldHalo halo;
  Communicator comm = Communicator::self();
  FlowSettings s;
  std::vector<const BoundaryCondition*> patch_bc;  // per patch
  std::unique_ptr<PressurePoisson> poisson;

  // Host copy of the node coordinates (for velocity callbacks).
  Kokkos::View<Real* [3], Kokkos::LayoutLeft, Kokkos::HostSpace> coords_host;

  // Nodes with prescribed velocity and the patch whose condition rules each of them.
  fv::IndexArray dirichlet_nodes;
  std::vector<int> dirichlet_patch;
  fv::VectorField dirichlet_values;
  Kokkos::View<int*, fv::MemSpace> is_dirichlet;

  // Free-slip nodes (not Dirichlet): up to three orthonormal normals whose velocity components
  // are removed.
  fv::IndexArray slip_nodes;
  Kokkos::View<int*, fv::MemSpace> slip_count;
  Kokkos::View<Real* [3][3], Kokkos::LayoutLeft, fv::MemSpace> slip_normals;

  // Outlet boundary entries and the share of their node's outlet area.
  fv::IndexArray outlet_entries;
  fv::ScalarField outlet_share;
  std::vector<Index> pressure_fixed_nodes;
  std::vector<Real> pressure_fixed_values;

  Real max_diffusion_rate = 0;  // max_i sum_j alpha_ij / V_i

  // LES closure and wall model (LesSettings, BoundaryCondition::WallModel).
  std::vector<int> node_patch;  // per node: the patch whose condition rules it (-1: interior)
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

  // Phase timing of advance() (StepTimes): consecutive laps of one clock; `phase` is the phase the
  // running lap is charged to. Outside advance() `times` is null and nothing is timed.
  // (One clock read per lap: WallTimer's seconds() + restart() would lose the time between its
  // two reads, which a descheduled process can make large.)
  using LapClock = std::chrono::steady_clock;
  mutable LapClock::time_point lap_start;
  StepTimes* times = nullptr;
  Real* phase = nullptr;
  Real assembly_seconds = 0;
  Real next_lap() const {
    const LapClock::time_point now = LapClock::now();
    const Real seconds = std::chrono::duration<Real>(now - lap_start).count();
    lap_start = now;
    return seconds;
  }
  void charge() const { *phase += next_lap(); }
  void begin_phase(Real& next) {
    charge();
    phase = &next;
  }
  // A ghost refresh, charged to StepTimes::halo inside advance() (on one rank it is a no-op and
  // not timed, which keeps the clock reads per step at about 20).
  template <class Field>
  void update_halo(const Field& f) const {
    if (times == nullptr || !halo.active()) {
      halo.update(f);
      return;
    }
    charge();
    halo.update(f);
    times->halo += next_lap();
  }

  bool closure_active() const { return s.les.model != nullptr || wall_modelled_patches; }
  std::vector<std::string> les_wall_patches() const;
  void set_wall_stencils(const std::vector<Vec3>& points, const mesh::DualGeometry& dual);
  void update_closure(const fv::VectorField& u);

  // Work arrays.
  fv::ScalarField nu, div, rhs, pcorr, node_work;
  fv::ScalarField edge_correction, zero_boundary;
  // Per edge: the weight w_e of the carried flux discrepancy (FlowSettings::skew_flux_memory),
  // and w_e (mdot^n - rho u^n_ij . A) of the current step.
  fv::ScalarField flux_memory_weight, flux_memory;
  fv::VectorField grad_p, conv, lap, rhs_now;
  fv::TensorField grad_u;
  std::unique_ptr<fv::VelocityConvection> convection;  // scheme, region weights, limiter

  void classify_boundary();
  void compute_diffusion_rate();
  void compute_flux_memory_weight();
  void apply_velocity_conditions(const fv::VectorField& u, Real t) const;
  void project_slip(const fv::VectorField& u) const;
};

void IncompressibleFlow::Impl::classify_boundary() {
  const fv::Geometry& geo = *g;
  const auto hbn = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geo.boundary_node);
  const auto hba = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geo.boundary_area);
  const std::size_t nn = static_cast<std::size_t>(geo.num_nodes);
  std::vector<int> best_patch(nn, -1);
  for (int p = 0; p < geo.num_patches(); ++p)
    for (Index b = geo.patch_begin(p); b < geo.patch_end(p); ++b) {
      const auto n = static_cast<std::size_t>(hbn(b));
      if (best_patch[n] < 0 || priority(*patch_bc[static_cast<std::size_t>(p)]) >
                                   priority(*patch_bc[static_cast<std::size_t>(best_patch[n])]))
        best_patch[n] = p;
    }

  std::vector<Index> dn;
  dirichlet_patch.clear();
  std::vector<int> dirichlet_flag(nn, 0);
  for (std::size_t n = 0; n < nn; ++n) {
    if (best_patch[n] < 0) continue;
    const BoundaryCondition& rule = *patch_bc[static_cast<std::size_t>(best_patch[n])];
    const Kind k = rule.kind;
    if ((k == Kind::wall && !is_wall_modelled(rule)) || k == Kind::velocity_inlet) {
      dn.push_back(static_cast<Index>(n));
      dirichlet_patch.push_back(best_patch[n]);
      dirichlet_flag[n] = 1;
    }
  }
  dirichlet_nodes = fv::IndexArray("dirichlet_nodes", static_cast<Index>(dn.size()));
  dirichlet_values = fv::make_vector("dirichlet_values", static_cast<Index>(dn.size()));
  is_dirichlet = Kokkos::View<int*, fv::MemSpace>("is_dirichlet", geo.num_nodes);
  {
    auto h = Kokkos::create_mirror_view(dirichlet_nodes);
    for (std::size_t k = 0; k < dn.size(); ++k) h(static_cast<Index>(k)) = dn[k];
    Kokkos::deep_copy(dirichlet_nodes, h);
    auto hf = Kokkos::create_mirror_view(is_dirichlet);
    for (std::size_t n = 0; n < nn; ++n) hf(static_cast<Index>(n)) = dirichlet_flag[n];
    Kokkos::deep_copy(is_dirichlet, hf);
  }

  // Free-slip normals per node (Gram–Schmidt over the patches' unit normals at the node).
  std::vector<std::vector<Vec3>> normals(nn);
  for (int p = 0; p < geo.num_patches(); ++p) {
    // Wall-modelled walls: zero normal velocity, tangential slip (the wall model's stress acts).
    const BoundaryCondition& slip_bc = *patch_bc[static_cast<std::size_t>(p)];
    if (slip_bc.kind != Kind::free_slip && !is_wall_modelled(slip_bc)) continue;
    for (Index b = geo.patch_begin(p); b < geo.patch_end(p); ++b) {
      const auto n = static_cast<std::size_t>(hbn(b));
      if (dirichlet_flag[n]) continue;
      Vec3 a(hba(b, 0), hba(b, 1), hba(b, 2));
      const Real len = a.norm();
      if (len == 0) continue;
      a /= len;
      for (const Vec3& q : normals[n]) a -= a.dot(q) * q;
      // A normal (almost) in the span of those already there adds no constraint.
      if (a.norm() > 1e-6 && normals[n].size() < 3) normals[n].push_back(a.normalized());
    }
  }
  std::vector<Index> sn;
  for (std::size_t n = 0; n < nn; ++n)
    if (!normals[n].empty()) sn.push_back(static_cast<Index>(n));
  const auto ns = static_cast<Index>(sn.size());
  slip_nodes = fv::IndexArray("slip_nodes", ns);
  slip_count = Kokkos::View<int*, fv::MemSpace>("slip_count", ns);
  slip_normals = Kokkos::View<Real* [3][3], Kokkos::LayoutLeft, fv::MemSpace>("slip_normals", ns);
  {
    auto hn = Kokkos::create_mirror_view(slip_nodes);
    auto hc = Kokkos::create_mirror_view(slip_count);
    auto hv = Kokkos::create_mirror_view(slip_normals);
    for (Index k = 0; k < ns; ++k) {
      const auto& list = normals[static_cast<std::size_t>(sn[static_cast<std::size_t>(k)])];
      hn(k) = sn[static_cast<std::size_t>(k)];
      hc(k) = static_cast<int>(list.size());
      for (std::size_t q = 0; q < list.size(); ++q)
        for (int c = 0; c < 3; ++c) hv(k, static_cast<int>(q), c) = list[q][c];
    }
    Kokkos::deep_copy(slip_nodes, hn);
    Kokkos::deep_copy(slip_count, hc);
    Kokkos::deep_copy(slip_normals, hv);
  }

  // Outlets: entries, area shares, pressure-fixed nodes.
  std::vector<Index> oe;
  std::vector<Real> outlet_area(nn, 0.0);
  std::vector<Real> fixed_value(nn, std::numeric_limits<Real>::quiet_NaN());
  for (int p = 0; p < geo.num_patches(); ++p) {
    const BoundaryCondition& bc = *patch_bc[static_cast<std::size_t>(p)];
    if (bc.kind != Kind::outlet) continue;
    for (Index b = geo.patch_begin(p); b < geo.patch_end(p); ++b) {
      const auto n = static_cast<std::size_t>(hbn(b));
      oe.push_back(b);
      outlet_area[n] += Vec3(hba(b, 0), hba(b, 1), hba(b, 2)).norm();
      fixed_value[n] = bc.outlet_pressure;
    }
  }
  outlet_entries = fv::IndexArray("outlet_entries", static_cast<Index>(oe.size()));
  outlet_share = fv::make_scalar("outlet_share", static_cast<Index>(oe.size()));
  {
    auto he = Kokkos::create_mirror_view(outlet_entries);
    auto hs = Kokkos::create_mirror_view(outlet_share);
    for (std::size_t k = 0; k < oe.size(); ++k) {
      const Index b = oe[k];
      const auto n = static_cast<std::size_t>(hbn(b));
      he(static_cast<Index>(k)) = b;
      const Real a = Vec3(hba(b, 0), hba(b, 1), hba(b, 2)).norm();
      hs(static_cast<Index>(k)) = outlet_area[n] > 0 ? a / outlet_area[n] : 0.0;
    }
    Kokkos::deep_copy(outlet_entries, he);
    Kokkos::deep_copy(outlet_share, hs);
  }
  node_patch = std::move(best_patch);
  pressure_fixed_nodes.clear();
  pressure_fixed_values.clear();
  for (std::size_t n = 0; n < nn; ++n)
    if (!std::isnan(fixed_value[n])) {
      pressure_fixed_nodes.push_back(static_cast<Index>(n));
      pressure_fixed_values.push_back(fixed_value[n]);
    }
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

void IncompressibleFlow::Impl::apply_velocity_conditions(const fv::VectorField& u, Real t) const {
  // Evaluate the prescribed velocities on the host (callbacks), then impose them.
  auto hv = Kokkos::create_mirror_view(dirichlet_values);
  const auto hn = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), dirichlet_nodes);
  for (Index k = 0; k < static_cast<Index>(dirichlet_patch.size()); ++k) {
    const BoundaryCondition& bc =
        *patch_bc[static_cast<std::size_t>(dirichlet_patch[static_cast<std::size_t>(k)])];
    Vec3 v = bc.wall_velocity;
    if (bc.kind == Kind::velocity_inlet) {
      const Index n = hn(k);
      v = bc.inlet(Vec3(coords_host(n, 0), coords_host(n, 1), coords_host(n, 2)), t);
    }
    for (int c = 0; c < 3; ++c) hv(k, c) = v[c];
  }
  Kokkos::deep_copy(dirichlet_values, hv);
  const fv::IndexArray nodes = dirichlet_nodes;
  const fv::VectorField values = dirichlet_values;
  Kokkos::parallel_for(
      "flow::dirichlet_velocity", Kokkos::RangePolicy<fv::ExecSpace>(0, static_cast<Index>(nodes.extent(0))),
      KOKKOS_LAMBDA(Index k) {
        for (int c = 0; c < 3; ++c) u(nodes(k), c) = values(k, c);
      });
  project_slip(u);
}

void IncompressibleFlow::Impl::project_slip(const fv::VectorField& u) const {
  const fv::IndexArray nodes = slip_nodes;
  const auto count = slip_count;
  const auto normals = slip_normals;
  Kokkos::parallel_for(
      "flow::free_slip", Kokkos::RangePolicy<fv::ExecSpace>(0, static_cast<Index>(nodes.extent(0))),
      KOKKOS_LAMBDA(Index k) {
        const Index n = nodes(k);
        for (int q = 0; q < count(k); ++q) {
          const Real un =
              u(n, 0) * normals(k, q, 0) + u(n, 1) * normals(k, q, 1) + u(n, 2) * normals(k, q, 2);
          for (int c = 0; c < 3; ++c) u(n, c) -= un * normals(k, q, c);
        }
      });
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
  m.rhs = fv::make_scalar("pressure_rhs", nn);
  m.pcorr = fv::make_scalar("pressure_correction", nn);
  m.node_work = fv::make_scalar("node_work", nn);
  m.edge_correction = fv::make_scalar("nonorthogonal_flux", geometry.num_edges);
  m.zero_boundary = fv::make_scalar("zero_boundary_flux", geometry.num_boundary);
  m.flux_memory_weight = fv::make_scalar("flux_memory_weight", geometry.num_edges);
  m.flux_memory = fv::make_scalar("flux_memory", geometry.num_edges);
  m.grad_p = fv::make_vector("grad_p", nn);
  m.conv = fv::make_vector("convection", nn);
  m.lap = fv::make_vector("diffusion", nn);
  m.rhs_now = fv::make_vector("explicit_rhs", nn);
  m.grad_u = fv::make_tensor("grad_u", nn);
  m.convection = std::make_unique<fv::VelocityConvection>(geometry, s.convection, s.upwind_fraction, &m.halo);
  m.alpha_sum = fv::make_scalar("alpha_sum", nn);
  m.nu_sgs = fv::make_scalar("nu_sgs", nn);
  m.wall_node_u_tau = fv::make_scalar("wall_node_u_tau", nn);
  m.node_u_tau.assign(static_cast<std::size_t>(nn), 0.0);
  m.no_wall_distance.assign(static_cast<std::size_t>(nn), std::numeric_limits<Real>::infinity());
  for (const auto& name : s.les.wall_patches) geometry.patch_index(name);  // throws naming it
  for (const auto& [name, bc] : s.boundary) m.wall_modelled_patches |= is_wall_modelled(bc);
  m.coords_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geometry.coords);

  const WallTimer assembly;
  m.classify_boundary();
  m.compute_diffusion_rate();
  m.compute_flux_memory_weight();
  m.poisson =
      std::make_unique<PressurePoisson>(geometry, m.pressure_fixed_nodes, s.pressure, s.neumann, layout);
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
  const WallTimer assembly;
  m.g = &geometry;
  m.coords_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geometry.coords);
  m.classify_boundary();  // normals and outlet shares change with the geometry
  m.compute_diffusion_rate();
  m.compute_flux_memory_weight();
  m.poisson->assemble(geometry);
  m.convection->update_geometry(geometry);  // region edges move with the nodes
  m.assembly_seconds = assembly.seconds();
}

Real IncompressibleFlow::assembly_seconds() const {
  return impl_->assembly_seconds;
}

void StepTimes::accumulate(PhaseTimers& timers) const {
  timers.add("flow.closure", closure);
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
  st.time = t0;
  auto hu = Kokkos::create_mirror_view(st.velocity);
  for (Index n = 0; n < geo.num_nodes; ++n) {
    const Vec3 v = u0(Vec3(m.coords_host(n, 0), m.coords_host(n, 1), m.coords_host(n, 2)));
    for (int c = 0; c < 3; ++c) hu(n, c) = v[c];
  }
  Kokkos::deep_copy(st.velocity, hu);
  m.apply_velocity_conditions(st.velocity, t0);
  m.halo.update(st.velocity);
  auto hp = Kokkos::create_mirror_view(st.pressure);
  const Real level = m.pressure_fixed_values.empty() ? 0.0 : m.pressure_fixed_values.front();
  Kokkos::deep_copy(hp, level);
  for (std::size_t k = 0; k < m.pressure_fixed_nodes.size(); ++k)
    hp(m.pressure_fixed_nodes[k]) = m.pressure_fixed_values[k];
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

StepReport IncompressibleFlow::advance(FlowState& st) {
  auto& m = *impl_;
  const fv::Geometry& geo = *m.g;
  const FlowSettings& s = m.s;
  const Real rho = s.density;
  StepReport rep;
  StepTimes& times = rep.times;
  const WallTimer total_timer;
  // Phase timing for this call only (reset even if a step throws).
  struct TimingScope {
    Impl& m;
    ~TimingScope() { m.times = nullptr; }
  } timing_scope{m};
  m.times = &times;
  m.phase = &times.closure;
  m.lap_start = Impl::LapClock::now();
  // 0. LES closure (nu_SGS from grad u^n) and wall model (u_tau, wall shear) before the time step,
  // which depends on nu_SGS through the diffusion number.
  if (m.closure_active()) m.update_closure(st.velocity);
  m.begin_phase(times.momentum);
  rep.dt = next_dt(st);
  rep.courant = courant_number(st, rep.dt);
  const Real dt = rep.dt;
  const Real t1 = st.time + dt;

  const fv::VectorField u = st.velocity;
  const fv::ScalarField p = st.pressure, mdot = st.mass_flux, mb = st.boundary_mass_flux;

  // 1. Explicit convection and diffusion of u^n: H = -C + rho L (integrated, in N).
  if (!m.closure_active()) {  // update_closure() has computed them
    fv::least_squares_gradient(geo, u, m.grad_u);
    m.update_halo(m.grad_u);  // the diffusion's correction reads gradients at both edge ends
  }
  fv::laplacian(geo, m.nu, u, m.grad_u, m.lap);
  // Variable viscosity: the transpose part of 2 div(nu_eff S); the molecular nu multiplies
  // grad(div u) = 0 and is left out (see fv::add_transpose_diffusion).
  if (s.les.model) fv::add_transpose_diffusion(geo, m.nu, s.kinematic_viscosity, m.grad_u, m.lap);
  m.convection->apply(mdot, mb, u, m.grad_u, m.conv);  // grad_u is current at the ghosts
  const fv::VectorField h = m.rhs_now, hold = st.previous_rhs, conv = m.conv, lap = m.lap, gp = m.grad_p;
  fv::for_each_node(
      "flow::explicit_rhs", geo, KOKKOS_LAMBDA(Index n) {
        for (int c = 0; c < 3; ++c) h(n, c) = -conv(n, c) + rho * lap(n, c);
      });
  // Wall model: the modelled wall shear force on the wall nodes' dual cells replaces the viscous
  // wall flux (which laplacian() leaves out on every boundary face anyway).
  if (!m.modelled.wall_node.empty()) {
    auto hh = Kokkos::create_mirror_view(h);  // host space (shear force is a host vector)
    Kokkos::deep_copy(hh, h);
    for (Index k = 0; k < m.modelled.size(); ++k) {
      const auto kk = static_cast<std::size_t>(k);
      for (int c = 0; c < 3; ++c) hh(m.modelled.wall_node[kk], c) += m.modelled_result.shear_force[kk][c];
    }
    Kokkos::deep_copy(h, hh);
  }

  // 2. Predictor with the old pressure gradient; Adams–Bashforth 2 for variable steps.
  m.begin_phase(times.predictor);
  const fv::VectorField area = geo.edge_area, delta = geo.edge_delta;
  const fv::ScalarField alpha = geo.edge_alpha, memory = m.flux_memory, memory_weight = m.flux_memory_weight;
  // What the mass fluxes of the last step hold beyond the interpolated velocity (before the
  // predictor overwrites u^n), to be carried into this step's fluxes on skewed edges.
  fv::for_each_edge(
      "flow::flux_memory", geo, KOKKOS_LAMBDA(Index e, Index i, Index j) {
        Real flux = 0;
        for (int c = 0; c < 3; ++c) flux += 0.5 * (u(i, c) + u(j, c)) * area(e, c);
        memory(e) = memory_weight(e) * (mdot(e) - rho * flux);
      });
  fv::least_squares_gradient(geo, p, m.grad_p);
  m.update_halo(m.grad_p);
  Real a_now = 1, a_old = 0;
  if (st.has_previous_rhs) {
    const Real r = dt / st.previous_dt;
    a_now = 1 + 0.5 * r;
    a_old = -0.5 * r;
  }
  const fv::ScalarField vol = geo.volume;
  const auto dirichlet = m.is_dirichlet;
  fv::for_each_node(
      "flow::predictor", geo, KOKKOS_LAMBDA(Index n) {
        if (dirichlet(n)) return;
        const Real f = dt / (rho * vol(n));
        for (int c = 0; c < 3; ++c)
          u(n, c) += f * (a_now * h(n, c) + a_old * hold(n, c)) - dt / rho * gp(n, c);
      });
  m.apply_velocity_conditions(u, t1);
  m.update_halo(u);

  // 3. Predicted mass fluxes, with the pressure-weighted interpolation that couples neighbouring
  // pressures (vanishes for a linear pressure) and the carried discrepancy of skewed edges.
  fv::for_each_edge(
      "flow::predicted_mass_flux", geo, KOKKOS_LAMBDA(Index e, Index i, Index j) {
        Real flux = 0, gd = 0;
        for (int c = 0; c < 3; ++c) {
          flux += 0.5 * (u(i, c) + u(j, c)) * area(e, c);
          gd += 0.5 * (gp(i, c) + gp(j, c)) * delta(e, c);
        }
        mdot(e) = rho * flux + dt * alpha(e) * (gd - (p(j) - p(i))) + memory(e);
      });
  fv::boundary_flux_of(geo, u, rho, mb);

  // 4. Pressure correction: K p' = -div(mdot*) / dt + div(c), p' = 0 on outlet nodes, with the
  // lagged non-orthogonal face term c of the previous corrector (none on the first solve).
  m.begin_phase(times.pressure_rhs);
  fv::divergence(geo, mdot, mb, m.div);
  const fv::ScalarField div = m.div, rhs = m.rhs, pc = m.pcorr, corr = m.edge_correction, cdiv = m.node_work;
  Kokkos::deep_copy(corr, 0.0);
  int iterations = 0;
  for (int k = 0; k <= s.nonorthogonal_correctors; ++k) {
    if (k > 0) {
      m.begin_phase(times.correction);  // the corrector's extra work
      fv::least_squares_gradient(geo, pc, m.grad_p);
      m.update_halo(m.grad_p);
      fv::for_each_edge(
          "flow::nonorthogonal_term", geo, KOKKOS_LAMBDA(Index e, Index i, Index j) {
            Real c = 0;
            for (int d = 0; d < 3; ++d)
              c += 0.5 * (gp(i, d) + gp(j, d)) * (area(e, d) - alpha(e) * delta(e, d));
            corr(e) = c;
          });
      fv::divergence(geo, corr, m.zero_boundary, cdiv);
      m.begin_phase(times.pressure_rhs);
      fv::for_each_node(
          "flow::pressure_rhs", geo, KOKKOS_LAMBDA(Index n) { rhs(n) = -div(n) / dt + cdiv(n); });
    } else {
      fv::for_each_node(
          "flow::pressure_rhs", geo, KOKKOS_LAMBDA(Index n) { rhs(n) = -div(n) / dt; });
    }
    m.begin_phase(times.pressure_solve);
    rep.pressure = m.poisson->solve(rhs, pc);
    m.charge();
    // solve()'s own right-hand side and ghost refreshes belong to those phases.
    times.pressure_solve -= rep.pressure.rhs_seconds + rep.pressure.halo_seconds;
    times.pressure_rhs += rep.pressure.rhs_seconds;
    times.halo += rep.pressure.halo_seconds;
    iterations += rep.pressure.iterations;
  }
  rep.pressure.iterations = iterations;

  // 5. Corrections of the mass fluxes, the pressure and the velocity.
  m.begin_phase(times.correction);
  fv::for_each_edge(
      "flow::correct_mass_flux", geo,
      KOKKOS_LAMBDA(Index e, Index i, Index j) { mdot(e) -= dt * (alpha(e) * (pc(j) - pc(i)) + corr(e)); });
  fv::for_each_node(
      "flow::correct_pressure", geo, KOKKOS_LAMBDA(Index n) { p(n) += pc(n); });
  fv::least_squares_gradient(geo, pc, m.grad_p);
  fv::for_each_node(
      "flow::correct_velocity", geo, KOKKOS_LAMBDA(Index n) {
        if (dirichlet(n)) return;
        for (int c = 0; c < 3; ++c) u(n, c) -= dt / rho * gp(n, c);
      });
  m.project_slip(u);
  m.update_halo(u);

  // Outlet fluxes close the mass balance of the outlet nodes (their continuity is not part of
  // the pressure equation, whose unknowns are fixed there).
  const fv::IndexArray oe = m.outlet_entries;
  const fv::ScalarField share = m.outlet_share;
  const fv::IndexArray bnode = geo.boundary_node;
  const auto n_out = static_cast<Index>(oe.extent(0));
  if (n_out > 0) {
    Kokkos::parallel_for(
        "flow::outlet_zero", Kokkos::RangePolicy<fv::ExecSpace>(0, n_out),
        KOKKOS_LAMBDA(Index k) { mb(oe(k)) = 0; });
    fv::divergence(geo, mdot, mb, m.div);
    Kokkos::parallel_for(
        "flow::outlet_close", Kokkos::RangePolicy<fv::ExecSpace>(0, n_out),
        KOKKOS_LAMBDA(Index k) { mb(oe(k)) = -div(bnode(oe(k))) * share(k); });
  }

  // Report: divergence left after the correction and the global balance.
  fv::divergence(geo, mdot, mb, m.div);
  Real max_div = 0;
  Kokkos::parallel_reduce(
      "flow::max_divergence", Kokkos::RangePolicy<fv::ExecSpace>(0, geo.num_owned),
      KOKKOS_LAMBDA(Index n, Real & acc) {
        const Real d = (div(n) < 0 ? -div(n) : div(n)) / (rho * vol(n));
        if (d > acc) acc = d;
      },
      Kokkos::Max<Real>(max_div));
  rep.max_divergence = m.comm.max(max_div);
  rep.net_outflow = m.comm.sum(fv::sum(mb));  // boundary entries are owned: no double counting
  Real inflow = 0;
  Kokkos::parallel_reduce(
      "flow::inflow", Kokkos::RangePolicy<fv::ExecSpace>(0, geo.num_boundary),
      KOKKOS_LAMBDA(Index b, Real & acc) { acc += mb(b) < 0 ? -mb(b) : 0.0; }, inflow);
  rep.inflow = m.comm.sum(inflow);

  Kokkos::deep_copy(st.previous_rhs, m.rhs_now);
  st.has_previous_rhs = true;
  st.previous_dt = dt;
  st.time = t1;
  ++st.step;
  rep.step = st.step;
  rep.time = st.time;
  m.charge();
  times.total = total_timer.seconds();
  return rep;
}

}  // namespace vehaero::flow
