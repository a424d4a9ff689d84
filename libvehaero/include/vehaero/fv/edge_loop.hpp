#pragma once
// The one edge-loop driver of the finite-volume kernels (after Nalu-Wind): physics code hands a
// lambda that computes the flux of one edge (or one boundary entry); the driver owns the parallel
// policy and the scatter of that flux onto the two end nodes.
//
// Scatter by atomics rather than by edge colouring: atomics keep the edges in their sorted,
// cache-friendly order (colouring scatters each colour over the whole node array), need no
// colouring pass that would have to be redone whenever the mesh is re-partitioned or adapted,
// and on GPUs atomic adds to doubles are fast. On a single-threaded execution space
// (Kokkos::Serial) there is no race, so the driver uses plain adds there: a compare-and-swap
// loop per double would otherwise cost more than the flux itself.
#include <Kokkos_Core.hpp>
#include <type_traits>

#include "vehaero/fv/geometry.hpp"

namespace vehaero::fv {

/// How an edge flux F lands on the end nodes: antisymmetric (+F on i, -F on j; every
/// conservative flux) or symmetric (+F on both; sums such as the least-squares right-hand side).
enum class EdgeScatter { antisymmetric, symmetric };

namespace detail {

template <class Space>
struct RunsSingleThreaded : std::false_type {};
#ifdef KOKKOS_ENABLE_SERIAL
template <>
struct RunsSingleThreaded<Kokkos::Serial> : std::true_type {};
#endif

template <class View>
KOKKOS_FORCEINLINE_FUNCTION Real& at(const View& v, Index n, int c) {
  if constexpr (View::rank == 1) {
    (void)c;
    return v(n);
  } else if constexpr (View::rank == 2) {
    return v(n, c);
  } else {
    return v(n, c / 3, c % 3);  // a TensorField: component c = 3 * row + column
  }
}

template <class View>
KOKKOS_FORCEINLINE_FUNCTION void scatter_add(const View& v, Index n, int c, Real x) {
  if constexpr (RunsSingleThreaded<ExecSpace>::value) {
    at(v, n, c) += x;
  } else {
    Kokkos::atomic_add(&at(v, n, c), x);
  }
}

}  // namespace detail

/// Runs `flux(e, i, j, F)` for every edge; the lambda fills `Real F[N]` (the flux from i to j)
/// and the driver adds it to `out(i, :)` and, with the sign of `S`, to `out(j, :)`. `out` is a
/// rank-1 view (N == 1), a rank-2 view with N columns or a TensorField (N == 9, row-major
/// components); it is added to, not cleared.
template <int N, EdgeScatter S = EdgeScatter::antisymmetric, class Out, class Flux>
void scatter_edges(const char* label, const Geometry& g, const Out& out, const Flux& flux) {
  const IndexArray ei = g.edge_i, ej = g.edge_j;
  Kokkos::parallel_for(
      label, Kokkos::RangePolicy<ExecSpace>(0, g.num_edges), KOKKOS_LAMBDA(const Index e) {
        const Index i = ei(e), j = ej(e);
        Real f[N];
        flux(e, i, j, f);
        for (int c = 0; c < N; ++c) {
          detail::scatter_add(out, i, c, f[c]);
          detail::scatter_add(out, j, c, S == EdgeScatter::antisymmetric ? -f[c] : f[c]);
        }
      });
}

/// Runs `flux(b, n, F)` for the boundary entries [begin, end) (one patch, or all of them) and
/// adds `F` to `out(n, :)`. Atomic too: a node on an edge of the box belongs to several patches.
template <int N, class Out, class Flux>
void scatter_boundary(const char* label, const Geometry& g, Index begin, Index end, const Out& out,
                      const Flux& flux) {
  const IndexArray bn = g.boundary_node;
  Kokkos::parallel_for(
      label, Kokkos::RangePolicy<ExecSpace>(begin, end), KOKKOS_LAMBDA(const Index b) {
        const Index n = bn(b);
        Real f[N];
        flux(b, n, f);
        for (int c = 0; c < N; ++c) detail::scatter_add(out, n, c, f[c]);
      });
}

/// Runs `body(n)` for every node (no scatter: each node writes only its own values).
template <class Body>
void for_each_node(const char* label, const Geometry& g, const Body& body) {
  Kokkos::parallel_for(label, Kokkos::RangePolicy<ExecSpace>(0, g.num_nodes), body);
}

/// Runs `body(b, n)` for the boundary entries [begin, end), n the node of entry b.
template <class Body>
void for_each_boundary(const char* label, const Geometry& g, Index begin, Index end, const Body& body) {
  const IndexArray bn = g.boundary_node;
  Kokkos::parallel_for(
      label, Kokkos::RangePolicy<ExecSpace>(begin, end), KOKKOS_LAMBDA(const Index b) { body(b, bn(b)); });
}

/// Runs `body(e, i, j)` for every edge, with no scatter (edge-owned outputs such as mass fluxes).
template <class Body>
void for_each_edge(const char* label, const Geometry& g, const Body& body) {
  const IndexArray ei = g.edge_i, ej = g.edge_j;
  Kokkos::parallel_for(
      label, Kokkos::RangePolicy<ExecSpace>(0, g.num_edges),
      KOKKOS_LAMBDA(const Index e) { body(e, ei(e), ej(e)); });
}

}  // namespace vehaero::fv
