#pragma once
// The pressure correction of the SMAC step (steps 4 and 5 of incompressible_flow.hpp), with its
// non-orthogonal correctors: it owns the Poisson solver, solves
//   K p' = -div(mdot*) / dt + div(c),   c_ij = grad p'_ij . (A_ij - alpha_ij d_ij)
// (c from the previous corrector, none on the first solve) and corrects the face mass fluxes with
// the same operator, mdot_ij -= dt [alpha_ij (p'_j - p'_i) + c_ij], so that the divergence of the
// corrected fluxes is the solver's residual whatever the number of correctors.
#include <memory>
#include <vector>

#include "phase_clock.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/flow/pressure_poisson.hpp"

namespace vehaero::flow::detail {

class PressureProjection {
 public:
  PressureProjection(const fv::Geometry& geo, std::vector<Index> fixed_nodes, const FlowSettings& settings,
                     const ParallelLayout* layout);
  /// The nodes moved (same topology): re-assemble the matrix and refresh the preconditioner.
  void assemble(const fv::Geometry& geo);
  Real assembly_seconds() const { return poisson_->assembly_seconds(); }
  const PressurePoisson& poisson() const { return *poisson_; }

  /// Projects the predicted fluxes (mdot, mb) of a step of length dt onto divergence-free ones and
  /// returns p' in `pc` (with current ghosts), whose values on input are the initial guess.
  /// Charges its work to the pressure_rhs, pressure_solve and correction phases of `times` (halo
  /// refreshes through `halo`).
  PressureSolveReport project(const fv::Geometry& geo, const fv::ScalarField& mdot, const fv::ScalarField& mb,
                              Real dt, const fv::ScalarField& pc, PhaseClock& clock, StepTimes& times,
                              const TimedHalo& halo);

 private:
  int correctors_;
  std::unique_ptr<PressurePoisson> poisson_;
  fv::ScalarField div_, rhs_, cdiv_, face_term_, zero_boundary_;
  fv::VectorField grad_;
};

}  // namespace vehaero::flow::detail
