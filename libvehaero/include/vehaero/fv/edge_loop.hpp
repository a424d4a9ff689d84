#pragma once
// The one edge-loop driver of the finite-volume kernels (after Nalu-Wind): physics code hands a
// lambda that computes the flux of one edge (or one boundary entry); the driver owns the parallel
// policy and the scatter of that flux onto the two end nodes.
//
// On a multi-threaded or GPU execution space: every edge in parallel, scattered by atomics rather
// than by edge colouring: atomics keep the edges in their sorted, cache-friendly order (colouring
// scatters each colour over the whole node array), need no colouring pass that would have to be
// redone whenever the mesh is re-partitioned or adapted, and on GPUs atomic adds to doubles are
// fast.
//
// On a single-threaded space (Kokkos::Serial) there is no race and plain adds are used. An
// operator whose result the loop overwrites (EdgeOutput::overwrite) runs node by node (rows of
// Geometry::edge_row), from the last node and its last edge down: the flux into a row's own node
// is summed in registers and stored once, and no clearing pass is needed, because in descending
// order a node's own row comes before every row that adds to it (all of those have a smaller
// first node). Measured on the 1 M-node truck, same process (docs/performance.md, session 5):
// convection 33 -> 24.5 ms against edge by edge (35 ms before the flux change), divergence
// 15 -> 12 ms, least-squares gradient 83-92 -> 79-84 ms. Loops that add to a result
// (EdgeOutput::add) run edge by edge in ascending order: the Laplacian, whose flux reads 13 edge
// arrays, measured 88-91 ms so against 94-101 ms by descending rows, and clears its result first.
#include <Kokkos_Core.hpp>
#include <type_traits>

#include "vehaero/fv/geometry.hpp"

namespace vehaero::fv {

/// How an edge flux F lands on the end nodes: antisymmetric (+F on i, -F on j; every
/// conservative flux) or symmetric (+F on both; sums such as the least-squares right-hand side).
enum class EdgeScatter { antisymmetric, symmetric };

/// Whether an edge loop adds its sums to `out` or replaces what `out` holds with them.
enum class EdgeOutput { add, overwrite };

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

namespace detail {

/// The single-threaded driver of an overwritten result: rows from the last node down, each row's
/// edges from its last one down (see the file comment).
template <int N, EdgeScatter S, class Out, class Flux>
void overwrite_rows_descending(const char* label, const Geometry& g, const Out& out, const Flux& flux) {
  const IndexArray row = g.edge_row, ej = g.edge_j;
  const Index num_nodes = g.num_nodes;
  // One "parallel" iteration that holds the whole ordered loop: the order is the algorithm, and
  // the Kokkos profiling hooks still see the kernel under its label.
  Kokkos::parallel_for(
      label, Kokkos::RangePolicy<ExecSpace>(0, 1), KOKKOS_LAMBDA(const Index) {
        for (Index i = num_nodes - 1; i >= 0; --i) {
          Real sum[N] = {};
          for (Index e = row(i + 1) - 1; e >= row(i); --e) {
            const Index j = ej(e);
            Real f[N];
            flux(e, i, j, f);
            for (int c = 0; c < N; ++c) {
              sum[c] += f[c];
              at(out, j, c) += S == EdgeScatter::antisymmetric ? -f[c] : f[c];
            }
          }
          for (int c = 0; c < N; ++c) at(out, i, c) = sum[c];
        }
      });
}

}  // namespace detail

/// Runs `flux(e, i, j, F)` for every edge; the lambda fills `Real F[N]` (the flux from i to j)
/// and the driver adds it to `out(i, :)` and, with the sign of `S`, to `out(j, :)`. `out` is a
/// rank-1 view (N == 1), a rank-2 view with at least N columns (the first N are written) or a
/// TensorField (N == 9, row-major components). With EdgeOutput::add the sums are added to what
/// `out` holds; with EdgeOutput::overwrite they replace it (at every node; one without edges gets
/// 0). The order in which one node's contributions are summed is the driver's (round-off differs
/// between the two modes and between execution spaces); the lambda must not read `out`.
/// `Mode` is a template argument so that only the loop a kernel uses is compiled with its flux.
template <int N, EdgeScatter S = EdgeScatter::antisymmetric, EdgeOutput Mode = EdgeOutput::add, class Out,
          class Flux>
void scatter_edges(const char* label, const Geometry& g, const Out& out, const Flux& flux) {
  if constexpr (Mode == EdgeOutput::overwrite && detail::RunsSingleThreaded<ExecSpace>::value) {
    detail::overwrite_rows_descending<N, S>(label, g, out, flux);
  } else {
    if constexpr (Mode == EdgeOutput::overwrite) Kokkos::deep_copy(out, 0.0);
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
