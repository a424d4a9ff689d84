#include "vehaero/fv/operators.hpp"

#include <cmath>

#include "field_access.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/fv/edge_loop.hpp"
#include "vehaero/fv/halo.hpp"

namespace vehaero::fv {
namespace {

using detail::comp;

template <class View>
constexpr int components() {
  return View::rank == 1 ? 1 : 3;
}

template <class In, class Out>
void green_gauss_impl(const Geometry& g, const In& phi, const Out& grad) {
  constexpr int nc = components<In>();
  const VectorField area = g.edge_area, barea = g.boundary_area;
  scatter_edges<3 * nc, EdgeScatter::antisymmetric, EdgeOutput::overwrite>(
      "fv::green_gauss_edges", g, grad, KOKKOS_LAMBDA(Index e, Index i, Index j, Real * f) {
        for (int c = 0; c < nc; ++c) {
          const Real face = 0.5 * (comp(phi, i, c) + comp(phi, j, c));
          for (int d = 0; d < 3; ++d) f[3 * c + d] = face * area(e, d);
        }
      });
  scatter_boundary<3 * nc>(
      "fv::green_gauss_boundary", g, 0, g.num_boundary, grad, KOKKOS_LAMBDA(Index b, Index n, Real * f) {
        for (int c = 0; c < nc; ++c)
          for (int d = 0; d < 3; ++d) f[3 * c + d] = comp(phi, n, c) * barea(b, d);
      });
  const ScalarField vol = g.volume;
  for_each_node(
      "fv::green_gauss_scale", g, KOKKOS_LAMBDA(Index n) {
        const Real inv = 1.0 / vol(n);
        for (int k = 0; k < 3 * nc; ++k) detail::at(grad, n, k) *= inv;
      });
}

template <class In, class Out>
void least_squares_impl(const Geometry& g, const In& phi, const Out& grad) {
  constexpr int nc = components<In>();
  const VectorField delta = g.edge_delta;
  // Right-hand side sum_j w d (phi_j - phi_i); identical seen from i and from j.
  scatter_edges<3 * nc, EdgeScatter::symmetric, EdgeOutput::overwrite>(
      "fv::least_squares_rhs", g, grad, KOKKOS_LAMBDA(Index e, Index i, Index j, Real * f) {
        const Real dx = delta(e, 0), dy = delta(e, 1), dz = delta(e, 2);
        const Real w = 1.0 / (dx * dx + dy * dy + dz * dz);
        for (int c = 0; c < nc; ++c) {
          const Real dphi = w * (comp(phi, j, c) - comp(phi, i, c));
          f[3 * c + 0] = dphi * dx;
          f[3 * c + 1] = dphi * dy;
          f[3 * c + 2] = dphi * dz;
        }
      });
  const SymTensorField inv = g.ls_inverse;
  for_each_node(
      "fv::least_squares_solve", g, KOKKOS_LAMBDA(Index n) {
        const Real xx = inv(n, 0), yy = inv(n, 1), zz = inv(n, 2), xy = inv(n, 3), xz = inv(n, 4),
                   yz = inv(n, 5);
        for (int c = 0; c < nc; ++c) {
          const Real bx = detail::at(grad, n, 3 * c), by = detail::at(grad, n, 3 * c + 1),
                     bz = detail::at(grad, n, 3 * c + 2);
          detail::at(grad, n, 3 * c) = xx * bx + xy * by + xz * bz;
          detail::at(grad, n, 3 * c + 1) = xy * bx + yy * by + yz * bz;
          detail::at(grad, n, 3 * c + 2) = xz * bx + yz * by + zz * bz;
        }
      });
}

/// Symmetrised least-squares gradients of the gradients of the nc components, in one edge pass
/// (the weights and matrices of least_squares_gradient), node-major so that an edge end reads
/// its values from two or three cache lines: after the call
///   hess(n, 6 c + k) = k-th packed entry (xx, yy, zz, xy, xz, yz) of sym(d grad_c / d x),
/// exact where the gradient is linear. Slots 9 c .. 9 c + 8 hold the right-hand sides during
/// the call. Complete at owned nodes when the ghosts' gradients are current; ghosts need a halo.
template <int nc, class Grad>
void symmetric_hessians(const Geometry& g, const Grad& grad, const HessianScratch& hess) {
  const VectorField delta = g.edge_delta;
  // Right-hand sides sum_j w d (grad_j - grad_i)^T, the same seen from both ends (slots 0 .. 9 nc;
  // the others are not read).
  scatter_edges<9 * nc, EdgeScatter::symmetric, EdgeOutput::overwrite>(
      "fv::hessian_rhs", g, hess, KOKKOS_LAMBDA(Index e, Index i, Index j, Real * f) {
        const Real d[3] = {delta(e, 0), delta(e, 1), delta(e, 2)};
        const Real w = 1.0 / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int c = 0; c < nc; ++c)
          for (int a = 0; a < 3; ++a) {
            const Real dg = w * (detail::at(grad, j, 3 * c + a) - detail::at(grad, i, 3 * c + a));
            for (int k = 0; k < 3; ++k) f[9 * c + 3 * a + k] = dg * d[k];
          }
      });
  const SymTensorField inv = g.ls_inverse;
  for_each_node(
      "fv::hessian_solve", g, KOKKOS_LAMBDA(Index n) {
        const Real xx = inv(n, 0), yy = inv(n, 1), zz = inv(n, 2), xy = inv(n, 3), xz = inv(n, 4),
                   yz = inv(n, 5);
        Real r[nc][3][3];
        for (int c = 0; c < nc; ++c)
          for (int a = 0; a < 3; ++a) {
            const Real bx = hess(n, 9 * c + 3 * a), by = hess(n, 9 * c + 3 * a + 1),
                       bz = hess(n, 9 * c + 3 * a + 2);
            r[c][a][0] = xx * bx + xy * by + xz * bz;
            r[c][a][1] = xy * bx + yy * by + yz * bz;
            r[c][a][2] = xz * bx + yz * by + zz * bz;
          }
        for (int c = 0; c < nc; ++c) {
          hess(n, 6 * c + 0) = r[c][0][0];
          hess(n, 6 * c + 1) = r[c][1][1];
          hess(n, 6 * c + 2) = r[c][2][2];
          hess(n, 6 * c + 3) = 0.5 * (r[c][0][1] + r[c][1][0]);
          hess(n, 6 * c + 4) = 0.5 * (r[c][0][2] + r[c][2][0]);
          hess(n, 6 * c + 5) = 0.5 * (r[c][1][2] + r[c][2][1]);
        }
      });
}

/// Copies the owners' Hessians to the ghosts (through a component-major staging field, the
/// layout FieldHalo exchanges).
void update_hessian_halo(const Geometry& g, const FieldHalo& halo, int nc, const HessianScratch& hess) {
  TensorField stage("fv::hessian_halo", g.num_nodes);
  for (int c = 0; c < nc; ++c) {
    for_each_node(
        "fv::hessian_halo_pack", g, KOKKOS_LAMBDA(Index n) {
          for (int k = 0; k < 6; ++k) stage(n, k / 3, k % 3) = hess(n, 6 * c + k);
        });
    halo.update(stage);
    for_each_node(
        "fv::hessian_halo_unpack", g, KOKKOS_LAMBDA(Index n) {
          for (int k = 0; k < 6; ++k) hess(n, 6 * c + k) = stage(n, k / 3, k % 3);
        });
  }
}

/// M : (H_i + H_j) / 2 for the packed symmetric moment M and packed symmetric H of component c.
KOKKOS_INLINE_FUNCTION Real moment_contraction(const SymTensorField& m, Index e, const HessianScratch& h,
                                               int c, Index i, Index j) {
  const int o = 6 * c;
  return 0.5 * (m(e, 0) * (h(i, o) + h(j, o)) + m(e, 1) * (h(i, o + 1) + h(j, o + 1)) +
                m(e, 2) * (h(i, o + 2) + h(j, o + 2))) +
         m(e, 3) * (h(i, o + 3) + h(j, o + 3)) + m(e, 4) * (h(i, o + 4) + h(j, o + 4)) +
         m(e, 5) * (h(i, o + 5) + h(j, o + 5));
}

template <bool Moments, class In, class Grad, class Out>
void laplacian_kernel(const Geometry& g, const ScalarField& gamma, const In& phi, const Grad& grad,
                      const Out& out) {
  constexpr int nc = components<In>();
  const VectorField area = g.edge_area, delta = g.edge_delta;
  const ScalarField alpha = g.edge_alpha;
  const SymTensorField moment = g.edge_moment;
  const HessianScratch hess = g.hessian_scratch;
  // Cleared, then added to edge by edge: faster for this flux than overwriting by rows (edge_loop.hpp).
  Kokkos::deep_copy(out, 0.0);
  scatter_edges<nc>(
      "fv::laplacian", g, out, KOKKOS_LAMBDA(Index e, Index i, Index j, Real * f) {
        const Real gf = 0.5 * (gamma(i) + gamma(j));
        const Real al = alpha(e);
        // Non-orthogonal part of the area vector: k = A - alpha d.
        const Real kx = area(e, 0) - al * delta(e, 0), ky = area(e, 1) - al * delta(e, 1),
                   kz = area(e, 2) - al * delta(e, 2);
        for (int c = 0; c < nc; ++c) {
          const Real gx = 0.5 * (detail::at(grad, i, 3 * c) + detail::at(grad, j, 3 * c));
          const Real gy = 0.5 * (detail::at(grad, i, 3 * c + 1) + detail::at(grad, j, 3 * c + 1));
          const Real gz = 0.5 * (detail::at(grad, i, 3 * c + 2) + detail::at(grad, j, 3 * c + 2));
          Real flux = al * (comp(phi, j, c) - comp(phi, i, c)) + gx * kx + gy * ky + gz * kz;
          if constexpr (Moments) flux += moment_contraction(moment, e, hess, c, i, j);
          f[c] = gf * flux;
        }
      });
}

template <class In, class Grad, class Out>
void laplacian_impl(const Geometry& g, const ScalarField& gamma, const In& phi, const Grad& grad,
                    const Out& out, const FieldHalo* halo) {
  constexpr int nc = components<In>();
  if (!g.has_edge_moments()) {
    laplacian_kernel<false>(g, gamma, phi, grad, out);
    return;
  }
  require(g.num_owned == g.num_nodes || (halo != nullptr && halo->active()),
          "laplacian: the second-order correction on a partitioned mesh ({} of {} nodes owned) needs the "
          "halo to complete the ghosts' Hessians",
          g.num_owned, g.num_nodes);
  if (static_cast<Index>(g.hessian_scratch.extent(0)) != g.num_nodes)
    g.hessian_scratch = HessianScratch("fv::laplacian_hessian", g.num_nodes);
  symmetric_hessians<nc>(g, grad, g.hessian_scratch);
  if (halo && halo->active()) update_hessian_halo(g, *halo, nc, g.hessian_scratch);
  laplacian_kernel<true>(g, gamma, phi, grad, out);
}

template <class In, class Out>
void convection_impl(const Geometry& g, const ScalarField& edge_flux, const ScalarField& boundary_flux,
                     const In& phi, Real beta, const Out& out) {
  constexpr int nc = components<In>();
  require(beta >= 0 && beta <= 1, "convection: the upwind fraction {} is outside [0, 1]", beta);
  scatter_edges<nc, EdgeScatter::antisymmetric, EdgeOutput::overwrite>(
      "fv::convection_edges", g, out, KOKKOS_LAMBDA(Index e, Index i, Index j, Real * f) {
        detail::central_upwind_flux<nc>(phi, i, j, edge_flux(e), beta, f);
      });
  scatter_boundary<nc>(
      "fv::convection_boundary", g, 0, g.num_boundary, out, KOKKOS_LAMBDA(Index b, Index n, Real * f) {
        for (int c = 0; c < nc; ++c) f[c] = boundary_flux(b) * comp(phi, n, c);
      });
}

}  // namespace

void green_gauss_gradient(const Geometry& g, const ScalarField& phi, const VectorField& grad) {
  green_gauss_impl(g, phi, grad);
}
void green_gauss_gradient(const Geometry& g, const VectorField& u, const TensorField& grad) {
  green_gauss_impl(g, u, grad);
}
void least_squares_gradient(const Geometry& g, const ScalarField& phi, const VectorField& grad) {
  least_squares_impl(g, phi, grad);
}
void least_squares_gradient(const Geometry& g, const VectorField& u, const TensorField& grad) {
  least_squares_impl(g, u, grad);
}

void divergence(const Geometry& g, const ScalarField& edge_flux, const ScalarField& boundary_flux,
                const ScalarField& div) {
  scatter_edges<1, EdgeScatter::antisymmetric, EdgeOutput::overwrite>(
      "fv::divergence_edges", g, div,
      KOKKOS_LAMBDA(Index e, Index, Index, Real * f) { f[0] = edge_flux(e); });
  scatter_boundary<1>(
      "fv::divergence_boundary", g, 0, g.num_boundary, div,
      KOKKOS_LAMBDA(Index b, Index, Real * f) { f[0] = boundary_flux(b); });
}

void laplacian(const Geometry& g, const ScalarField& gamma, const ScalarField& phi, const VectorField& grad,
               const ScalarField& out, const FieldHalo* halo) {
  laplacian_impl(g, gamma, phi, grad, out, halo);
}
void laplacian(const Geometry& g, const ScalarField& gamma, const VectorField& u, const TensorField& grad,
               const VectorField& out, const FieldHalo* halo) {
  laplacian_impl(g, gamma, u, grad, out, halo);
}

void add_transpose_diffusion(const Geometry& g, const ScalarField& gamma, Real gamma_reference,
                             const TensorField& grad, const VectorField& out) {
  const VectorField area = g.edge_area;
  scatter_edges<3>(
      "fv::transpose_diffusion", g, out, KOKKOS_LAMBDA(Index e, Index i, Index j, Real * f) {
        const Real gf = 0.5 * (gamma(i) + gamma(j)) - gamma_reference;
        for (int c = 0; c < 3; ++c) {
          Real s = 0;
          for (int d = 0; d < 3; ++d) s += 0.5 * (grad(i, d, c) + grad(j, d, c)) * area(e, d);
          f[c] = gf * s;
        }
      });
}

void convection(const Geometry& g, const ScalarField& edge_flux, const ScalarField& boundary_flux,
                const ScalarField& phi, Real upwind_fraction, const ScalarField& out) {
  convection_impl(g, edge_flux, boundary_flux, phi, upwind_fraction, out);
}
void convection(const Geometry& g, const ScalarField& edge_flux, const ScalarField& boundary_flux,
                const VectorField& u, Real upwind_fraction, const VectorField& out) {
  convection_impl(g, edge_flux, boundary_flux, u, upwind_fraction, out);
}

void edge_flux_of(const Geometry& g, const VectorField& u, Real scale, const ScalarField& edge_flux) {
  const VectorField area = g.edge_area;
  for_each_edge(
      "fv::edge_flux_of", g, KOKKOS_LAMBDA(Index e, Index i, Index j) {
        Real s = 0;
        for (int d = 0; d < 3; ++d) s += 0.5 * (u(i, d) + u(j, d)) * area(e, d);
        edge_flux(e) = scale * s;
      });
}

void boundary_flux_of(const Geometry& g, const VectorField& u, Real scale, const ScalarField& boundary_flux) {
  const VectorField barea = g.boundary_area;
  for_each_boundary(
      "fv::boundary_flux_of", g, 0, g.num_boundary, KOKKOS_LAMBDA(Index b, Index n) {
        boundary_flux(b) = scale * (u(n, 0) * barea(b, 0) + u(n, 1) * barea(b, 1) + u(n, 2) * barea(b, 2));
      });
}

Real sum(const ScalarField& f) {
  Real s = 0;
  Kokkos::parallel_reduce(
      "fv::sum", Kokkos::RangePolicy<ExecSpace>(0, static_cast<Index>(f.extent(0))),
      KOKKOS_LAMBDA(Index n, Real & acc) { acc += f(n); }, s);
  return s;
}

Real max_abs(const ScalarField& f) {
  Real m = 0;
  Kokkos::parallel_reduce(
      "fv::max_abs", Kokkos::RangePolicy<ExecSpace>(0, static_cast<Index>(f.extent(0))),
      KOKKOS_LAMBDA(Index n, Real & acc) {
        const Real a = f(n) < 0 ? -f(n) : f(n);
        if (a > acc) acc = a;
      },
      Kokkos::Max<Real>(m));
  return m;
}

}  // namespace vehaero::fv
