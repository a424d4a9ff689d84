#pragma once
// Internal to the fv kernels: one way to read component c of a scalar (rank-1) or vector (rank-2)
// nodal field, so that a kernel template serves both; and the central + upwind flux that
// fv::convection and the solver's convection (fv::VelocityConvection) share.
#include <Kokkos_Core.hpp>

#include "vehaero/core/types.hpp"

namespace vehaero::fv::detail {

template <class View>
KOKKOS_FORCEINLINE_FUNCTION Real comp(const View& v, Index n, int c) {
  if constexpr (View::rank == 1) {
    (void)c;
    return v(n);
  } else {
    return v(n, c);
  }
}

/// Convective fluxes m phi_f of the N components of `phi` on edge (i, j) with mass flux m, the face
/// value phi_f = (1 - beta) (phi_i + phi_j) / 2 + beta phi_upwind (upwind = i where m >= 0). The
/// blend is written as two weights of the end values with m folded in, chosen once per edge: two
/// multiplications and an addition per component (8 % faster than m (w_i phi_i + w_j phi_j) on the
/// 1 M-node truck).
template <int N, class View>
KOKKOS_FORCEINLINE_FUNCTION void central_upwind_flux(const View& phi, Index i, Index j, Real m, Real beta,
                                                     Real* flux) {
  const Real central = (1 - beta) * 0.5, upwind = central + beta;
  const Real mi = m * (m >= 0 ? upwind : central), mj = m * (m >= 0 ? central : upwind);
  for (int c = 0; c < N; ++c) flux[c] = mi * comp(phi, i, c) + mj * comp(phi, j, c);
}

}  // namespace vehaero::fv::detail
