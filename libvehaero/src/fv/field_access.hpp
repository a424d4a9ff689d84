#pragma once
// Internal to the fv kernels: one way to read component c of a scalar (rank-1) or vector (rank-2)
// nodal field, so that a kernel template serves both; and the central + upwind face value that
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

/// Face values (1 - beta) (phi_i + phi_j) / 2 + beta phi_upwind of the N components of `phi` on
/// edge (i, j) with mass flux m (upwind = i where m >= 0), the blend written as weights of the two
/// ends, chosen once per edge.
template <int N, class View>
KOKKOS_FORCEINLINE_FUNCTION void central_upwind_faces(const View& phi, Index i, Index j, Real m, Real beta,
                                                      Real* face) {
  const Real central = (1 - beta) * 0.5, wi = m >= 0 ? central + beta : central,
             wj = m >= 0 ? central : central + beta;
  for (int c = 0; c < N; ++c) face[c] = wi * comp(phi, i, c) + wj * comp(phi, j, c);
}

}  // namespace vehaero::fv::detail
