#pragma once
// Incompressible Navier–Stokes on the median dual: fractional-step SMAC with second-order
// Adams–Bashforth for convection and diffusion (first step Euler), collocated velocity and
// pressure, edge mass fluxes with a pressure-weighted (Rhie–Chow type) interpolation, and a
// pressure-correction Poisson equation through PETSc (seed paper Sections 2.2.1, 2.3.2).
//
// One step from (u^n, p^n, mdot^n):
//   1. H^n = -C(mdot^n, u^n) + rho nu L(u^n)         (integrated convection and diffusion)
//   2. u* = u^n + dt/(rho V) [(1 + r/2) H^n - (r/2) H^{n-1}] - dt/rho grad p^n,  r = dt/dt_old
//      (Euler on the first step); velocity boundary conditions imposed on u*
//   3. mdot*_ij = rho (u*_i + u*_j)/2 . A_ij + dt alpha_ij [ (grad p^n)_ij . d_ij - (p^n_j - p^n_i) ]
//               + w_ij [ mdot^n_ij - rho (u^n_i + u^n_j)/2 . A_ij ]
//      (w_ij = skew_flux_memory sin(theta_ij), theta_ij the angle between A_ij and d_ij; see
//      FlowSettings::skew_flux_memory)
//   4. K p' = -div(mdot*) / dt + div(c)   (K: PressurePoisson's compact dual Laplacian;
//      c_ij = grad p'_ij . (A_ij - alpha_ij d_ij) from the previous corrector, 0 at first)
//   5. mdot_ij = mdot*_ij - dt [alpha_ij (p'_j - p'_i) + c_ij],  p = p^n + p',
//      u = u* - dt/rho grad p'
// so that the discrete divergence of the new mass fluxes is the Poisson solver's residual.
//
// Sign conventions: see fv/geometry.hpp (edge mass flux positive from edge_i to edge_j,
// boundary mass flux positive out of the domain). Pressure is in Pa, mass fluxes in kg/s.
//
// State (FlowState), geometry (fv::Geometry) and settings (FlowSettings) are separate objects:
// the solver keeps a reference to the geometry and owns only work arrays and the pressure
// solver, so a moved mesh is an update_geometry() call and a restart is a saved FlowState.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vehaero/core/error.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/core/types.hpp"
#include "vehaero/flow/pressure_poisson.hpp"
#include "vehaero/fv/geometry.hpp"
#include "vehaero/fv/reconstruction.hpp"
#include "vehaero/les/subgrid_model.hpp"
#include "vehaero/les/wall_law.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/mesh.hpp"
#include "vehaero/mesh/periodic.hpp"
#include "vehaero/motion/frame.hpp"
#include "vehaero/motion/moving_mesh.hpp"

namespace vehaero::flow {

/// Velocity prescribed on a patch as a function of position and time (inlets, gusts).
using VelocityFunction = std::function<Vec3(const Vec3& x, Real t)>;

/// Boundary condition of one patch. Where patches meet, a node takes the condition of the
/// highest priority: wall (stationary before moving) > velocity inlet > free slip > outlet.
struct BoundaryCondition {
  enum class Kind { wall, velocity_inlet, free_slip, outlet };
  Kind kind = Kind::wall;
  Vec3 wall_velocity = Vec3::Zero();  ///< wall: the velocity of the wall (zero = no-slip)
  VelocityFunction inlet;             ///< velocity_inlet: u(x, t)
  Real outlet_pressure = 0;           ///< outlet: static pressure held on the outlet nodes [Pa]
  /// wall: how the wall stress enters. no_slip: the wall nodes take wall_velocity (resolved wall).
  /// spalding: log-law wall model (LesSettings::wall_law): the wall nodes keep zero normal velocity
  /// relative to the wall and slip tangentially, and the modelled shear force -rho u_tau^2 t |A|
  /// (les::evaluate_wall_model, u_tau from the first off-wall node) replaces the viscous wall flux
  /// in their momentum balance. Needs IncompressibleFlow::set_wall_geometry().
  enum class WallModel { no_slip, spalding };
  WallModel wall_model = WallModel::no_slip;
  /// wall: at rest in the earth frame (a road under a vehicle that the solver's frame follows),
  /// so its velocity in the solver's frame is wall_velocity - V_frame(t). Otherwise (the default)
  /// the wall is at rest in the solver's frame and moves with the mesh nodes: its velocity is
  /// wall_velocity plus the mesh velocity (omega x r on a rotating vehicle; zero on a fixed mesh).
  bool earth_fixed = false;

  static BoundaryCondition no_slip() { return {}; }
  static BoundaryCondition moving_wall(const Vec3& velocity) {
    BoundaryCondition bc;
    bc.wall_velocity = velocity;
    return bc;
  }
  /// A wall (moving tangentially at `velocity`) with the log-law wall model.
  static BoundaryCondition wall_modelled(const Vec3& velocity = Vec3::Zero()) {
    BoundaryCondition bc = moving_wall(velocity);
    bc.wall_model = WallModel::spalding;
    return bc;
  }
  static BoundaryCondition velocity_inlet(VelocityFunction u) {
    BoundaryCondition bc;
    bc.kind = Kind::velocity_inlet;
    bc.inlet = std::move(u);
    return bc;
  }
  static BoundaryCondition free_slip() {
    BoundaryCondition bc;
    bc.kind = Kind::free_slip;
    return bc;
  }
  /// Gradient-free (zero normal derivative) velocity with the pressure held at `pressure`.
  static BoundaryCondition outlet(Real pressure = 0) {
    BoundaryCondition bc;
    bc.kind = Kind::outlet;
    bc.outlet_pressure = pressure;
    return bc;
  }
};

struct TimeStepSettings {
  enum class Mode { fixed, courant };
  Mode mode = Mode::courant;
  Real dt = 1e-3;             ///< fixed mode
  Real target_courant = 0.5;  ///< courant mode: largest nodal Courant number
  /// courant mode: also keep the explicit diffusion number nu dt sum_j alpha_ij / V_i below
  /// this (Adams–Bashforth 2 is stable for real eigenvalues down to -1, i.e. 0.5 here).
  Real max_diffusion_number = 0.4;
  Real max_dt = 1e30;  ///< courant mode: upper bound
};

/// The LES closure (seed paper Eqs. 2-6): the momentum equation's diffusion becomes
/// 2 div((nu + nu_SGS) S) with nu_SGS from `model`, evaluated each step before the predictor from
/// the nodal velocity gradients of u^n (the filter width from the dual volume).
struct LesSettings {
  /// Null: no closure, the laminar solver exactly as without LES. A "none" model runs the LES
  /// path with nu_SGS = 0 (which gives the laminar result bit for bit).
  std::shared_ptr<const les::SubgridModel> model;
  /// Walls for the wall distance and u_tau of the Van Driest damping; empty = every patch with a
  /// wall condition. Only read when the model needs wall data.
  std::vector<std::string> wall_patches;
  /// The law of the wall-modelled patches (BoundaryCondition::WallModel::spalding).
  les::SpaldingLaw wall_law;
};

struct FlowSettings {
  Real density = 1.0;               ///< [kg/m^3]
  Real kinematic_viscosity = 1e-5;  ///< [m^2/s]
  Real upwind_fraction = 0.05;      ///< first-order upwind share of the convective flux
  /// Convection scheme (seed paper Section 2.3.2): central + upwind_fraction upwind everywhere
  /// (default), or Venkatakrishnan-limited third-order upwind on the edges inside
  /// convection.region and central + upwind_fraction elsewhere (fv/reconstruction.hpp).
  fv::ConvectionSettings convection;
  TimeStepSettings time_step;
  PressureSolverSettings pressure;
  /// Non-orthogonal correctors of the pressure equation: extra solves that add the part
  /// grad p'_f . (A - alpha d) of the face pressure gradient, lagged, so that on non-orthogonal
  /// meshes p' approaches the solution of the consistent Laplacian (a linear p' is then exact).
  /// The mass-flux update uses the same lagged term, so the divergence stays at the solver
  /// tolerance whatever the count. 0 = compact operator only.
  int nonorthogonal_correctors = 0;
  /// Share of the last step's flux discrepancy mdot^n - rho u^n_ij . A carried into the predicted
  /// mass flux (step 3), per edge w = skew_flux_memory sin(theta), theta the angle between the dual
  /// face's area vector and the edge (0 on orthogonal meshes, so they are unaffected). Why: without
  /// it the predicted fluxes are re-interpolated from the nodal velocity, whose last correction
  /// used the nodal (least-squares) gradient of p' while the fluxes used the compact face
  /// gradient; the divergence of that difference becomes next step's pressure source. Where the
  /// two gradients disagree strongly (stretched tetrahedra whose faces are nearly parallel to
  /// their edges, sin(theta) > 0.95 on a third of the truck mesh's edges, and worst at free-slip
  /// walls with one-sided gradients) the cycle amplifies (x1.1-1.3 per step, faster for smaller
  /// steps since it does not depend on dt): docs/validation.md. Carrying a share w < 1 of the
  /// discrepancy damps it (as OpenFOAM's ddtCorr does with the whole face flux); w < 1 keeps the
  /// carried part bounded (a geometric series), so steady states stay steady. In [0, 1]; 0: the
  /// scheme without memory.
  Real skew_flux_memory = 1;
  /// How to fix the pressure level when no patch is an outlet.
  NeumannHandling neumann = NeumannHandling::null_space;
  /// Condition per patch name; every patch of the mesh must have one.
  std::map<std::string, BoundaryCondition> boundary;
  /// Subgrid model and wall law; the default is no LES (laminar).
  LesSettings les;
  /// The non-inertial frame (motion/frame.hpp): null = the inertial frame. With a frame, the
  /// momentum equation carries -a(t) (applied as the step's velocity change V(t^{n+1}) - V(t^n)),
  /// velocity inlets and earth-fixed walls are shifted by -V(t), and walls at rest in the frame
  /// keep their velocity (plus the mesh velocity on a moving mesh).
  std::shared_ptr<const motion::FrameMotion> frame;
  /// Divergence guard: advance() throws DivergenceError after a step that leaves a velocity or
  /// pressure NaN or infinite, or a speed above max_speed_ratio times the flow's velocity scale,
  /// which is the largest speed imposed on a boundary node (inlets, moving walls, the frame's
  /// shift) in any step so far, or, where none is imposed (a periodic box), the largest speed of the
  /// first state advanced. A stable incompressible flow stays
  /// within a few times that scale (a truck's wake, a cavity's vortex); 100 leaves room for any of
  /// them and still stops a blow-up some steps before it reaches NaN. 0: only NaN / Inf stop it.
  Real max_speed_ratio = 100;
};

/// Thrown by IncompressibleFlow::advance() when a step leaves a diverged solution (see
/// FlowSettings::max_speed_ratio). The message names the step, the time, the field and the
/// coordinates of the node, and is the same on every rank (each throws it).
class DivergenceError : public Error {
 public:
  using Error::Error;
};

/// Everything that evolves in time (what a checkpoint has to save).
struct FlowState {
  fv::VectorField velocity;            ///< per node [m/s]
  fv::ScalarField pressure;            ///< per node [Pa]
  fv::ScalarField mass_flux;           ///< per edge, from edge_i to edge_j [kg/s]
  fv::ScalarField boundary_mass_flux;  ///< per boundary entry, outward [kg/s]
  fv::VectorField previous_rhs;        ///< H^{n-1} of the Adams–Bashforth step
  bool has_previous_rhs = false;
  /// p' of the last step's projection, the next solve's initial guess (so that a restart repeats the
  /// uninterrupted run's arithmetic in tolerance mode too).
  fv::ScalarField pressure_correction;
  /// Moving mesh: the node positions at `time` (host; empty on a fixed mesh).
  std::vector<Vec3> mesh_positions;
  Real time = 0;
  Real previous_dt = 0;
  long step = 0;
};

/// Wall seconds of the phases of one advance() call. The phases are consecutive laps of one clock
/// (a halo exchange inside a phase is charged to `halo`, not to the phase), so they add up to
/// `total` up to the statements before the first and after the last lap (one clock read per lap,
/// about 20 per step).
struct StepTimes {
  /// LES closure (velocity gradients, nu_SGS) and wall model (u_tau, wall shear); without a closure
  /// nothing (the gradients then count as momentum).
  Real closure = 0;
  /// Time step choice (Courant and diffusion numbers) and the explicit momentum operators: velocity
  /// gradients, diffusion, convection (its limiter's own ghost refresh included: it is inside
  /// fv::VelocityConvection), the Adams–Bashforth right-hand side and the wall shear force.
  Real momentum = 0;
  /// Moving mesh: node positions, the dual geometry with its swept volumes, the fv geometry, and
  /// what depends on the geometry (boundary normals, diffusion rates, pressure matrix and
  /// preconditioner, wall-model stencils). Zero on a fixed mesh.
  Real mesh_motion = 0;
  /// Old pressure gradient, predictor, velocity boundary conditions and predicted mass fluxes.
  Real predictor = 0;
  /// Pressure right-hand side per solve: divergence of the predicted fluxes, the non-orthogonal
  /// correctors' lagged face term and its divergence, and the PETSc vector (fixed-node lift).
  Real pressure_rhs = 0;
  /// KSPSolve (all correctors) with the true-residual check and the copy of the solution back.
  Real pressure_solve = 0;
  /// Mass-flux, pressure and velocity corrections, outlet balance and the step's diagnostics.
  Real correction = 0;
  /// Every ghost refresh (fv::FieldHalo::update) made by advance() and the pressure solver, summed
  /// (zero work, a few nanoseconds, on one rank).
  Real halo = 0;
  Real total = 0;  ///< the whole advance() call, read from its own clock
  /// Sum of the phases (total minus the unattributed clock reads).
  Real sum() const {
    return closure + mesh_motion + momentum + predictor + pressure_rhs + pressure_solve + correction + halo;
  }
  /// Adds the phases to `timers` as "flow.closure", "flow.momentum", ... and "flow.total"
  /// (for the per-phase split of apps and benchmarks over many steps).
  void accumulate(PhaseTimers& timers) const;
};

struct StepReport {
  long step = 0;
  Real time = 0;  ///< after the step
  Real dt = 0;
  Real courant = 0;  ///< largest nodal Courant number dt sum_j |mdot_ij| / (2 rho V_i), start of step
  PressureSolveReport pressure;
  /// Largest |div(mdot)_i| / (rho V_i) after the correction [1/s].
  Real max_divergence = 0;
  /// Net mass flow out of the domain after the step [kg/s] (zero for a closed balance).
  Real net_outflow = 0;
  /// Sum of the inflow magnitudes [kg/s], the scale of net_outflow.
  Real inflow = 0;
  /// Where the step's wall time went.
  StepTimes times;
};

class IncompressibleFlow {
 public:
  /// `geometry` must outlive the solver. Throws vehaero::Error naming the patch if a patch has no
  /// condition or a condition names a patch the mesh lacks.
  /// `layout`: null on one rank; on a partitioned mesh the layout of its DistributedMesh (see
  /// make_parallel_layout), which must outlive the solver. Collective over its communicator.
  IncompressibleFlow(const fv::Geometry& geometry, FlowSettings settings,
                     const ParallelLayout* layout = nullptr);
  ~IncompressibleFlow();
  IncompressibleFlow(const IncompressibleFlow&) = delete;
  IncompressibleFlow& operator=(const IncompressibleFlow&) = delete;

  /// A state at time t0 with velocity u0(x) (boundary conditions applied), pressure at the outlet
  /// level and mass fluxes interpolated from u0 (made divergence-free by the first step).
  FlowState make_state(const std::function<Vec3(const Vec3&)>& u0, Real t0 = 0) const;

  /// Advances `state` by one time step: of length `dt` when given (> 0; a coupled run's common
  /// step, see max_time_step in coupler/models.hpp), else the one next_dt() chooses. Throws
  /// DivergenceError (collectively) when the step leaves a diverged solution; `state` is then
  /// that of the failed step, so an output of it (a checkpoint) must not follow.
  StepReport advance(FlowState& state, Real dt = 0);

  /// The time step the next advance() would take.
  Real next_dt(const FlowState& state) const;
  /// Largest nodal Courant number of `state` for the time step `dt`.
  Real courant_number(const FlowState& state, Real dt) const;

  /// The nodes moved: use the new geometry (same topology) and re-assemble the pressure matrix.
  /// With LES wall data, call set_wall_geometry() again too.
  void update_geometry(const fv::Geometry& geometry);
  /// ALE: from now on the mesh moves as `law` says, through `mesh` (whose geometry must be the one
  /// this solver was made with). Each advance() moves the nodes to law(t^{n+1}) after choosing the
  /// step; a state whose mesh_positions differ from the mesh's (a restart) first puts the mesh there.
  /// The mesh is put at law(t0) now; make_state() after this call records those positions.
  void set_mesh_motion(motion::MovingMesh& mesh, std::shared_ptr<const motion::MeshMotion> law, Real t0 = 0);
  /// Puts the moving mesh at `state`'s positions now (a restored state), rather than at the next
  /// advance(), so that next_dt() and outputs see its geometry. A no-op on a fixed mesh.
  void restore_mesh(const FlowState& state);

  /// Wall seconds of the last geometry set-up (constructor, update_geometry(), or a step's or a
  /// restore's mesh move): boundary classification, diffusion rates, convection region, pressure
  /// matrix and preconditioner.
  Real assembly_seconds() const;
  /// The pressure solver as PETSc runs it ("CG + hypre boomeramg", ...) and how often its
  /// preconditioner was built.
  std::string pressure_solver_description() const;
  PreconditionerUse pressure_preconditioner_use() const;
  /// Mean off-diagonal entries per row of the pressure matrix (what `automatic` chooses by).
  Real pressure_couplings_per_row() const;

  /// Wall data for the LES closure from the mesh the geometry was made of (same node numbering;
  /// a folded periodic mesh: the overload below): the wall distance of every node to the LES wall patches
  /// (les::WallUnits) and the first off-wall node of each wall node (les::WallModelStencil) of the
  /// wall-modelled patches and the resolved LES walls. Required before advance() when the model
  /// needs wall data and a wall patch exists, or a patch is wall-modelled; without walls the
  /// damping is off (infinite wall distance). Collective for a DistributedMesh.
  void set_wall_geometry(const mesh::Mesh& mesh, const mesh::DualGeometry& dual);
  void set_wall_geometry(const mesh::DistributedMesh& dmesh);
  /// The same for a periodic mesh folded by mesh::fold_periodic (one rank): the wall distance on
  /// the unfolded mesh, each folded node taking that of its class member nearest to a wall.
  void set_wall_geometry(const mesh::Mesh& unfolded_mesh, const mesh::FoldedDualGeometry& folded);

  /// nu_SGS per node from the last closure evaluation (zero without a model) [m^2/s], for output.
  const fv::ScalarField& subgrid_viscosity() const;
  /// u_tau per node (of the nearest LES wall face; 0 without wall data) from the last evaluation.
  const std::vector<Real>& friction_velocity() const;
  /// The wall model's traction of the fluid on the wall, rho u_tau^2 along the slip velocity [Pa],
  /// at this rank's nodes of the wall-modelled patches (`nodes` ascending), from the last wall-model
  /// evaluation: the stress the last step's momentum balance used (it is evaluated from the
  /// velocity at the start of that step). Both vectors are empty without wall-modelled patches or
  /// before the first step. For surface loads (aero::FlowLoadIntegrator).
  void modelled_wall_traction(std::vector<Index>& nodes, std::vector<Vec3>& traction) const;

  const FlowSettings& settings() const;
  const fv::Geometry& geometry() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vehaero::flow
