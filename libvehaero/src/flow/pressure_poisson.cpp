#include "vehaero/flow/pressure_poisson.hpp"

#include <petscksp.h>

#include <algorithm>
#include <cmath>

#include "vehaero/core/error.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/fv/edge_loop.hpp"

namespace vehaero::flow {
namespace {

void check(PetscErrorCode ierr, const char* what) {
  if (ierr != 0) {
    const char* text = nullptr;
    PetscErrorMessage(ierr, &text, nullptr);
    throw Error(fmt::format("PETSc failed in {}: {}", what, text ? text : "unknown error"));
  }
}

// Sets `-<prefix><key> value` in PETSc's options database unless the user has set it (case file or
// command line): our defaults, the user's choice wins.
void default_option(const std::string& prefix, const char* key, const char* value) {
  const std::string name = "-" + prefix + key;
  PetscBool set = PETSC_FALSE;
  check(PetscOptionsHasName(nullptr, nullptr, name.c_str(), &set), "PetscOptionsHasName");
  if (!set) check(PetscOptionsSetValue(nullptr, name.c_str(), value), "PetscOptionsSetValue");
}

void set_up_preconditioner(PC pc, PressureSolverSettings::Preconditioner which, const std::string& prefix,
                           int ranks) {
  using P = PressureSolverSettings::Preconditioner;
  switch (which) {
    case P::icc:
      if (ranks > 1) {
        // ICC is sequential: one block per rank, ICC(0) inside.
        check(PCSetType(pc, PCBJACOBI), "PCSetType");
        default_option(prefix, "sub_pc_type", "icc");
      } else {
        check(PCSetType(pc, PCICC), "PCSetType");
      }
      break;
    case P::gamg:
      check(PCSetType(pc, PCGAMG), "PCSetType");
      // Dropping couplings below 1 % of the diagonal's scale lets the aggregates follow the
      // stretched cells near walls (PETSc's default keeps them all: 2.6x the iterations on the
      // hexa truck mesh, docs/performance.md).
      default_option(prefix, "pc_gamg_threshold", "0.01");
      // A moving mesh changes the matrix every step, not its graph: keep the prolongators and
      // recompute only the Galerkin coarse operators (docs/performance.md measures both).
      default_option(prefix, "pc_gamg_reuse_interpolation", "true");
      break;
    case P::boomeramg:
      check(PCSetType(pc, PCHYPRE), "PCSetType");
      check(PCHYPRESetType(pc, "boomeramg"), "PCHYPRESetType");
      // hypre's defaults (Falgout coarsening, classical interpolation) build dense coarse levels
      // on these 3-D operators; HMIS + ext+i, interpolation truncated to 4 entries, one level of
      // aggressive coarsening and strong threshold 0.25 were the fastest in the LES step on the
      // tetra, hexa and mixed truck meshes (docs/performance.md, "Pressure solver sweep").
      default_option(prefix, "pc_hypre_boomeramg_coarsen_type", "HMIS");
      default_option(prefix, "pc_hypre_boomeramg_interp_type", "ext+i");
      default_option(prefix, "pc_hypre_boomeramg_P_max", "4");
      default_option(prefix, "pc_hypre_boomeramg_agg_nl", "1");
      default_option(prefix, "pc_hypre_boomeramg_strong_threshold", "0.25");
      break;
    case P::automatic:
      throw Error("pressure solver: unresolved preconditioner");
  }
}

}  // namespace

PressureSolverSettings::Preconditioner resolved_preconditioner(const PressureSolverSettings& settings,
                                                               Real couplings_per_row) {
  using P = PressureSolverSettings::Preconditioner;
  if (settings.preconditioner != P::automatic) return settings.preconditioner;
  if (settings.mode == PressureSolverSettings::Mode::fixed_iterations) return P::icc;
  return couplings_per_row <= kSparseStencilCouplings ? P::boomeramg : P::gamg;
}

const char* name(PressureSolverSettings::Preconditioner preconditioner) {
  using P = PressureSolverSettings::Preconditioner;
  switch (preconditioner) {
    case P::automatic:
      return "automatic";
    case P::icc:
      return "icc";
    case P::gamg:
      return "gamg";
    case P::boomeramg:
      return "boomeramg";
  }
  return "?";
}

ParallelLayout make_parallel_layout(const mesh::DistributedMesh& dm, const mesh::HaloExchange& exchange) {
  ParallelLayout layout;
  layout.comm = dm.comm;
  layout.halo = fv::FieldHalo(&exchange);
  const int size = dm.comm.size();
  std::vector<long long> owned(static_cast<std::size_t>(size), 0);
  long long mine = dm.num_owned;
  MPI_Allgather(&mine, 1, MPI_LONG_LONG, owned.data(), 1, MPI_LONG_LONG, dm.comm.raw());
  std::vector<long long> offset(static_cast<std::size_t>(size) + 1, 0);
  for (int r = 0; r < size; ++r)
    offset[static_cast<std::size_t>(r) + 1] =
        offset[static_cast<std::size_t>(r)] + owned[static_cast<std::size_t>(r)];
  const int rank = dm.comm.rank();
  layout.row.resize(static_cast<std::size_t>(dm.num_nodes()));
  for (Index n = 0; n < dm.num_nodes(); ++n) {
    const auto k = static_cast<std::size_t>(n);
    layout.row[k] = n < dm.num_owned ? offset[static_cast<std::size_t>(rank)] + n
                                     : offset[static_cast<std::size_t>(dm.owner_rank[k])] + dm.owner_index[k];
  }
  return layout;
}

struct PressurePoisson::Impl {
  PressureSolverSettings settings;
  NeumannHandling neumann;
  ParallelLayout serial;  // used when no layout is given
  const ParallelLayout* layout = nullptr;
  Index n = 0;  // local nodes
  Index n_owned = 0;
  std::vector<Index> fixed;    // owned fixed nodes, sorted
  std::vector<char> is_fixed;  // per local node, ghosts included (from their owners)
  // Couplings of owned free rows to fixed nodes: b[lift_node] += lift_coef * x[lift_from].
  std::vector<Index> lift_node, lift_from;
  std::vector<Real> lift_coef;
  fv::ScalarField x_local;  // x with refreshed ghosts, for the lift
  Mat A = nullptr;
  Vec b = nullptr, x = nullptr, r = nullptr;
  KSP ksp = nullptr;
  MatNullSpace null_space = nullptr;
  Real assembly_seconds = 0;  // last fill_matrix(), preconditioner set-up included
  // Re-use of the preconditioner across re-assemblies (moving mesh): see PressureSolverSettings.
  Real couplings_per_row = 0;  // mean off-diagonal entries per matrix row (the stencil's size)
  PressureSolverSettings::Preconditioner preconditioner{};  // resolved
  bool preconditioner_built = false;
  bool rebuild_requested = false;
  int iterations_after_build = -1;  // CG iterations of the first solve after the last build
  int builds = 0, reuses = 0;

  ~Impl() {
    if (null_space) MatNullSpaceDestroy(&null_space);
    if (ksp) KSPDestroy(&ksp);
    if (r) VecDestroy(&r);
    if (x) VecDestroy(&x);
    if (b) VecDestroy(&b);
    if (A) MatDestroy(&A);
  }

  PetscInt row(Index local) const {
    return static_cast<PetscInt>(layout->row[static_cast<std::size_t>(local)]);
  }

  void fill_matrix(const fv::Geometry& g) {
    const WallTimer timer;
    check(MatZeroEntries(A), "MatZeroEntries");
    auto hi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g.edge_i);
    auto hj = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g.edge_j);
    auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g.edge_alpha);
    std::vector<PetscScalar> diag(static_cast<std::size_t>(n_owned), 0.0);
    lift_node.clear();
    lift_from.clear();
    lift_coef.clear();
    // Each rank sets the rows of its owned nodes only; an edge to a ghost is present on both
    // ranks and each sets its own end's row.
    for (Index e = 0; e < g.num_edges; ++e) {
      const Index ends[2] = {hi(e), hj(e)};
      const PetscScalar a = ha(e);
      for (int s = 0; s < 2; ++s) {
        const Index me = ends[s], other = ends[1 - s];
        if (me >= n_owned || is_fixed[static_cast<std::size_t>(me)]) continue;
        diag[static_cast<std::size_t>(me)] += a;
        if (is_fixed[static_cast<std::size_t>(other)]) {
          // A fixed node's coupling goes to the right-hand side, keeping the matrix symmetric.
          lift_node.push_back(me);
          lift_from.push_back(other);
          lift_coef.push_back(a);
        } else {
          check(MatSetValue(A, row(me), row(other), -a, INSERT_VALUES), "MatSetValue");
        }
      }
    }
    for (Index i = 0; i < n_owned; ++i) {
      const PetscScalar d = is_fixed[static_cast<std::size_t>(i)] ? 1.0 : diag[static_cast<std::size_t>(i)];
      check(MatSetValue(A, row(i), row(i), d, INSERT_VALUES), "MatSetValue");
    }
    check(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
    check(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
    check(KSPSetOperators(ksp, A, A), "KSPSetOperators");
    // A moved mesh changes the matrix a little per step: CG with the previous preconditioner still
    // converges (it is symmetric positive definite), so it is kept until CG slows down.
    const bool reuse = preconditioner_built && settings.reuse_preconditioner && !rebuild_requested &&
                       settings.mode == PressureSolverSettings::Mode::relative_tolerance;
    PC pc = nullptr;
    check(KSPGetPC(ksp, &pc), "KSPGetPC");
    check(PCSetReusePreconditioner(pc, reuse ? PETSC_TRUE : PETSC_FALSE), "PCSetReusePreconditioner");
    // Build the preconditioner now, so that its cost is part of the (re-)assembly and not of the
    // next step's solve.
    check(KSPSetUp(ksp), "KSPSetUp");
    if (reuse) {
      ++reuses;
    } else {
      ++builds;
      preconditioner_built = true;
      rebuild_requested = false;
      iterations_after_build = -1;
    }
    assembly_seconds = timer.seconds();
  }
};

PressurePoisson::PressurePoisson(const fv::Geometry& g, std::vector<Index> fixed_nodes,
                                 PressureSolverSettings settings, NeumannHandling neumann,
                                 const ParallelLayout* layout)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  require(settings.mode != PressureSolverSettings::Mode::fixed_iterations || settings.iterations > 0,
          "pressure solver: the fixed iteration count must be positive (got {})", settings.iterations);
  require(settings.mode != PressureSolverSettings::Mode::relative_tolerance ||
              (settings.rtol > 0 && settings.rtol < 1 && settings.max_iterations > 0),
          "pressure solver: need 0 < rtol < 1 and max_iterations > 0 (got {} and {})", settings.rtol,
          settings.max_iterations);
  m.settings = std::move(settings);
  m.neumann = neumann;
  m.n = g.num_nodes;
  m.n_owned = g.num_owned;
  if (layout) {
    require(static_cast<Index>(layout->row.size()) == m.n,
            "PressurePoisson: layout of {} nodes for {} local nodes", layout->row.size(), m.n);
    m.layout = layout;
  } else {
    require(m.n_owned == m.n, "PressurePoisson: a geometry with ghost nodes needs a parallel layout");
    m.serial.row.resize(static_cast<std::size_t>(m.n));
    for (Index i = 0; i < m.n; ++i) m.serial.row[static_cast<std::size_t>(i)] = i;
    m.layout = &m.serial;
  }
  const Communicator comm = m.layout->comm;

  std::sort(fixed_nodes.begin(), fixed_nodes.end());
  fixed_nodes.erase(std::unique(fixed_nodes.begin(), fixed_nodes.end()), fixed_nodes.end());
  for (Index f : fixed_nodes)
    require(f >= 0 && f < m.n_owned, "PressurePoisson: fixed node {} is not an owned node (0..{})", f,
            m.n_owned - 1);
  const long long total_fixed = comm.sum(static_cast<long long>(fixed_nodes.size()));
  if (total_fixed == 0 && neumann == NeumannHandling::reference_node && comm.is_root() && m.n_owned > 0)
    fixed_nodes.push_back(0);
  m.fixed = std::move(fixed_nodes);
  {
    // Fixed flags at ghosts come from their owners.
    auto flags = fv::make_scalar("pressure_fixed", m.n);
    auto h = Kokkos::create_mirror_view(flags);
    for (Index f : m.fixed) h(f) = 1;
    Kokkos::deep_copy(flags, h);
    m.layout->halo.update(flags);
    Kokkos::deep_copy(h, flags);
    m.is_fixed.assign(static_cast<std::size_t>(m.n), 0);
    for (Index i = 0; i < m.n; ++i) m.is_fixed[static_cast<std::size_t>(i)] = h(i) != 0;
  }
  m.x_local = fv::make_scalar("pressure_x", m.n);

  if (!m.settings.petsc_options.empty())
    check(PetscOptionsInsertString(nullptr, m.settings.petsc_options.c_str()), "PetscOptionsInsertString");

  // Preallocation per owned row: the diagonal plus one entry per edge, split by whether the
  // other end is owned (diagonal block) or a ghost (off-diagonal block).
  std::vector<PetscInt> d_nnz(static_cast<std::size_t>(m.n_owned), 1),
      o_nnz(static_cast<std::size_t>(m.n_owned), 0);
  {
    auto hi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g.edge_i);
    auto hj = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g.edge_j);
    for (Index e = 0; e < g.num_edges; ++e) {
      const Index i = hi(e), j = hj(e);
      if (i < m.n_owned) ++(j < m.n_owned ? d_nnz : o_nnz)[static_cast<std::size_t>(i)];
      if (j < m.n_owned) ++(i < m.n_owned ? d_nnz : o_nnz)[static_cast<std::size_t>(j)];
    }
  }
  check(MatCreateAIJ(comm.raw(), m.n_owned, m.n_owned, PETSC_DETERMINE, PETSC_DETERMINE, 0, d_nnz.data(), 0,
                     o_nnz.data(), &m.A),
        "MatCreateAIJ");
  check(MatSetOption(m.A, MAT_SYMMETRIC, PETSC_TRUE), "MatSetOption");
  check(MatSetOption(m.A, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE), "MatSetOption");
  check(MatCreateVecs(m.A, &m.x, &m.b), "MatCreateVecs");
  check(VecDuplicate(m.b, &m.r), "VecDuplicate");

  check(KSPCreate(comm.raw(), &m.ksp), "KSPCreate");
  check(KSPSetOptionsPrefix(m.ksp, m.settings.options_prefix.c_str()), "KSPSetOptionsPrefix");
  check(KSPSetType(m.ksp, KSPCG), "KSPSetType");
  PC pc = nullptr;
  check(KSPGetPC(m.ksp, &pc), "KSPGetPC");
  {
    long long couplings = 0;
    for (Index i = 0; i < m.n_owned; ++i)
      couplings += d_nnz[static_cast<std::size_t>(i)] - 1 + o_nnz[static_cast<std::size_t>(i)];
    const long long rows = comm.sum(static_cast<long long>(m.n_owned));
    m.couplings_per_row = rows > 0 ? static_cast<Real>(comm.sum(couplings)) / static_cast<Real>(rows) : 0;
  }
  m.preconditioner = resolved_preconditioner(m.settings, m.couplings_per_row);
  set_up_preconditioner(pc, m.preconditioner, m.settings.options_prefix, comm.size());
  check(KSPSetInitialGuessNonzero(m.ksp, PETSC_TRUE), "KSPSetInitialGuessNonzero");
  if (m.settings.mode == PressureSolverSettings::Mode::fixed_iterations) {
    // Exactly N iterations: no residual norm is computed and no convergence test is made.
    check(KSPSetNormType(m.ksp, KSP_NORM_NONE), "KSPSetNormType");
    check(KSPSetConvergenceTest(m.ksp, KSPConvergedSkip, nullptr, nullptr), "KSPSetConvergenceTest");
    check(KSPSetTolerances(m.ksp, 0.0, 0.0, PETSC_DEFAULT, m.settings.iterations), "KSPSetTolerances");
  } else {
    check(KSPSetNormType(m.ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
    check(KSPSetTolerances(m.ksp, m.settings.rtol, 0.0, PETSC_DEFAULT, m.settings.max_iterations),
          "KSPSetTolerances");
  }
  check(KSPSetFromOptions(m.ksp), "KSPSetFromOptions");
  if (comm.sum(static_cast<long long>(m.fixed.size())) == 0) {
    check(MatNullSpaceCreate(comm.raw(), PETSC_TRUE, 0, nullptr, &m.null_space), "MatNullSpaceCreate");
    check(MatSetNullSpace(m.A, m.null_space), "MatSetNullSpace");
  }
  m.fill_matrix(g);
}

PressurePoisson::~PressurePoisson() = default;

void PressurePoisson::assemble(const fv::Geometry& g) {
  require(g.num_nodes == impl_->n, "PressurePoisson::assemble: {} nodes, the matrix has {}", g.num_nodes,
          impl_->n);
  impl_->fill_matrix(g);
}

Real PressurePoisson::assembly_seconds() const {
  return impl_->assembly_seconds;
}

std::string PressurePoisson::describe() const {
  KSPType ksp_type = nullptr;
  check(KSPGetType(impl_->ksp, &ksp_type), "KSPGetType");
  PC pc = nullptr;
  check(KSPGetPC(impl_->ksp, &pc), "KSPGetPC");
  PCType pc_type = nullptr;
  check(PCGetType(pc, &pc_type), "PCGetType");
  std::string text = fmt::format("{} + {}", ksp_type ? ksp_type : "?", pc_type ? pc_type : "none");
  if (pc_type && std::string(pc_type) == PCHYPRE) {
    const char* hypre = nullptr;
    check(PCHYPREGetType(pc, &hypre), "PCHYPREGetType");
    if (hypre) text += std::string(" ") + hypre;
  }
  if (pc_type && std::string(pc_type) == PCBJACOBI) {
    const std::string sub = "-" + impl_->settings.options_prefix + "sub_pc_type";
    char value[64] = {};
    PetscBool set = PETSC_FALSE;
    check(PetscOptionsGetString(nullptr, nullptr, sub.c_str(), value, sizeof value, &set),
          "PetscOptionsGetString");
    text += std::string("/") + (set ? value : "ilu");
  }
  return text;
}

PressureSolverSettings::Preconditioner PressurePoisson::preconditioner() const {
  return impl_->preconditioner;
}

Real PressurePoisson::couplings_per_row() const {
  return impl_->couplings_per_row;
}

PreconditionerUse PressurePoisson::preconditioner_use() const {
  return {impl_->builds, impl_->reuses};
}

const PressureSolverSettings& PressurePoisson::settings() const {
  return impl_->settings;
}
const std::vector<Index>& PressurePoisson::fixed_nodes() const {
  return impl_->fixed;
}

PressureSolveReport PressurePoisson::solve(const fv::ScalarField& rhs, const fv::ScalarField& x) {
  auto& m = *impl_;
  require(static_cast<Index>(rhs.extent(0)) == m.n && static_cast<Index>(x.extent(0)) == m.n,
          "PressurePoisson::solve: fields of size {} and {} for {} nodes", rhs.extent(0), x.extent(0), m.n);
  PressureSolveReport report;
  WallTimer lap;  // consecutive laps: the parts sum to the call's duration
  const auto charge = [&lap](Real& part) {
    part += lap.seconds();
    lap.restart();
  };
  // Fixed values at ghosts come from their owners.
  Kokkos::deep_copy(m.x_local, x);
  charge(report.rhs_seconds);
  m.layout->halo.update(m.x_local);
  charge(report.halo_seconds);
  const auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.x_local);
  const auto hr = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), rhs);

  // b_i = rhs_i + sum over fixed neighbours j of alpha_ij x_j; b = x on fixed nodes.
  PetscScalar* pb = nullptr;
  check(VecGetArray(m.b, &pb), "VecGetArray");
  for (Index i = 0; i < m.n_owned; ++i) pb[i] = hr(i);
  for (Index f : m.fixed) pb[f] = hx(f);
  for (std::size_t k = 0; k < m.lift_node.size(); ++k)
    pb[m.lift_node[k]] += m.lift_coef[k] * hx(m.lift_from[k]);
  check(VecRestoreArray(m.b, &pb), "VecRestoreArray");
  PetscScalar* px = nullptr;
  check(VecGetArray(m.x, &px), "VecGetArray");
  for (Index i = 0; i < m.n_owned; ++i) px[i] = hx(i);
  check(VecRestoreArray(m.x, &px), "VecRestoreArray");
  if (m.null_space) check(MatNullSpaceRemove(m.null_space, m.b), "MatNullSpaceRemove");

  charge(report.rhs_seconds);
  check(KSPSolve(m.ksp, m.b, m.x), "KSPSolve");
  charge(report.ksp_seconds);
  PetscInt its = 0;
  check(KSPGetIterationNumber(m.ksp, &its), "KSPGetIterationNumber");
  report.iterations = static_cast<int>(its);
  KSPConvergedReason reason;
  check(KSPGetConvergedReason(m.ksp, &reason), "KSPGetConvergedReason");
  report.converged = reason > 0;
  if (m.iterations_after_build < 0)
    m.iterations_after_build = report.iterations;
  else if (report.iterations > m.settings.rebuild_iteration_ratio * m.iterations_after_build + 2)
    m.rebuild_requested = true;  // taken up by the next assemble()
  // True residual (one extra matrix product; also reported in fixed-iteration mode).
  PetscReal bnorm = 0, rnorm = 0;
  check(MatMult(m.A, m.x, m.r), "MatMult");
  check(VecAYPX(m.r, -1.0, m.b), "VecAYPX");
  check(VecNorm(m.r, NORM_2, &rnorm), "VecNorm");
  check(VecNorm(m.b, NORM_2, &bnorm), "VecNorm");
  report.relative_residual = bnorm > 0 ? rnorm / bnorm : rnorm;
  if (m.settings.mode == PressureSolverSettings::Mode::relative_tolerance)
    require(report.converged || reason == KSP_DIVERGED_ITS,
            "pressure solver (prefix '{}') failed: KSP reason {}", m.settings.options_prefix,
            static_cast<int>(reason));

  auto hout = Kokkos::create_mirror_view(x);
  Kokkos::deep_copy(hout, x);
  const PetscScalar* cx = nullptr;
  check(VecGetArrayRead(m.x, &cx), "VecGetArrayRead");
  for (Index i = 0; i < m.n_owned; ++i) hout(i) = cx[i];
  check(VecRestoreArrayRead(m.x, &cx), "VecRestoreArrayRead");
  Kokkos::deep_copy(x, hout);
  charge(report.post_seconds);
  m.layout->halo.update(x);
  charge(report.halo_seconds);
  return report;
}

}  // namespace vehaero::flow
