// Limited third-order upwind convection (fv/reconstruction.hpp): exactness for linear fields,
// the limiter on linear data, the region selection, a convected step that stays bounded with the
// limiter and overshoots without it, and the order of accuracy for a smooth wave.
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <cmath>

#include "../fv/fv_test_meshes.hpp"
#include "error_norms.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/fv/edge_loop.hpp"
#include "vehaero/fv/operators.hpp"
#include "vehaero/fv/reconstruction.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/periodic.hpp"

using namespace vehaero;
using test::host;
using test::make_test_box;
using test::sample;

namespace {

constexpr Real kTwoPi = 2 * 3.14159265358979323846;

Real linear(const Vec3& x) {
  return 1.5 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[2];
}

const char* name_of(mesh::BoxElements e) {
  return e == mesh::BoxElements::hexa ? "hexa" : "tetra";
}

// A slab of n x 3 x 3 cubic cells (side h = 1/n), periodic in all three directions: a 1-D
// problem on a 3-D mesh with no boundary nodes (3 cells across is the least fold_periodic takes).
struct PeriodicSlab {
  mesh::FoldedDualGeometry folded;
  fv::Geometry geom;
};

PeriodicSlab make_periodic_slab(mesh::BoxElements elements, Index n) {
  mesh::BoxSpec spec;
  spec.cells = {n, 3, 3};
  const Real w = 3.0 / static_cast<Real>(n);
  spec.lengths = Vec3(1.0, w, w);
  spec.elements = elements;
  const auto m = mesh::make_box(spec);
  PeriodicSlab s;
  s.folded = mesh::fold_periodic(
      m, mesh::build_dual_geometry(m),
      {{"xmin", "xmax", Vec3(1.0, 0, 0)}, {"ymin", "ymax", Vec3(0, w, 0)}, {"zmin", "zmax", Vec3(0, 0, w)}});
  s.geom = fv::make_geometry(s.folded);
  return s;
}

fv::ScalarField sample_points(const std::vector<Vec3>& points, const std::function<Real(const Vec3&)>& f) {
  auto field = fv::make_scalar("sample", static_cast<Index>(points.size()));
  auto h = Kokkos::create_mirror_view(field);
  for (std::size_t n = 0; n < points.size(); ++n) h(static_cast<Index>(n)) = f(points[n]);
  Kokkos::deep_copy(field, h);
  return field;
}

enum class Scheme { central, upwind3_limited, upwind3_unlimited, central_upwind5 };

// Pure advection d(V phi)/dt = -C(mdot, phi) with a frozen, uniform velocity (1, 0, 0), whose
// edge and boundary fluxes are exactly divergence-free (the dual cells close), integrated with
// the three-stage SSP Runge-Kutta scheme (Shu & Osher 1988) at Courant number 0.4.
struct Advection {
  const fv::Geometry& g;
  Scheme scheme;
  Real limiter_K = 5.0;
  fv::ScalarField mdot, mb, weight, psi, conv;
  fv::VectorField grad;
  Real dt = 0;
  Real min_psi = 1;  // smallest limiter value seen

  Advection(const fv::Geometry& geom, Scheme s) : g(geom), scheme(s) {
    const Index nn = g.num_nodes;
    auto u = fv::make_vector("u", nn);
    Kokkos::deep_copy(Kokkos::subview(u, Kokkos::ALL, 0), 1.0);
    mdot = fv::make_scalar("mdot", g.num_edges);
    mb = fv::make_scalar("mb", g.num_boundary);
    fv::edge_flux_of(g, u, 1.0, mdot);
    fv::boundary_flux_of(g, u, 1.0, mb);
    weight = fv::make_scalar("weight", g.num_edges);
    REQUIRE(fv::mark_edges_in_region(g, fv::AxisBox::everywhere(), weight) == g.num_edges);
    psi = fv::make_scalar("psi", nn);
    conv = fv::make_scalar("conv", nn);
    grad = fv::make_vector("grad", nn);
    // Courant number of node i: dt sum_j |mdot_ij| / (2 V_i); dt for a largest value of 0.4.
    auto rate = fv::make_scalar("rate", nn);
    fv::scatter_edges<1, fv::EdgeScatter::symmetric>(
        "test::rate", g, rate,
        KOKKOS_LAMBDA(Index e, Index, Index, Real * f) { f[0] = 0.5 * (mdot(e) < 0 ? -mdot(e) : mdot(e)); });
    const auto hr = host(rate);
    const auto hv = host(g.volume);
    Real worst = 0;
    for (Index n = 0; n < nn; ++n) worst = vehaero::test::max_finite(worst, hr(n) / hv(n));
    dt = 0.4 / worst;
  }

  // out = -C(phi) / V.
  void rate_of(const fv::ScalarField& phi, const fv::ScalarField& out) {
    switch (scheme) {
      case Scheme::central:
        fv::convection(g, mdot, mb, phi, 0.0, conv);
        break;
      case Scheme::central_upwind5:
        fv::convection(g, mdot, mb, phi, 0.05, conv);
        break;
      default:
        fv::least_squares_gradient(g, phi, grad);
        if (scheme == Scheme::upwind3_limited) {
          fv::venkatakrishnan_limiter(g, phi, grad, limiter_K, 1.0 / 3.0, psi);
          Real m = 1;
          Kokkos::parallel_reduce(
              "test::min_psi", Kokkos::RangePolicy<fv::ExecSpace>(0, g.num_nodes),
              KOKKOS_LAMBDA(Index n, Real & acc) {
                if (psi(n) < acc) acc = psi(n);
              },
              Kokkos::Min<Real>(m));
          min_psi = std::min(min_psi, m);
        } else {
          Kokkos::deep_copy(psi, 1.0);
        }
        fv::convection_limited(g, mdot, mb, phi, grad, psi, weight, 0.05, 1.0 / 3.0, conv);
    }
    const fv::ScalarField c = conv, vol = g.volume;
    fv::for_each_node(
        "test::rate_of", g, KOKKOS_LAMBDA(Index n) { out(n) = -c(n) / vol(n); });
  }

  void run(const fv::ScalarField& phi, Real t_end) {
    const Index nn = g.num_nodes;
    auto k = fv::make_scalar("k", nn), p1 = fv::make_scalar("p1", nn), p2 = fv::make_scalar("p2", nn);
    const long steps = static_cast<long>(std::ceil(t_end / dt));
    const Real h = t_end / static_cast<Real>(steps);
    for (long s = 0; s < steps; ++s) {
      rate_of(phi, k);
      fv::for_each_node(
          "rk1", g, KOKKOS_LAMBDA(Index n) { p1(n) = phi(n) + h * k(n); });
      rate_of(p1, k);
      fv::for_each_node(
          "rk2", g, KOKKOS_LAMBDA(Index n) { p2(n) = 0.75 * phi(n) + 0.25 * (p1(n) + h * k(n)); });
      rate_of(p2, k);
      fv::for_each_node(
          "rk3", g, KOKKOS_LAMBDA(Index n) { phi(n) = phi(n) / 3.0 + 2.0 / 3.0 * (p2(n) + h * k(n)); });
    }
  }
};

// A square wave of height 1 on [0.2, 0.5) of a unit period, at time t.
Real square_wave(Real x, Real t) {
  Real s = x - t;
  s -= std::floor(s);
  return s >= 0.2 && s < 0.5 ? 1.0 : 0.0;
}

struct Extrema {
  Real lo, hi;
};
Extrema extrema(const fv::ScalarField& phi) {
  const auto h = host(phi);
  Extrema e{h(0), h(0)};
  for (std::size_t n = 0; n < h.extent(0); ++n) {
    e.lo = std::min(e.lo, h(n));
    e.hi = vehaero::test::max_finite(e.hi, h(n));
  }
  return e;
}

}  // namespace

TEST_CASE("the kappa reconstruction is exact and the limiter is 1 for linear fields", "[limiter][linear]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
  const Real perturbation = GENERATE(0.0, 0.2);
  CAPTURE(name_of(elements), perturbation);
  const auto t = make_test_box(elements, 4, perturbation);
  const auto& g = t.geom;
  // Large amplitude: eps^2 = (K dx)^3 is then negligible against the differences, so psi = 1
  // comes from the limiter function itself (D1 / D2 >= 2 on every edge), not from the smoothing.
  const Real amplitude = 1e4;
  const auto phi = sample(t, [&](const Vec3& x) { return amplitude * linear(x); });
  auto grad = fv::make_vector("grad", g.num_nodes);
  fv::least_squares_gradient(g, phi, grad);
  auto psi = fv::make_scalar("psi", g.num_nodes);
  fv::venkatakrishnan_limiter(g, phi, grad, 5.0, 1.0 / 3.0, psi);
  const auto hpsi = host(psi);
  Real worst_psi = 1;
  for (Index n = 0; n < g.num_nodes; ++n) worst_psi = std::min(worst_psi, hpsi(n));
  // Rounding in the gradient can put D1 / D2 a few ulps below 2.
  CHECK(worst_psi > 1 - 1e-12);

  // Exact face values seen from either end (both signs of the mass flux), limited or not.
  const auto hi = host(g.edge_i);
  const auto hd = host(g.edge_delta);
  for (const Real sign : {1.0, -1.0}) {
    auto flux = fv::make_scalar("flux", g.num_edges);
    Kokkos::deep_copy(flux, sign);
    auto face = fv::make_scalar("face", g.num_edges);
    fv::reconstruct_faces(g, flux, phi, grad, psi, 1.0 / 3.0, face);
    const auto hf = host(face);
    Real worst = 0;
    for (Index e = 0; e < g.num_edges; ++e) {
      const Vec3 xi = t.mesh.points[static_cast<std::size_t>(hi(e))];
      const Vec3 mid = xi + 0.5 * Vec3(hd(e, 0), hd(e, 1), hd(e, 2));
      worst = vehaero::test::max_finite(worst, std::abs(hf(e) - amplitude * linear(mid)));
    }
    CHECK(worst < 1e-10 * amplitude);
  }
}

TEST_CASE("the limiter acts at a discontinuity and bounds the face values", "[limiter][step]") {
  const auto t = make_test_box(mesh::BoxElements::tetra, 6, 0.1);
  const auto& g = t.geom;
  const auto phi = sample(t, [](const Vec3& x) { return x[0] < 0.5 ? 1.0 : 0.0; });
  auto grad = fv::make_vector("grad", g.num_nodes);
  fv::least_squares_gradient(g, phi, grad);
  auto psi = fv::make_scalar("psi", g.num_nodes);
  // K = 0.5: eps^2 = K^3 V ~ 6e-4 is small against the unit jump on this coarse mesh (K = 5 would
  // give eps^2 ~ 0.6, and the limiter would barely act: eps is dimensional, of the field's units^2).
  fv::venkatakrishnan_limiter(g, phi, grad, 0.5, 1.0 / 3.0, psi);
  const auto hpsi = host(psi);
  Real smallest = 1;
  for (Index n = 0; n < g.num_nodes; ++n) {
    CHECK(hpsi(n) >= 0);
    CHECK(hpsi(n) <= 1);
    smallest = std::min(smallest, hpsi(n));
  }
  CHECK(smallest < 0.5);  // the jump is clipped hard
  // Every limited face value lies within the values of its upwind node's neighbourhood, here [0, 1]
  // (up to the eps^2 smoothing, 1 % of the jump for this K and cell size).
  for (const Real sign : {1.0, -1.0}) {
    auto flux = fv::make_scalar("flux", g.num_edges);
    Kokkos::deep_copy(flux, sign);
    auto face = fv::make_scalar("face", g.num_edges);
    fv::reconstruct_faces(g, flux, phi, grad, psi, 1.0 / 3.0, face);
    const auto hf = host(face);
    for (Index e = 0; e < g.num_edges; ++e) {
      CHECK(hf(e) >= -0.01);
      CHECK(hf(e) <= 1.01);
    }
  }
}

TEST_CASE("the limited region is the set of edges whose midpoint lies in the box", "[limiter][region]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
  CAPTURE(name_of(elements));
  const auto t = make_test_box(elements, 4, 0.15);
  const auto& g = t.geom;
  fv::AxisBox box;
  box.min = Vec3(-1.0, 0.25, -1.0);
  box.max = Vec3(0.5, 0.8, 2.0);
  auto weight = fv::make_scalar("weight", g.num_edges);
  const Index count = fv::mark_edges_in_region(g, box, weight);
  const auto hw = host(weight);
  const auto hi = host(g.edge_i), hj = host(g.edge_j);
  Index expected = 0;
  std::vector<bool> inside(static_cast<std::size_t>(g.num_edges));
  for (Index e = 0; e < g.num_edges; ++e) {
    const Vec3 mid = 0.5 * (t.mesh.points[static_cast<std::size_t>(hi(e))] +
                            t.mesh.points[static_cast<std::size_t>(hj(e))]);
    inside[static_cast<std::size_t>(e)] = box.contains(mid);
    expected += box.contains(mid) ? 1 : 0;
    CHECK(hw(e) == (box.contains(mid) ? 1.0 : 0.0));
  }
  CHECK(count == expected);
  CHECK(count > 0);
  CHECK(count < g.num_edges);
  CHECK(fv::mark_edges_in_region(g, fv::AxisBox::everywhere(), weight) == g.num_edges);
  CHECK(fv::AxisBox::everywhere().is_everywhere());
  CHECK_FALSE(box.is_everywhere());

  // The convective flux of a node whose edges all lie outside is the central + upwind one
  // (fv::convection, bit for bit); of a node whose edges all lie inside, the limited one.
  REQUIRE(fv::mark_edges_in_region(g, box, weight) == count);
  const auto phi = sample(t, [](const Vec3& x) { return std::sin(3 * x[0]) * std::cos(2 * x[1]) + x[2]; });
  auto u = test::sample_vector(t, [](const Vec3& x) { return Vec3(1.0 + x[1], 0.5 - x[0], 0.3 * x[2]); });
  auto mdot = fv::make_scalar("mdot", g.num_edges), mb = fv::make_scalar("mb", g.num_boundary);
  fv::edge_flux_of(g, u, 1.0, mdot);
  fv::boundary_flux_of(g, u, 1.0, mb);
  auto grad = fv::make_vector("grad", g.num_nodes);
  fv::least_squares_gradient(g, phi, grad);
  auto psi = fv::make_scalar("psi", g.num_nodes);
  fv::venkatakrishnan_limiter(g, phi, grad, 5.0, 1.0 / 3.0, psi);
  auto mixed = fv::make_scalar("mixed", g.num_nodes), central = fv::make_scalar("central", g.num_nodes),
       limited = fv::make_scalar("limited", g.num_nodes), ones = fv::make_scalar("ones", g.num_edges);
  Kokkos::deep_copy(ones, 1.0);
  fv::convection_limited(g, mdot, mb, phi, grad, psi, weight, 0.05, 1.0 / 3.0, mixed);
  fv::convection(g, mdot, mb, phi, 0.05, central);
  fv::convection_limited(g, mdot, mb, phi, grad, psi, ones, 0.05, 1.0 / 3.0, limited);
  const auto hm = host(mixed), hc = host(central), hl = host(limited);
  std::vector<int> n_in(static_cast<std::size_t>(g.num_nodes)), n_out(static_cast<std::size_t>(g.num_nodes));
  for (Index e = 0; e < g.num_edges; ++e)
    for (Index n : {hi(e), hj(e)})
      (inside[static_cast<std::size_t>(e)] ? n_in : n_out)[static_cast<std::size_t>(n)]++;
  int checked_in = 0, checked_out = 0, differ = 0;
  for (Index n = 0; n < g.num_nodes; ++n) {
    const auto k = static_cast<std::size_t>(n);
    if (n_in[k] == 0) {
      CHECK(hm(n) == hc(n));
      ++checked_out;
    } else if (n_out[k] == 0) {
      CHECK(hm(n) == hl(n));
      ++checked_in;
    }
    if (std::abs(hl(n) - hc(n)) > 1e-6) ++differ;
  }
  CHECK(checked_in > 0);
  CHECK(checked_out > 0);
  CHECK(differ > 0);  // the two schemes do differ, so the checks above can fail
}

TEST_CASE("a convected step stays bounded with the limiter and overshoots without it",
          "[limiter][advection]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
  CAPTURE(name_of(elements));
  const Index n = 64;
  const auto slab = make_periodic_slab(elements, n);
  const Real t_end = 0.5;  // half a period: the wave moves 32 cells
  // The limiter's smoothing lets the face values pass the neighbourhood bounds by ~eps^2 / jump,
  // eps^2 = (K h)^3: measured extrema overshoot at h = 1/64 (hexa and tetra, Courant 0.2 or 0.4):
  // K = 0.5: 0.10 %, K = 1: 0.25 %, K = 2: 0.60 %, K = 5: 1.7 %. For a unit jump on this mesh the
  // 1 % criterion therefore needs K <= 2 (the default K = 5 is for jumps in m/s on cm cells).
  const Real K = 2.0;
  auto run = [&](Scheme scheme, Real* min_psi = nullptr) {
    auto phi = sample_points(slab.folded.points, [](const Vec3& x) { return square_wave(x[0], 0.0); });
    const auto hv = host(slab.geom.volume);
    auto mass_of = [&](const fv::ScalarField& f) {
      const auto hp = host(f);
      Real mass = 0;
      for (Index k = 0; k < slab.geom.num_nodes; ++k) mass += hv(k) * hp(k);
      return mass;
    };
    const Real mass0 = mass_of(phi);
    Advection adv(slab.geom, scheme);
    adv.limiter_K = K;
    adv.run(phi, t_end);
    if (min_psi) *min_psi = adv.min_psi;
    // Periodic box, divergence-free flux: sum V phi is conserved to rounding (1e-12 relative
    // allows ~10^4 steps of accumulated rounding).
    CHECK(std::abs(mass_of(phi) - mass0) < 1e-12 * mass0);
    // The wave has moved half a period: a node in the middle of the moved wave is ~1 and the
    // middle of the initial position ~0.
    const auto hp = host(phi);
    for (Index k = 0; k < slab.geom.num_nodes; ++k) {
      const Real x = slab.folded.points[static_cast<std::size_t>(k)][0];
      if (scheme != Scheme::upwind3_limited) break;  // the others ring
      if (std::abs(x - 0.85) < 0.01) CHECK(hp(k) > 0.9);
      if (std::abs(x - 0.35) < 0.01) CHECK(std::abs(hp(k)) < 0.1);
    }
    return extrema(phi);
  };
  Real min_psi = 1;
  const auto limited = run(Scheme::upwind3_limited, &min_psi);
  const auto central = run(Scheme::central);
  const auto unlimited = run(Scheme::upwind3_unlimited);
  UNSCOPED_INFO("limited [" << limited.lo << ", " << limited.hi << "], central [" << central.lo << ", "
                            << central.hi << "], unlimited [" << unlimited.lo << ", " << unlimited.hi
                            << "], smallest limiter " << min_psi);
  // The criterion: no new extrema beyond 1 % of the jump with the limiter ...
  CHECK(limited.hi <= 1.01);
  CHECK(limited.lo >= -0.01);
  // ... and more than 1 % without it (central differences: dispersive ringing at both edges).
  CHECK(std::max(central.hi - 1, -central.lo) > 0.01);
  CHECK(std::max(unlimited.hi - 1, -unlimited.lo) > 0.01);
  CHECK(min_psi < 0.5);
}

TEST_CASE("the third-order scheme converges at more than second order for a smooth wave",
          "[limiter][order]") {
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
  const auto scheme =
      GENERATE(Scheme::upwind3_unlimited, Scheme::upwind3_limited, Scheme::central, Scheme::central_upwind5);
  CAPTURE(name_of(elements), static_cast<int>(scheme));
  // One period of sin(2 pi x): the exact solution is the initial field.
  auto error_at = [&](Index n) {
    const auto slab = make_periodic_slab(elements, n);
    auto phi = sample_points(slab.folded.points, [](const Vec3& x) { return std::sin(kTwoPi * x[0]); });
    Advection adv(slab.geom, scheme);
    adv.run(phi, 1.0);
    const auto hp = host(phi);
    const auto hv = host(slab.geom.volume);
    Real e2 = 0, vol = 0;
    for (Index k = 0; k < slab.geom.num_nodes; ++k) {
      const Real d = hp(k) - std::sin(kTwoPi * slab.folded.points[static_cast<std::size_t>(k)][0]);
      e2 += hv(k) * d * d;
      vol += hv(k);
    }
    return std::sqrt(e2 / vol);
  };
  const Real e16 = error_at(16), e32 = error_at(32), e64 = error_at(64);
  const Real order_coarse = std::log2(e16 / e32), order_fine = std::log2(e32 / e64);
  UNSCOPED_INFO("L2 errors " << e16 << " " << e32 << " " << e64 << ", orders " << order_coarse << " "
                             << order_fine);
  // Measured (16 -> 32 -> 64, one period, Courant 0.4, SSP-RK3), the same on hexa and tetra:
  //   unlimited kappa = 1/3: 2.97, 2.99 (third order, time error of RK3 included);
  //   limited, K = 5: 1.78, 1.76 (Venkatakrishnan clips slightly at the smooth extrema, where
  //     D1 / D2 < 2 and eps^2 ~ K^3 h^3 dominates D2^2 ~ h^4 only as h -> 0);
  //   central: 1.99, 2.00;  central + 5 % upwind: 1.73, 1.45 (tending to first order).
  switch (scheme) {
    case Scheme::upwind3_unlimited:
      CHECK(order_fine >= 2.8);
      CHECK(e64 < 5e-4);
      break;
    case Scheme::upwind3_limited:
      CHECK(order_fine >= 1.6);
      CHECK(e64 < 5e-3);
      break;
    case Scheme::central:
      CHECK(order_fine >= 1.9);
      break;
    default:
      CHECK(order_fine < 1.9);  // the upwind share costs accuracy: the reason for the limited scheme
  }
}
