// The LES closure wired into the incompressible flow solver (seed paper Eqs. 2-6): the
// variable-viscosity diffusion 2 div((nu + nu_SGS) S), the per-step subgrid viscosity, the wall
// data (wall distance, u_tau) and the log-law wall model, and their case-file keys.
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>
#include <limits>

#include "error_norms.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/flow/case_settings.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/fv/operators.hpp"
#include "vehaero/les/subgrid_model.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/periodic.hpp"

using namespace vehaero;
using Catch::Matchers::ContainsSubstring;

namespace {

constexpr Real kTwoPi = 2 * 3.14159265358979323846;

template <class View>
auto host(const View& v) {
  return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
}

mesh::Mesh box(mesh::BoxElements elements, std::array<Index, 3> cells, Vec3 lengths) {
  mesh::BoxSpec spec;
  spec.cells = cells;
  spec.lengths = lengths;
  spec.elements = elements;
  return mesh::make_box(spec);
}

fv::VectorField nodal_vector(const fv::Geometry& g, const std::function<Vec3(const Vec3&)>& f) {
  auto v = fv::make_vector("v", g.num_nodes);
  auto hv = Kokkos::create_mirror_view(v);
  const auto hx = host(g.coords);
  for (Index n = 0; n < g.num_nodes; ++n) {
    const Vec3 x = f(Vec3(hx(n, 0), hx(n, 1), hx(n, 2)));
    for (int c = 0; c < 3; ++c) hv(n, c) = x[c];
  }
  Kokkos::deep_copy(v, hv);
  return v;
}

fv::ScalarField nodal_scalar(const fv::Geometry& g, const std::function<Real(const Vec3&)>& f) {
  auto v = fv::make_scalar("s", g.num_nodes);
  auto hv = Kokkos::create_mirror_view(v);
  const auto hx = host(g.coords);
  for (Index n = 0; n < g.num_nodes; ++n) hv(n) = f(Vec3(hx(n, 0), hx(n, 1), hx(n, 2)));
  Kokkos::deep_copy(v, hv);
  return v;
}

// Integrated 2 div(gamma S) (laplacian + transpose part with gamma_ref) of u on g.
fv::VectorField stress_divergence(const fv::Geometry& g, const fv::ScalarField& gamma, Real gamma_ref,
                                  const fv::VectorField& u) {
  auto grad = fv::make_tensor("grad", g.num_nodes);
  auto out = fv::make_vector("out", g.num_nodes);
  fv::least_squares_gradient(g, u, grad);
  fv::laplacian(g, gamma, u, grad, out);
  fv::add_transpose_diffusion(g, gamma, gamma_ref, grad, out);
  return out;
}

// A quadratic velocity field u_i = b_ij x_j + H_ijk x_j x_k / 2 (not divergence-free) and a
// linear viscosity nu = nu0 + a.x: 2 d_j(nu S_ij) = d_j nu (g_ij + g_ji) + nu (H_ijj + H_jji).
struct QuadraticCase {
  Real nu0 = 0.3;
  Vec3 a{0.2, -0.1, 0.15};
  Mat3 b;
  Real H[3][3][3] = {};
  QuadraticCase() {
    b << 0.3, -0.2, 0.1, 0.5, 0.1, -0.4, 0.2, 0.3, -0.1;
    const Real sym[3][6] = {{1.0, -0.5, 0.3, 0.7, 0.2, -0.4},  // xx yy zz xy xz yz per component
                            {0.4, 0.9, -0.6, -0.3, 0.5, 0.1},
                            {-0.2, 0.3, 0.8, 0.6, -0.7, 0.25}};
    for (int i = 0; i < 3; ++i) {
      H[i][0][0] = sym[i][0];
      H[i][1][1] = sym[i][1];
      H[i][2][2] = sym[i][2];
      H[i][0][1] = H[i][1][0] = sym[i][3];
      H[i][0][2] = H[i][2][0] = sym[i][4];
      H[i][1][2] = H[i][2][1] = sym[i][5];
    }
  }
  Real nu(const Vec3& x) const { return nu0 + a.dot(x); }
  Vec3 u(const Vec3& x) const {
    Vec3 r = b * x;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) r[i] += 0.5 * H[i][j][k] * x[j] * x[k];
    return r;
  }
  Mat3 grad(const Vec3& x) const {
    Mat3 g = b;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) g(i, j) += H[i][j][k] * x[k];
    return g;
  }
  Vec3 stress_divergence(const Vec3& x) const {
    const Mat3 g = grad(x);
    Vec3 r = Vec3::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r[i] += a[j] * (g(i, j) + g(j, i)) + nu(x) * (H[i][j][j] + H[j][j][i]);
    return r;
  }
};

// Largest error of the nodal 2 div(nu S) (integrated / V) against the exact value over the nodes
// at least two cells from the boundary (the boundary nodes' gradients are one-sided and their
// faces carry no boundary flux: the operator's boundary terms are the boundary conditions').
Real quadratic_error(mesh::BoxElements elements, Index n, Real grading = 1.0) {
  const QuadraticCase qc;
  mesh::BoxSpec spec;
  spec.cells = {n, n, n};
  spec.elements = elements;
  spec.grading = {grading, 1.0 / grading, grading};
  const auto m = mesh::make_box(spec);
  const auto g = fv::make_geometry(m.points, mesh::build_dual_geometry(m));
  const auto u = nodal_vector(g, [&](const Vec3& x) { return qc.u(x); });
  const auto nu = nodal_scalar(g, [&](const Vec3& x) { return qc.nu(x); });
  const auto out = host(stress_divergence(g, nu, 0.0, u));
  const auto vol = host(g.volume);
  // The same interior region for every n (pointwise convergence), at least two cells from the
  // boundary already at n = 8 (the largest cell of a graded axis is about 1.3 / n here).
  const Real margin = 0.3;
  Real err = 0;
  for (Index k = 0; k < g.num_nodes; ++k) {
    const Vec3 x = m.points[static_cast<std::size_t>(k)];
    if ((x.array() < margin).any() || (x.array() > 1 - margin).any()) continue;
    const Vec3 exact = qc.stress_divergence(x);
    for (int c = 0; c < 3; ++c) err = vehaero::test::max_finite(err, std::abs(out(k, c) / vol(k) - exact[c]));
  }
  return err;
}

Real kinetic_energy(const fv::Geometry& g, const fv::VectorField& u) {
  const auto hu = host(u);
  const auto vol = host(g.volume);
  Real k = 0;
  for (Index n = 0; n < g.num_owned; ++n)
    k += 0.5 * vol(n) * (hu(n, 0) * hu(n, 0) + hu(n, 1) * hu(n, 1) + hu(n, 2) * hu(n, 2));
  return k;
}

// int 2 nu_SGS S:S dV with the nodal least-squares gradients (the SGS dissipation of Eq. 2's model).
Real sgs_dissipation(const fv::Geometry& g, const fv::VectorField& u, const fv::ScalarField& nu_sgs) {
  auto grad = fv::make_tensor("grad", g.num_nodes);
  fv::least_squares_gradient(g, u, grad);
  const auto hg = host(grad);
  const auto hn = host(nu_sgs);
  const auto vol = host(g.volume);
  Real eps = 0;
  for (Index n = 0; n < g.num_owned; ++n) {
    Mat3 gm;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) gm(i, j) = hg(n, i, j);
    eps += vol(n) * 2 * hn(n) * les::strain_rate(gm).squaredNorm();
  }
  return eps;
}

std::shared_ptr<const les::SubgridModel> model_from(const std::string& les_table) {
  const auto file = CaseFile::from_string("[les]\n" + les_table, "les.toml");
  return les::make_subgrid_model(file.root().table("les"));
}

// nu_SGS of a model without wall data for the velocity u.
fv::ScalarField subgrid_viscosity_of(const fv::Geometry& g, const les::SubgridModel& model,
                                     const fv::VectorField& u) {
  auto grad = fv::make_tensor("grad", g.num_nodes);
  fv::least_squares_gradient(g, u, grad);
  les::SubgridInputs in;
  in.num_nodes = g.num_nodes;
  in.velocity_gradient = les::NodalTensor::component_major(grad.data(), g.num_nodes);
  in.volume = g.volume.data();
  auto nu_sgs = fv::make_scalar("nu_sgs", g.num_nodes);
  model.compute(in, nu_sgs.data());
  return nu_sgs;
}

// 3-D Taylor-Green vortex (u = sin x cos y cos z, v = -cos x sin y cos z) on the triply periodic
// box [0, 2 pi]^3 with n^3 hexahedra.
struct TaylorGreenBox {
  mesh::Mesh m;
  mesh::FoldedDualGeometry folded;
  fv::Geometry g;
  explicit TaylorGreenBox(Index n)
      : m(box(mesh::BoxElements::hexa, {n, n, n}, Vec3(kTwoPi, kTwoPi, kTwoPi))),
        folded(mesh::fold_periodic(m, mesh::build_dual_geometry(m),
                                   {{"xmin", "xmax", Vec3(kTwoPi, 0, 0)},
                                    {"ymin", "ymax", Vec3(0, kTwoPi, 0)},
                                    {"zmin", "zmax", Vec3(0, 0, kTwoPi)}})),
        g(fv::make_geometry(folded)) {}
  static Vec3 u0(const Vec3& x) {
    return {std::sin(x[0]) * std::cos(x[1]) * std::cos(x[2]),
            -std::cos(x[0]) * std::sin(x[1]) * std::cos(x[2]), 0};
  }
};

}  // namespace

TEST_CASE("variable-viscosity diffusion: constant nu reproduces the laminar operator bit for bit",
          "[les_flow][fv]") {
  auto m = box(mesh::BoxElements::tetra, {5, 4, 6}, Vec3(1.0, 0.8, 1.3));
  mesh::perturb_interior_nodes(m, 0.2, 7);
  const auto g = fv::make_geometry(m.points, mesh::build_dual_geometry(m));
  const auto u = nodal_vector(g, [](const Vec3& x) {
    return Vec3(std::sin(3 * x[0]) * x[1], std::cos(2 * x[2]) + x[0] * x[0], std::exp(x[1]) * x[2]);
  });
  const Real nu = 1.7e-3;
  auto gamma = fv::make_scalar("nu", g.num_nodes);
  Kokkos::deep_copy(gamma, nu);
  auto grad = fv::make_tensor("grad", g.num_nodes);
  auto lap = fv::make_vector("lap", g.num_nodes);
  fv::least_squares_gradient(g, u, grad);
  fv::laplacian(g, gamma, u, grad, lap);
  const auto full = host(stress_divergence(g, gamma, nu, u));
  const auto ref = host(lap);
  for (Index n = 0; n < g.num_nodes; ++n)
    for (int c = 0; c < 3; ++c) REQUIRE(full(n, c) == ref(n, c));
}

TEST_CASE("variable-viscosity diffusion: linear nu, quadratic u against 2 d_j(nu S_ij)", "[les_flow][fv]") {
  const Real scale = QuadraticCase().stress_divergence(Vec3(0.5, 0.5, 0.5)).norm();
  for (const auto elements : {mesh::BoxElements::hexa, mesh::BoxElements::tetra}) {
    // Uniform box: the interior stencils are point-symmetric, so the least-squares gradient of the
    // quadratic is exact and the edge means of the linear gradient and the linear nu are the
    // face-centre values: exact to rounding.
    CHECK(quadratic_error(elements, 12) < 1e-11 * scale);
    // Graded box (last / first cell 2 in x and z, 1/2 in y): the symmetry is gone and the error
    // has to fall at second order.
    const Real e8 = quadratic_error(elements, 8, 2.0), e16 = quadratic_error(elements, 16, 2.0),
               e32 = quadratic_error(elements, 32, 2.0);
    WARN("2 div(nu S), graded box, elements " << static_cast<int>(elements) << ": max interior error n=8 "
                                              << e8 << ", 16 " << e16 << ", 32 " << e32 << " (scale " << scale
                                              << "), orders " << std::log2(e8 / e16) << ", "
                                              << std::log2(e16 / e32));
    // Measured: orders 2.14, 2.06 (hexa) and 2.03, 2.03 (tetra); 1.8 leaves room for rounding of
    // the measurement, not for a first-order term.
    CHECK(std::log2(e8 / e16) > 1.8);
    CHECK(std::log2(e16 / e32) > 1.8);
  }
}

TEST_CASE("LES model 'none' reproduces the laminar solver bit for bit", "[les_flow]") {
  // Lid-driven box with a wall-bounded flow: gradients, boundary nodes and the pressure all take part.
  const auto m = box(mesh::BoxElements::tetra, {6, 6, 3}, Vec3(1, 1, 0.5));
  const auto dual = mesh::build_dual_geometry(m);
  const auto g = fv::make_geometry(m.points, dual);
  // nu = 0.01: the time step from the Courant number; nu = 0.2: from the diffusion number.
  const Real nu = GENERATE(0.01, 0.2);
  flow::FlowSettings s;
  s.kinematic_viscosity = nu;
  s.pressure.rtol = 1e-10;
  for (const auto* p : {"xmin", "xmax", "ymin", "zmin", "zmax"})
    s.boundary[p] = flow::BoundaryCondition::no_slip();
  s.boundary["ymax"] = flow::BoundaryCondition::moving_wall(Vec3(1, 0, 0));
  auto les = s;
  les.les.model = model_from("model = \"none\"");
  flow::IncompressibleFlow laminar(g, s), with_none(g, les);
  with_none.set_wall_geometry(m, dual);
  auto a = laminar.make_state([](const Vec3&) { return Vec3::Zero(); });
  auto b = with_none.make_state([](const Vec3&) { return Vec3::Zero(); });
  for (int step = 0; step < 8; ++step) {
    const auto ra = laminar.advance(a);
    const auto rb = with_none.advance(b);
    REQUIRE(ra.dt == rb.dt);
  }
  const auto ua = host(a.velocity), ub = host(b.velocity);
  const auto pa = host(a.pressure), pb = host(b.pressure);
  for (Index n = 0; n < g.num_nodes; ++n) {
    for (int c = 0; c < 3; ++c) REQUIRE(ua(n, c) == ub(n, c));
    REQUIRE(pa(n) == pb(n));
  }
  CHECK(fv::max_abs(with_none.subgrid_viscosity()) == 0.0);
  Real umax = 0;  // the flow has developed below the lid (not two fluids at rest)
  for (Index n = 0; n < g.num_nodes; ++n)
    if (m.points[static_cast<std::size_t>(n)][1] < 0.99)
      umax = vehaero::test::max_finite(umax, std::abs(ua(n, 0)));
  CHECK(umax > 0.05);
}

TEST_CASE("Smagorinsky: discrete SGS dissipation equals int 2 nu_SGS S:S (Taylor-Green)",
          "[les_flow][energy]") {
  // Summation by parts on a periodic box: sum_i u_i . D_SGS(u)_i = -sum_edges F_e . (u_j - u_i),
  // the discrete int nu_SGS (grad u : grad u + grad u : grad u^T) = int 2 nu_SGS S:S. The two
  // sides differ by the discretisation (edge differences against nodal gradients), which has to
  // shrink at second order with the mesh.
  const auto model = model_from("model = \"smagorinsky\"\nwall_damping = \"none\"");
  Real previous = 0;
  for (const Index n : {12, 24}) {
    const TaylorGreenBox tg(n);
    const auto& g = tg.g;
    const auto u = nodal_vector(g, TaylorGreenBox::u0);
    auto grad = fv::make_tensor("grad", g.num_nodes);
    fv::least_squares_gradient(g, u, grad);
    const auto nu_sgs = subgrid_viscosity_of(g, *model, u);
    const Real nu = 1.0 / 1600;
    auto gamma = fv::make_scalar("nu_eff", g.num_nodes), gamma0 = fv::make_scalar("nu", g.num_nodes);
    Kokkos::deep_copy(gamma0, nu);
    {
      auto hg = host(gamma);
      const auto hs = host(nu_sgs);
      for (Index k = 0; k < g.num_nodes; ++k) hg(k) = nu + hs(k);
      Kokkos::deep_copy(gamma, hg);
    }
    const auto full = host(stress_divergence(g, gamma, nu, u));
    auto lap0 = fv::make_vector("lap", g.num_nodes);
    fv::laplacian(g, gamma0, u, grad, lap0);
    const auto h0 = host(lap0);
    const auto hu = host(u);
    Real power = 0;
    for (Index k = 0; k < g.num_nodes; ++k)
      for (int c = 0; c < 3; ++c) power += hu(k, c) * (full(k, c) - h0(k, c));
    const Real eps = sgs_dissipation(g, u, nu_sgs);
    const Real rel = std::abs(-power - eps) / eps;
    WARN("n=" << n << ": -sum u.D_SGS = " << -power << ", int 2 nu_SGS S:S = " << eps << ", rel diff "
              << rel);
    CHECK(eps > 0);
    CHECK(rel < 0.05);
    if (previous > 0) CHECK(rel < previous / 3);  // second order: 4 per halving of h
    previous = rel;
  }
}

TEST_CASE("Smagorinsky dissipates a Re 1600 Taylor-Green vortex faster than the laminar solver",
          "[les_flow][energy]") {
  // Triply periodic 3-D Taylor-Green vortex, Re = 1 / nu = 1600, on 16^3 hexahedra (under-resolved:
  // the regime an SGS model is for). Both runs take the same fixed steps; the energy balance
  // dK/dt = -eps_resolved - eps_SGS says the extra decay of the LES run is the integral of the SGS
  // dissipation int 2 nu_SGS S:S over time, up to the change of the resolved dissipation between
  // the two (slightly different) flows. Measured: extra decay 2.472, int eps_SGS dt 2.413 (2.5 %).
  // Tolerance 5 %, twice the measured 2.5 %: the discrete SGS power differs from int 2 nu_SGS S:S by
  // ~2 % at this resolution (the test above: 3.1 % at 12^3, 0.75 % at 24^3), plus the change of the
  // resolved dissipation between the two flows and the trapezoidal time quadrature of eps_SGS.
  const TaylorGreenBox tg(16);
  const auto& g = tg.g;
  flow::FlowSettings s;
  s.kinematic_viscosity = 1.0 / 1600;
  s.upwind_fraction = 0.0;
  s.pressure.rtol = 1e-10;
  s.time_step.mode = flow::TimeStepSettings::Mode::fixed;
  s.time_step.dt = 0.05;
  auto les = s;
  les.les.model = model_from("model = \"smagorinsky\"\nwall_damping = \"none\"");
  flow::IncompressibleFlow laminar(g, s), smagorinsky(g, les);
  auto a = laminar.make_state(TaylorGreenBox::u0);
  auto b = smagorinsky.make_state(TaylorGreenBox::u0);
  const Real k0 = kinetic_energy(g, a.velocity);
  const auto eps_of = [&](const fv::VectorField& u) {
    return sgs_dissipation(g, u, subgrid_viscosity_of(g, *les.les.model, u));
  };
  Real sgs_work = 0;  // int eps_SGS dt, trapezoidal
  Real eps_old = eps_of(b.velocity);
  const int steps = 60;  // t = 3: before the laminar vortex breaks down
  for (int step = 0; step < steps; ++step) {
    laminar.advance(a);
    smagorinsky.advance(b);
    if (step == 0) {  // the solver's nu_SGS is that of the step's start state
      const auto mine =
          host(subgrid_viscosity_of(g, *les.les.model, laminar.make_state(TaylorGreenBox::u0).velocity));
      const auto its = host(smagorinsky.subgrid_viscosity());
      for (Index k = 0; k < g.num_nodes; ++k) REQUIRE(its(k) == mine(k));
    }
    const Real eps_now = eps_of(b.velocity);
    sgs_work += 0.5 * (eps_old + eps_now) * s.time_step.dt;
    eps_old = eps_now;
  }
  const Real ka = kinetic_energy(g, a.velocity), kb = kinetic_energy(g, b.velocity);
  const Real extra = ka - kb;
  WARN("K0 " << k0 << ", K laminar " << ka << ", K Smagorinsky " << kb << ", extra decay " << extra
             << ", int eps_SGS dt " << sgs_work);
  CHECK(kb < ka);
  CHECK(extra > 0.01 * k0);
  CHECK(std::abs(extra - sgs_work) < 0.05 * sgs_work);
}

namespace {

// Plane Couette flow between a wall at rest (y = 0) and a lid moving at U (y = H), with the exact
// linear profile at the inlet (xmin), an outlet (xmax) and free-slip planes in z, on hexahedra.
struct CouetteBox {
  static constexpr Real U = 1.0, H = 1.0;
  mesh::Mesh m;
  mesh::DualGeometry dual;
  fv::Geometry g;
  flow::FlowSettings s;
  explicit CouetteBox(Real nu, Index ny = 8)
      : m(box(mesh::BoxElements::hexa, {4, ny, 2}, Vec3(1.0, H, 0.5))),
        dual(mesh::build_dual_geometry(m)),
        g(fv::make_geometry(m.points, dual)) {
    s.kinematic_viscosity = nu;
    s.pressure.rtol = 1e-12;
    s.boundary["xmin"] =
        flow::BoundaryCondition::velocity_inlet([](const Vec3& x, Real) { return exact(x); });
    s.boundary["xmax"] = flow::BoundaryCondition::outlet();
    s.boundary["ymin"] = flow::BoundaryCondition::no_slip();
    s.boundary["ymax"] = flow::BoundaryCondition::moving_wall(Vec3(U, 0, 0));
    s.boundary["zmin"] = flow::BoundaryCondition::free_slip();
    s.boundary["zmax"] = flow::BoundaryCondition::free_slip();
  }
  static Vec3 exact(const Vec3& x) { return {U * x[1] / H, 0, 0}; }
  Real max_error(const fv::VectorField& u) const {
    const auto hu = host(u);
    Real e = 0;
    for (Index n = 0; n < g.num_nodes; ++n) {
      const Vec3 ue = exact(m.points[static_cast<std::size_t>(n)]);
      for (int c = 0; c < 3; ++c) e = vehaero::test::max_finite(e, std::abs(hu(n, c) - ue[c]));
    }
    return e;
  }
};

}  // namespace

TEST_CASE("WALE gives nu_SGS = 0 in laminar Couette and Poiseuille flow (pure shear)", "[les_flow][wale]") {
  CouetteBox cb(0.01);
  auto wale = cb.s, smag = cb.s;
  wale.les.model = model_from("model = \"wale\"");
  smag.les.model = model_from("model = \"smagorinsky\"\nwall_damping = \"none\"");
  flow::IncompressibleFlow wale_flow(cb.g, wale), smag_flow(cb.g, smag);
  auto a = wale_flow.make_state(CouetteBox::exact);
  auto b = smag_flow.make_state(CouetteBox::exact);
  for (int step = 0; step < 5; ++step) {
    wale_flow.advance(a);
    smag_flow.advance(b);
  }
  // Smagorinsky's (C Delta)^2 |S| with |S| = U / H: the scale a non-zero WALE value would have.
  const Real smag_max = fv::max_abs(smag_flow.subgrid_viscosity());
  const Real wale_max = fv::max_abs(wale_flow.subgrid_viscosity());
  WARN("Couette after 5 steps: max nu_SGS WALE " << wale_max << ", Smagorinsky " << smag_max
                                                 << ", profile error " << cb.max_error(a.velocity));
  CHECK(smag_max > 1e-4);
  // The flow stays the exact linear profile up to the pressure solver's tolerance, so WALE's
  // (Sd:Sd)^(3/2) of the residual perturbation eps is O(eps^3): zero to rounding.
  CHECK(wale_max <= 1e-12 * smag_max);

  // Poiseuille profile u = 4 U y (H - y) / H^2: the hexahedral least-squares gradient is pure shear
  // at every node (axis-aligned edges), so WALE's Sd vanishes identically; Smagorinsky does not.
  auto poiseuille = cb.s;
  poiseuille.boundary["ymax"] = flow::BoundaryCondition::no_slip();
  const auto profile = [](const Vec3& x) { return Vec3(4 * x[1] * (1 - x[1]), 0, 0); };
  poiseuille.boundary["xmin"] =
      flow::BoundaryCondition::velocity_inlet([=](const Vec3& x, Real) { return profile(x); });
  poiseuille.les.model = wale.les.model;
  flow::IncompressibleFlow pw(cb.g, poiseuille);
  auto c = pw.make_state(profile);
  pw.advance(c);
  CHECK(fv::max_abs(pw.subgrid_viscosity()) == 0.0);
  poiseuille.les.model = smag.les.model;
  flow::IncompressibleFlow ps(cb.g, poiseuille);
  auto d = ps.make_state(profile);
  ps.advance(d);
  CHECK(fv::max_abs(ps.subgrid_viscosity()) > 1e-4);
}

TEST_CASE("Van Driest damping gets u_tau from the resolved walls (linear sublayer)", "[les_flow][wall]") {
  // Couette: the wall shear is rho nu U / H on both walls, so u_tau = sqrt(nu U / H) at every node.
  CouetteBox cb(0.01);
  cb.s.les.model = model_from("model = \"smagorinsky\"");  // van_driest by default
  flow::IncompressibleFlow solver(cb.g, cb.s);
  auto st = solver.make_state(CouetteBox::exact);
  REQUIRE_THROWS_WITH(solver.advance(st), ContainsSubstring("set_wall_geometry"));
  solver.set_wall_geometry(cb.m, cb.dual);
  solver.advance(st);
  const Real u_tau = std::sqrt(cb.s.kinematic_viscosity * CouetteBox::U / CouetteBox::H);
  const auto& ut = solver.friction_velocity();
  Real err = 0;
  for (const Real v : ut) err = vehaero::test::max_finite(err, std::abs(v - u_tau));
  CHECK(err < 1e-12);
  // Damped: a wall node (y = 0) has nu_SGS = 0; the centre-line node is damped less.
  const auto hs = host(solver.subgrid_viscosity());
  CHECK(hs(0) == 0.0);
  Real centre = 0;
  for (Index n = 0; n < cb.g.num_nodes; ++n)
    if (std::abs(cb.m.points[static_cast<std::size_t>(n)][1] - 0.5) < 1e-12)
      centre = vehaero::test::max_finite(centre, hs(n));
  CHECK(centre > 0);
}

TEST_CASE("Spalding wall model: Couette flow in the viscous sublayer stays the exact profile",
          "[les_flow][wall]") {
  // nu = 0.1, first node at y = H / 8: y+ = 0.4, where Spalding's law is the sublayer u+ = y+ to
  // 4e-6, so the modelled wall stress is the exact nu U / H and the linear profile, with the wall
  // nodes slipping at (almost) zero velocity, is the steady solution.
  CouetteBox cb(0.1);
  cb.s.boundary["ymin"] = flow::BoundaryCondition::wall_modelled();
  cb.s.boundary["ymax"] = flow::BoundaryCondition::wall_modelled(Vec3(CouetteBox::U, 0, 0));
  flow::IncompressibleFlow solver(cb.g, cb.s);
  auto st = solver.make_state(CouetteBox::exact);
  REQUIRE_THROWS_WITH(solver.advance(st), ContainsSubstring("set_wall_geometry"));
  solver.set_wall_geometry(cb.m, cb.dual);
  for (int step = 0; step < 40; ++step) solver.advance(st);
  const Real err = cb.max_error(st.velocity);
  WARN("wall-modelled Couette after 40 steps (t = " << st.time << "): max profile error " << err);
  // Measured 1.1e-6 of U; the bound is the law's 4e-6 relative departure from u+ = y+ at y+ = 0.4,
  // which sets the modelled stress and so the whole profile.
  CHECK(err < 4e-6);

  // The wall nodes are not held: without the lid's shear coming through the wall model, a wall at
  // rest under a uniform stream lets the wall nodes slip (their tangential velocity is free).
  CouetteBox slab(1e-5);
  slab.s.boundary["ymin"] = flow::BoundaryCondition::wall_modelled();
  slab.s.boundary["ymax"] = flow::BoundaryCondition::free_slip();
  slab.s.boundary["xmin"] =
      flow::BoundaryCondition::velocity_inlet([](const Vec3&, Real) { return Vec3(1, 0, 0); });
  flow::IncompressibleFlow s2(slab.g, slab.s);
  s2.set_wall_geometry(slab.m, slab.dual);
  auto st2 = s2.make_state([](const Vec3&) { return Vec3(1, 0, 0); });
  const Real k0 = kinetic_energy(slab.g, st2.velocity);
  for (int step = 0; step < 5; ++step) s2.advance(st2);
  const auto hu = host(st2.velocity);
  Real wall_u = 0, wall_v = 0;
  for (Index n = 0; n < slab.g.num_nodes; ++n) {
    const Vec3 x = slab.m.points[static_cast<std::size_t>(n)];
    if (x[1] == 0 && x[0] > 0) {  // wall nodes off the inlet
      wall_u = vehaero::test::max_finite(wall_u, std::abs(hu(n, 0)));
      wall_v = vehaero::test::max_finite(wall_v, std::abs(hu(n, 1)));
    }
  }
  CHECK(wall_u > 0.5);                               // slipping, slowed by the log-law stress only
  CHECK(wall_v < 1e-12);                             // no flow through the wall
  CHECK(kinetic_energy(slab.g, st2.velocity) < k0);  // the wall stress takes momentum out
}

TEST_CASE("LES case keys: [les], [wall_model], wall_model and les_wall_patches, errors named",
          "[les_flow][case]") {
  const std::vector<std::string> patches{"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  const std::string boundary = R"(
[[flow.boundary]]
patch = "xmin"
type = "velocity_inlet"
velocity = [1, 0, 0]
[[flow.boundary]]
patch = "xmax"
type = "outlet"
[[flow.boundary]]
patch = "ymax"
type = "free_slip"
[[flow.boundary]]
patch = "zmin"
type = "free_slip"
[[flow.boundary]]
patch = "zmax"
type = "free_slip"
)";
  const auto read = [&](const std::string& text) {
    auto file = CaseFile::from_string(text, "case.toml");
    auto s = flow::read_flow_settings(file.root().table("flow"), patches);
    flow::read_les_settings(file.root(), s);
    file.check_no_unknown_keys();
    return s;
  };
  const auto message_of = [&](const std::string& text) -> std::string {
    try {
      read(text);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  {
    const auto s = read("[flow]\nkinematic_viscosity = 1e-5\nles_wall_patches = [\"ymin\"]\n" + boundary +
                        "[[flow.boundary]]\npatch = \"ymin\"\ntype = \"no_slip\"\nwall_model = \"spalding\"\n"
                        "[les]\nmodel = \"wale\"\n[wall_model]\nkappa = 0.4\nB = 5.5\n");
    REQUIRE(s.les.model);
    CHECK(s.les.model->name() == "wale");
    CHECK(s.les.wall_law.kappa() == 0.4);
    CHECK(s.les.wall_law.B() == 5.5);
    CHECK(s.boundary.at("ymin").wall_model == flow::BoundaryCondition::WallModel::spalding);
    CHECK(s.boundary.at("ymax").wall_model == flow::BoundaryCondition::WallModel::no_slip);
    CHECK(s.les.wall_patches == std::vector<std::string>{"ymin"});
  }
  {  // no [les]: no closure (today's laminar solver)
    const auto s = read("[flow]\n" + boundary + "[[flow.boundary]]\npatch = \"ymin\"\ntype = \"no_slip\"\n");
    CHECK(!s.les.model);
  }
  const std::string wall = "[[flow.boundary]]\npatch = \"ymin\"\ntype = \"no_slip\"\n";
  CHECK_THAT(message_of("[flow]\n" + boundary + wall + "[les]\nmodel = \"dynamic\"\n"),
             ContainsSubstring("case.toml") && ContainsSubstring("model"));
  CHECK_THAT(message_of("[flow]\n" + boundary + wall + "[les]\nmodel = \"wale\"\nvan_driest_a_plus = 26\n"),
             ContainsSubstring("van_driest_a_plus"));
  CHECK_THAT(message_of("[flow]\n" + boundary +
                        "[[flow.boundary]]\npatch = \"ymin\"\ntype = \"no_slip\"\n"
                        "wall_model = \"spaldin\"\n"),
             ContainsSubstring("wall_model") && ContainsSubstring("case.toml"));
  CHECK_THAT(message_of("[flow]\nles_wall_patches = [\"xmin\"]\n" + boundary + wall),
             ContainsSubstring("les_wall_patches") && ContainsSubstring("'xmin' is not a wall"));
  CHECK_THAT(message_of("[flow]\nles_wall_patches = [\"floor\"]\n" + boundary + wall),
             ContainsSubstring("les_wall_patches") && ContainsSubstring("'floor'"));
  CHECK_THAT(message_of("[flow]\n" + boundary + wall + "[wall_model]\nkappa = 2.0\n"),
             ContainsSubstring("kappa"));
  // A wall model on a free-slip patch: named.
  std::string slip_wm = boundary;
  slip_wm.replace(slip_wm.find("patch = \"ymax\"\ntype = \"free_slip\"\n"),
                  std::string("patch = \"ymax\"\ntype = \"free_slip\"\n").size(),
                  "patch = \"ymax\"\ntype = \"free_slip\"\nwall_model = \"spalding\"\n");
  CHECK_THAT(message_of("[flow]\n" + slip_wm + wall),
             ContainsSubstring("wall_model") && ContainsSubstring("free_slip"));
}

TEST_CASE("Van Driest on a periodic channel (folded mesh): nu_SGS = (C f_d Delta)^2 |S| node by node",
          "[les_flow][wall][periodic]") {
  // Couette flow between y = 0 (at rest) and y = H (moving at U), periodic in x and z: |S| = U / H,
  // u_tau = sqrt(nu U / H) on both walls, y+ = min(y, H - y) u_tau / nu, Delta = V^(1/3).
  const Real nu = 1e-3, U = 1.0, H = 1.0, C = 0.15;
  const Vec3 L(1.0, H, 0.6);
  const auto m = box(mesh::BoxElements::hexa, {6, 10, 4}, L);
  const auto folded =
      mesh::fold_periodic(m, mesh::build_dual_geometry(m),
                          {{"xmin", "xmax", Vec3(L[0], 0, 0)}, {"zmin", "zmax", Vec3(0, 0, L[2])}});
  const auto g = fv::make_geometry(folded);
  flow::FlowSettings s;
  s.kinematic_viscosity = nu;
  s.pressure.rtol = 1e-12;
  s.boundary["ymin"] = flow::BoundaryCondition::no_slip();
  s.boundary["ymax"] = flow::BoundaryCondition::moving_wall(Vec3(U, 0, 0));
  s.les.model = model_from("model = \"smagorinsky\"");
  flow::IncompressibleFlow solver(g, s);
  solver.set_wall_geometry(m, folded);
  auto st = solver.make_state([&](const Vec3& x) { return Vec3(U * x[1] / H, 0, 0); });
  solver.advance(st);
  const Real u_tau = std::sqrt(nu * U / H);
  const auto hs = host(solver.subgrid_viscosity());
  const auto vol = host(g.volume);
  Real err = 0, peak = 0;
  for (Index n = 0; n < g.num_nodes; ++n) {
    const Real y = folded.points[static_cast<std::size_t>(n)][1];
    const Real fd = les::van_driest_damping(std::min(y, H - y) * u_tau / nu);
    const Real expected = std::pow(C * fd * std::cbrt(vol(n)), 2) * U / H;
    err = vehaero::test::max_finite(err, std::abs(hs(n) - expected));
    peak = vehaero::test::max_finite(peak, expected);
    CHECK(std::abs(solver.friction_velocity()[static_cast<std::size_t>(n)] - u_tau) < 1e-12);
  }
  CHECK(peak > 0);
  CHECK(err < 1e-10 * peak);  // the least-squares gradient of the linear profile is exact
  REQUIRE_THROWS_WITH(solver.set_wall_geometry(m, mesh::build_dual_geometry(m)), ContainsSubstring("nodes"));
}

TEST_CASE("Spalding wall model in the log layer: the x-momentum lost in a step is the law's wall shear",
          "[les_flow][wall][periodic]") {
  // A uniform stream U over a wall-modelled floor under a free-slip lid, periodic in x and z, at
  // nu = 1e-5: the first off-wall node (y = h = 0.1) sits at y+ ~ 400, in the log layer. Convection
  // of the uniform field, diffusion (conservative edge fluxes) and the pressure (x-invariant by
  // periodicity, so no x-gradient) exchange no net x-momentum: the first (Euler) step loses
  // exactly dt rho u_tau^2 A_floor, u_tau = Spalding(U, h, nu).
  const Real nu = 1e-5, rho = 1.2, U = 2.0;
  const Vec3 L(1.0, 1.0, 0.5);
  const auto m = box(mesh::BoxElements::hexa, {5, 10, 3}, L);
  const auto folded =
      mesh::fold_periodic(m, mesh::build_dual_geometry(m),
                          {{"xmin", "xmax", Vec3(L[0], 0, 0)}, {"zmin", "zmax", Vec3(0, 0, L[2])}});
  const auto g = fv::make_geometry(folded);
  flow::FlowSettings s;
  s.density = rho;
  s.kinematic_viscosity = nu;
  s.pressure.rtol = 1e-12;
  s.time_step.mode = flow::TimeStepSettings::Mode::fixed;
  s.time_step.dt = 0.01;
  s.boundary["ymin"] = flow::BoundaryCondition::wall_modelled();
  s.boundary["ymax"] = flow::BoundaryCondition::free_slip();
  flow::IncompressibleFlow solver(g, s);
  solver.set_wall_geometry(m, folded);
  auto st = solver.make_state([&](const Vec3&) { return Vec3(U, 0, 0); });
  const auto momentum = [&] {
    const auto hu = host(st.velocity);
    const auto vol = host(g.volume);
    Real p = 0;
    for (Index n = 0; n < g.num_nodes; ++n) p += rho * vol(n) * hu(n, 0);
    return p;
  };
  const Real p0 = momentum();
  solver.advance(st);
  const Real lost = p0 - momentum();
  const Real u_tau = les::SpaldingLaw().friction_velocity(U, L[1] / 10, nu);
  const Real expected = s.time_step.dt * rho * u_tau * u_tau * L[0] * L[2];
  WARN("log-layer wall model: u_tau " << u_tau << ", y+ " << L[1] / 10 * u_tau / nu << ", momentum lost "
                                      << lost << ", expected " << expected);
  CHECK(L[1] / 10 * u_tau / nu > 100);  // really in the log layer
  CHECK(std::abs(lost - expected) < 1e-9 * expected);
}
