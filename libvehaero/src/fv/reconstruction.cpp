#include "vehaero/fv/reconstruction.hpp"

#include <cmath>

#include "field_access.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/fv/edge_loop.hpp"

namespace vehaero::fv {
namespace {

using detail::comp;

template <class View>
KOKKOS_FORCEINLINE_FUNCTION Real& comp_ref(const View& v, Index n, int c) {
  if constexpr (View::rank == 1) {
    (void)c;
    return v(n);
  } else {
    return v(n, c);
  }
}

using NodeFlags = Kokkos::View<int*, MemSpace>;

template <class View>
constexpr int components() {
  return View::rank == 1 ? 1 : 3;
}

// Gradient component d of field component c: a VectorField for a scalar, a TensorField otherwise.
template <class Grad>
KOKKOS_FORCEINLINE_FUNCTION Real grad_at(const Grad& g, Index n, int c, int d) {
  if constexpr (Grad::rank == 2) {
    (void)c;
    return g(n, d);
  } else {
    return g(n, c, d);
  }
}

// Min/max updates of one node's entry; plain on a single-threaded space (see edge_loop.hpp),
// written as selects (minsd/maxsd) since the comparisons are data-dependent and a branch on them
// mispredicts about every other time.
KOKKOS_FORCEINLINE_FUNCTION void update_min(Real& dest, Real v) {
  if constexpr (detail::RunsSingleThreaded<ExecSpace>::value) {
    dest = v < dest ? v : dest;
  } else {
    Kokkos::atomic_fetch_min(&dest, v);
  }
}
KOKKOS_FORCEINLINE_FUNCTION void update_max(Real& dest, Real v) {
  if constexpr (detail::RunsSingleThreaded<ExecSpace>::value) {
    dest = v > dest ? v : dest;
  } else {
    Kokkos::atomic_fetch_max(&dest, v);
  }
}

// Unlimited kappa increment from node a towards the midpoint of its edge to b, d = x_b - x_a.
template <class In, class Grad>
KOKKOS_FORCEINLINE_FUNCTION Real increment(const In& phi, const Grad& grad, Index a, Index b, int c, Real dx,
                                           Real dy, Real dz, Real kappa) {
  const Real gd = grad_at(grad, a, c, 0) * dx + grad_at(grad, a, c, 1) * dy + grad_at(grad, a, c, 2) * dz;
  return 0.5 * ((1 - kappa) * gd + kappa * (comp(phi, b, c) - comp(phi, a, c)));
}

// Venkatakrishnan's smooth limiter function for the increment d2 against the bound d1
// (d1 >= 0 when d2 > 0, d1 <= 0 when d2 < 0), clipped at 1. The published form
// [(d1^2 + eps^2) d2 + 2 d2^2 d1] / [d1^2 + 2 d2^2 + d1 d2 + eps^2] / d2 with d2 cancelled: one
// division, and d2 = 0 gives 1 without a branch (the denominator is >= eps^2 > 0).
KOKKOS_FORCEINLINE_FUNCTION Real venkat(Real d1, Real d2, Real eps2) {
  const Real d1sq = d1 * d1 + eps2;
  const Real psi = (d1sq + 2 * d1 * d2) / (d1sq + d2 * (2 * d2 + d1));
  return psi < 1 ? psi : 1;
}

// `active`: if not empty, only nodes with active(n) != 0 need psi (the upwind ends of the region's
// edges); edges with neither end active are skipped, and psi stays 1 at inactive nodes.
template <class In, class Grad, class Psi>
void limiter_impl(const Geometry& g, const In& phi, const Grad& grad, Real K, Real kappa, const Psi& psi,
                  const NodeFlags& active = NodeFlags()) {
  const bool masked = active.extent(0) > 0;
  constexpr int nc = components<In>();
  require(K > 0, "venkatakrishnan_limiter: K must be positive (got {})", K);
  const Index nn = g.num_nodes;
  // Filled by the first kernel: no zero-initialisation pass.
  using Bounds = Kokkos::View<Real* [nc], Kokkos::LayoutLeft, MemSpace>;
  const Bounds lo(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string("limiter_min")), nn);
  const Bounds hi(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string("limiter_max")), nn);
  for_each_node(
      "fv::limiter_init", g, KOKKOS_LAMBDA(Index n) {
        for (int c = 0; c < nc; ++c) {
          lo(n, c) = hi(n, c) = comp(phi, n, c);
          comp_ref(psi, n, c) = 1;
        }
      });
  for_each_edge(
      "fv::limiter_bounds", g, KOKKOS_LAMBDA(Index, Index i, Index j) {
        if (masked && !active(i) && !active(j)) return;
        for (int c = 0; c < nc; ++c) {
          const Real pi = comp(phi, i, c), pj = comp(phi, j, c);
          update_min(lo(i, c), pj);
          update_max(hi(i, c), pj);
          update_min(lo(j, c), pi);
          update_max(hi(j, c), pi);
        }
      });
  const VectorField delta = g.edge_delta;
  const ScalarField vol = g.volume;
  for_each_edge(
      "fv::limiter_edges", g, KOKKOS_LAMBDA(Index e, Index i, Index j) {
        if (masked && !active(i) && !active(j)) return;
        const Real dx = delta(e, 0), dy = delta(e, 1), dz = delta(e, 2);
        // eps^2 = (K dx)^3 with dx = V^(1/3), i.e. K^3 V.
        const Real eps2_i = K * K * K * vol(i), eps2_j = K * K * K * vol(j);
        for (int c = 0; c < nc; ++c) {
          const Real pi = comp(phi, i, c), pj = comp(phi, j, c);
          const Real d2i = increment(phi, grad, i, j, c, dx, dy, dz, kappa);
          const Real d2j = increment(phi, grad, j, i, c, -dx, -dy, -dz, kappa);
          update_min(comp_ref(psi, i, c), venkat(d2i > 0 ? hi(i, c) - pi : lo(i, c) - pi, d2i, eps2_i));
          update_min(comp_ref(psi, j, c), venkat(d2j > 0 ? hi(j, c) - pj : lo(j, c) - pj, d2j, eps2_j));
        }
      });
}

/// `Limited`: some edges carry a region weight (otherwise the weight array is not read and every
/// edge gets fv::convection's central + upwind flux, detail::central_upwind_flux).
template <bool Limited, class In, class Grad, class Psi, class Out>
void convection_kernel(const Geometry& g, const ScalarField& edge_flux, const ScalarField& boundary_flux,
                       const In& phi, const Grad& grad, const Psi& psi, const ScalarField& weight, Real beta,
                       Real kappa, const Out& out) {
  constexpr int nc = components<In>();
  const VectorField delta = g.edge_delta;
  scatter_edges<nc, EdgeScatter::antisymmetric, EdgeOutput::overwrite>(
      "fv::convection_limited_edges", g, out, KOKKOS_LAMBDA(Index e, Index i, Index j, Real * f) {
        const Real m = edge_flux(e);
        detail::central_upwind_flux<nc>(phi, i, j, m, beta, f);
        if constexpr (Limited) {
          const Real w = weight(e);
          if (w == 0) return;
          const bool from_i = m >= 0;
          const Index up = from_i ? i : j, other = from_i ? j : i;
          const Real s = from_i ? 1 : -1;  // d = x_other - x_up
          const Real dx = s * delta(e, 0), dy = s * delta(e, 1), dz = s * delta(e, 2);
          for (int c = 0; c < nc; ++c) {
            const Real limited =
                comp(phi, up, c) + comp(psi, up, c) * increment(phi, grad, up, other, c, dx, dy, dz, kappa);
            f[c] = w * m * limited + (1 - w) * f[c];
          }
        }
      });
  scatter_boundary<nc>(
      "fv::convection_limited_boundary", g, 0, g.num_boundary, out,
      KOKKOS_LAMBDA(Index b, Index n, Real * f) {
        for (int c = 0; c < nc; ++c) f[c] = boundary_flux(b) * comp(phi, n, c);
      });
}

template <class In, class Grad, class Psi, class Out>
void convection_impl(const Geometry& g, const ScalarField& edge_flux, const ScalarField& boundary_flux,
                     const In& phi, const Grad& grad, const Psi& psi, const ScalarField& weight, Real beta,
                     Real kappa, const Out& out, bool limited = true) {
  require(beta >= 0 && beta <= 1, "convection_limited: the upwind fraction {} is outside [0, 1]", beta);
  if (limited)
    convection_kernel<true>(g, edge_flux, boundary_flux, phi, grad, psi, weight, beta, kappa, out);
  else
    convection_kernel<false>(g, edge_flux, boundary_flux, phi, grad, psi, weight, beta, kappa, out);
}

}  // namespace

bool AxisBox::is_everywhere() const {
  return std::isinf(min[0]) && std::isinf(min[1]) && std::isinf(min[2]) && std::isinf(max[0]) &&
         std::isinf(max[1]) && std::isinf(max[2]) && (min.array() < 0).all() && (max.array() > 0).all();
}

bool AxisBox::contains(const Vec3& x) const {
  return (x.array() >= min.array()).all() && (x.array() <= max.array()).all();
}

Index mark_edges_in_region(const Geometry& g, const AxisBox& region, const ScalarField& weight) {
  require(static_cast<Index>(weight.extent(0)) == g.num_edges,
          "mark_edges_in_region: the weight array has {} entries for {} edges", weight.extent(0),
          g.num_edges);
  const Real x0 = region.min[0], y0 = region.min[1], z0 = region.min[2];
  const Real x1 = region.max[0], y1 = region.max[1], z1 = region.max[2];
  const VectorField coords = g.coords, delta = g.edge_delta;
  const IndexArray ei = g.edge_i;
  Index count = 0;
  Kokkos::parallel_reduce(
      "fv::mark_edges_in_region", Kokkos::RangePolicy<ExecSpace>(0, g.num_edges),
      KOKKOS_LAMBDA(Index e, Index & acc) {
        const Index i = ei(e);
        // The midpoint from x_i and the edge vector: right across a periodic boundary too.
        const Real mx = coords(i, 0) + 0.5 * delta(e, 0), my = coords(i, 1) + 0.5 * delta(e, 1),
                   mz = coords(i, 2) + 0.5 * delta(e, 2);
        const bool in = mx >= x0 && mx <= x1 && my >= y0 && my <= y1 && mz >= z0 && mz <= z1;
        weight(e) = in ? 1.0 : 0.0;
        acc += in ? 1 : 0;
      },
      count);
  return count;
}

void venkatakrishnan_limiter(const Geometry& g, const ScalarField& phi, const VectorField& grad, Real K,
                             Real kappa, const ScalarField& psi) {
  limiter_impl(g, phi, grad, K, kappa, psi);
}
void venkatakrishnan_limiter(const Geometry& g, const VectorField& u, const TensorField& grad, Real K,
                             Real kappa, const VectorField& psi) {
  limiter_impl(g, u, grad, K, kappa, psi);
}

void reconstruct_faces(const Geometry& g, const ScalarField& edge_flux, const ScalarField& phi,
                       const VectorField& grad, const ScalarField& psi, Real kappa, const ScalarField& face) {
  const VectorField delta = g.edge_delta;
  for_each_edge(
      "fv::reconstruct_faces", g, KOKKOS_LAMBDA(Index e, Index i, Index j) {
        const bool from_i = edge_flux(e) >= 0;
        const Index up = from_i ? i : j, other = from_i ? j : i;
        const Real s = from_i ? 1 : -1;
        face(e) = phi(up) + psi(up) * increment(phi, grad, up, other, 0, s * delta(e, 0), s * delta(e, 1),
                                                s * delta(e, 2), kappa);
      });
}

void convection_limited(const Geometry& g, const ScalarField& edge_flux, const ScalarField& boundary_flux,
                        const ScalarField& phi, const VectorField& grad, const ScalarField& psi,
                        const ScalarField& region_weight, Real upwind_fraction, Real kappa,
                        const ScalarField& out) {
  convection_impl(g, edge_flux, boundary_flux, phi, grad, psi, region_weight, upwind_fraction, kappa, out);
}
void convection_limited(const Geometry& g, const ScalarField& edge_flux, const ScalarField& boundary_flux,
                        const VectorField& u, const TensorField& grad, const VectorField& psi,
                        const ScalarField& region_weight, Real upwind_fraction, Real kappa,
                        const VectorField& out) {
  convection_impl(g, edge_flux, boundary_flux, u, grad, psi, region_weight, upwind_fraction, kappa, out);
}

VelocityConvection::VelocityConvection(const Geometry& g, const ConvectionSettings& settings,
                                       Real upwind_fraction, const FieldHalo* halo)
    : g_(&g), settings_(settings), upwind_fraction_(upwind_fraction), halo_(halo) {
  require(upwind_fraction >= 0 && upwind_fraction <= 1, Location{"", 0, "upwind_fraction"},
          "the upwind fraction must be in [0, 1] (got {})", upwind_fraction);
  require(settings.limiter_K > 0, Location{"", 0, "limiter_K"}, "limiter_K must be positive (got {})",
          settings.limiter_K);
  require(settings.kappa >= -1 && settings.kappa <= 1, Location{"", 0, "kappa"},
          "kappa must be in [-1, 1] (got {})", settings.kappa);
  require((settings.region.min.array() <= settings.region.max.array()).all(), Location{"", 0, "region"},
          "the convection region's min must not exceed its max in any direction");
  psi_ = make_vector("convection_limiter", g.num_nodes);
  Kokkos::deep_copy(psi_, 1.0);
  weight_ = make_scalar("convection_region_weight", g.num_edges);
  update_geometry(g);
}

void VelocityConvection::update_geometry(const Geometry& g) {
  g_ = &g;
  if (settings_.scheme == ConvectionScheme::upwind3_limited)
    edges_in_region_ = mark_edges_in_region(g, settings_.region, weight_);
  else
    edges_in_region_ = 0;
  // The limiter is needed at the ends of the region's edges only (the paper's region is a small
  // part of the domain). Everywhere: no mask, every node.
  if (edges_in_region_ == 0 || edges_in_region_ == g.num_edges) {
    active_nodes_ = Kokkos::View<int*, MemSpace>();
    return;
  }
  active_nodes_ = Kokkos::View<int*, MemSpace>("convection_active_nodes", g.num_nodes);
  const Kokkos::View<int*, MemSpace> active = active_nodes_;
  const ScalarField w = weight_;
  // Concurrent writes store the same value 1: benign on every execution space.
  for_each_edge(
      "fv::mark_active_nodes", g, KOKKOS_LAMBDA(Index e, Index i, Index j) {
        if (w(e) != 0) active(i) = active(j) = 1;
      });
}

void VelocityConvection::apply(const ScalarField& edge_flux, const ScalarField& boundary_flux,
                               const VectorField& u, const TensorField& grad_u, const VectorField& out) {
  const Geometry& g = *g_;
  if (settings_.scheme == ConvectionScheme::central_upwind || edges_in_region_ == 0) {
    // The limiter's ghost refresh is collective: a rank whose part of the mesh misses the region
    // still joins it (its own limiter stays 1 and is not read), or the ranks that have region edges
    // would wait for it forever.
    if (settings_.scheme == ConvectionScheme::upwind3_limited && settings_.limit && halo_)
      halo_->update(psi_);
    // The same flux as fv::convection (no region weights read), without the reconstruction work.
    convection_impl(g, edge_flux, boundary_flux, u, grad_u, psi_, weight_, upwind_fraction_, settings_.kappa,
                    out, false);
    return;
  }
  if (settings_.limit) {
    limiter_impl(g, u, grad_u, settings_.limiter_K, settings_.kappa, psi_, active_nodes_);
    if (halo_) halo_->update(psi_);
  }
  convection_impl(g, edge_flux, boundary_flux, u, grad_u, psi_, weight_, upwind_fraction_, settings_.kappa,
                  out);
}

}  // namespace vehaero::fv
