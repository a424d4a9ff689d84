#pragma once
// The pressure(-correction) Poisson equation on the median dual, solved through PETSc.
//
// The operator is the compact graph Laplacian of the dual: for every node i
//   (K x)_i = sum_{edges (i, j)} alpha_ij (x_i - x_j),   alpha_ij = |A_ij|^2 / (A_ij . d_ij),
// i.e. K = -(two-point Laplacian), symmetric positive (semi-)definite. It is the operator that the
// projection step applies to edge mass fluxes (mdot_ij -= dt alpha_ij (p'_j - p'_i)), so after a
// solve of K p' = -div(mdot*) / dt the corrected fluxes are divergence-free to the solver's
// residual, with no mismatch between the matrix and the flux update.
//
// Nodes with a prescribed value (outlet, reference node) are eliminated symmetrically: their rows
// become identity rows and their couplings move to the right-hand side. Without any such node
// the system is pure Neumann and either the constant null space is removed (the default) or one
// reference node is pinned.
#include <memory>
#include <string>
#include <vector>

#include "vehaero/core/parallel.hpp"
#include "vehaero/core/types.hpp"
#include "vehaero/fv/geometry.hpp"
#include "vehaero/fv/halo.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"

namespace vehaero::flow {

struct PressureSolverSettings {
  enum class Mode {
    fixed_iterations,    ///< exactly `iterations` CG iterations, no convergence test (the paper's 200)
    relative_tolerance,  ///< until ||b - K x|| <= rtol ||b|| (unpreconditioned residual)
  };
  Mode mode = Mode::relative_tolerance;
  /// The preconditioner of CG. `automatic`: ICC(0) in fixed_iterations mode (the paper's ICCG), else
  /// the fastest measured for the LES step on the matrix's kind of mesh (resolved_preconditioner;
  /// docs/performance.md, "Pressure solver sweep").
  enum class Preconditioner {
    automatic,
    icc,        ///< ICC(0); block Jacobi with ICC(0) per rank on several ranks
    gamg,       ///< PETSc's smoothed-aggregation AMG (GAMG)
    boomeramg,  ///< hypre's BoomerAMG
  };
  Preconditioner preconditioner = Preconditioner::automatic;
  /// relative_tolerance mode, on re-assembly (moving mesh): keep the last preconditioner while CG
  /// needs at most rebuild_iteration_ratio x (+2) the iterations of the first solve after it was
  /// built; the next assembly after a slower solve builds it anew. Without re-use (and always in
  /// fixed_iterations mode) every assembly builds it.
  bool reuse_preconditioner = true;
  Real rebuild_iteration_ratio = 1.5;
  int iterations = 200;        ///< fixed_iterations mode
  Real rtol = 1e-10;           ///< relative_tolerance mode
  int max_iterations = 10000;  ///< relative_tolerance mode
  /// Prefix of this solver's PETSc options (KSPSetFromOptions), e.g. -pressure_pc_type gamg.
  std::string options_prefix = "pressure_";
  /// Extra options inserted into PETSc's database before the solver reads it, written with the
  /// prefix ("-pressure_ksp_type gmres"). Options given on the command line work the same way.
  std::string petsc_options;
};

/// `automatic` in the LES step (relative_tolerance mode) is the preconditioner measured fastest for
/// the matrix's stencil: BoomerAMG for sparse stencils (the hexahedral truck mesh: 5.8 couplings per
/// row; the mixed one 10.9), GAMG for dense ones (the tetrahedral truck mesh: 13.4). The boundary:
inline constexpr Real kSparseStencilCouplings = 12;
/// The preconditioner `automatic` stands for, given the mode and the mean number of off-diagonal
/// entries per matrix row; ICC(0) in fixed_iterations mode (the paper's ICCG).
PressureSolverSettings::Preconditioner resolved_preconditioner(const PressureSolverSettings& settings,
                                                               Real couplings_per_row);
/// "icc", "gamg", "boomeramg" (and "automatic").
const char* name(PressureSolverSettings::Preconditioner preconditioner);

/// What to do with a pure Neumann system (no prescribed node).
enum class NeumannHandling {
  null_space,      ///< remove the constant null space from the right-hand side and the iterates
  reference_node,  ///< pin the lowest-numbered node to the value it holds on input
};

struct PressureSolveReport {
  int iterations = 0;
  Real relative_residual = 0;  ///< ||b - K x|| / ||b|| after the solve (true residual)
  bool converged = false;      ///< tolerance reached (always true in fixed-iteration mode)
  /// Wall seconds of solve(), split (they sum to its duration up to a few clock reads):
  Real rhs_seconds = 0;   ///< building the PETSc right-hand side and initial guess (fixed-node lift)
  Real ksp_seconds = 0;   ///< KSPSolve alone (with the preconditioner set-up if the matrix changed)
  Real post_seconds = 0;  ///< true-residual product and copy of the solution back
  Real halo_seconds = 0;  ///< the two ghost refreshes (fixed values in, solution out)
};

/// How the local nodes of a partitioned mesh map to the rows of the distributed matrix, and how
/// their ghosts are refreshed. Without a layout the solver runs on one rank (PETSC_COMM_SELF).
struct ParallelLayout {
  Communicator comm = Communicator::self();
  std::vector<GlobalIndex> row;  ///< per local node (owned, then ghosts): its global matrix row
  fv::FieldHalo halo;
};

/// The layout of a DistributedMesh: rank r's owned nodes are the rows [offset_r, offset_r +
/// num_owned_r) in their local order. Collective over dm.comm. `exchange` must outlive the layout.
ParallelLayout make_parallel_layout(const mesh::DistributedMesh& dm, const mesh::HaloExchange& exchange);

/// How often the preconditioner was built and how often a re-assembly kept the previous one.
struct PreconditionerUse {
  int builds = 0;
  int reuses = 0;
};

class PressurePoisson {
 public:
  /// Sets up matrix, preconditioner (settings.preconditioner) and CG.
  /// `fixed_nodes`: owned nodes whose value is prescribed (their value in the solution vector on
  /// input of solve() is kept). `layout`: null on one rank, else the partitioned mesh's layout
  /// (it must outlive the solver). Collective over the layout's communicator.
  PressurePoisson(const fv::Geometry& geometry, std::vector<Index> fixed_nodes,
                  PressureSolverSettings settings, NeumannHandling neumann = NeumannHandling::null_space,
                  const ParallelLayout* layout = nullptr);
  ~PressurePoisson();
  PressurePoisson(const PressurePoisson&) = delete;
  PressurePoisson& operator=(const PressurePoisson&) = delete;

  /// Re-assembles the matrix from moved geometry (same edges) and refreshes the preconditioner
  /// (done here, not in the next solve(); GAMG keeps its interpolation and recomputes only the
  /// coarse operators).
  void assemble(const fv::Geometry& geometry);
  /// Wall seconds of the last matrix assembly and preconditioner set-up (constructor or assemble()).
  Real assembly_seconds() const;
  PreconditionerUse preconditioner_use() const;
  /// The preconditioner chosen (automatic resolved) and the mean off-diagonal entries per row.
  PressureSolverSettings::Preconditioner preconditioner() const;
  Real couplings_per_row() const;
  /// "CG + icc", "CG + gamg", "CG + hypre boomeramg", "CG + bjacobi/icc" (what PETSc runs, after
  /// the command line's options).
  std::string describe() const;

  /// Solves K x = rhs on the free nodes, x = input value on fixed nodes. `x` holds the initial
  /// guess on input (owned values are read, ghosts refreshed on output); `rhs` is read at owned
  /// nodes. In null-space mode the constant part of the solution is arbitrary.
  PressureSolveReport solve(const fv::ScalarField& rhs, const fv::ScalarField& x);

  const PressureSolverSettings& settings() const;
  /// Nodes whose value is prescribed (sorted), including the reference node if one is pinned.
  const std::vector<Index>& fixed_nodes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vehaero::flow
