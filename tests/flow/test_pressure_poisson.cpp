// The pressure Poisson solver: manufactured solutions (second-order convergence), both ways of
// handling a pure Neumann problem, the fixed-iteration mode and PETSc options.
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <cmath>

#include "../fv/fv_test_meshes.hpp"
#include "error_norms.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/flow/pressure_poisson.hpp"
#include "vehaero/fv/operators.hpp"

using namespace vehaero;
using flow::NeumannHandling;
using flow::PressurePoisson;
using flow::PressureSolverSettings;
using test::host;

namespace {

const Real kPi = 3.14159265358979323846;

std::vector<Index> boundary_nodes(const test::TestMesh& t) {
  std::vector<Index> nodes;
  for (Index n = 0; n < t.geom.num_nodes; ++n)
    if (t.on_boundary[static_cast<std::size_t>(n)]) nodes.push_back(n);
  return nodes;
}

// Right-hand side of K p = -int lap(p) dV with one-point (nodal) quadrature: V_i * f(x_i).
fv::ScalarField volume_times(const test::TestMesh& t, const std::function<Real(const Vec3&)>& f) {
  auto rhs = test::sample(t, f);
  auto hr = host(rhs);
  const auto hv = host(t.geom.volume);
  for (Index n = 0; n < t.geom.num_nodes; ++n) hr(n) *= hv(n);
  Kokkos::deep_copy(rhs, hr);
  return rhs;
}

}  // namespace

TEST_CASE("Dirichlet Poisson problem converges at second order on orthogonal meshes", "[flow][poisson]") {
  // p = sin(pi x) cos(pi y / 2) exp(z): -lap p = (5 pi^2 / 4 - 1) p; boundary values exact.
  auto exact = [](const Vec3& x) { return std::sin(kPi * x[0]) * std::cos(kPi * x[1] / 2) * std::exp(x[2]); };
  const Real factor = 5 * kPi * kPi / 4 - 1;
  const Real grading = GENERATE(1.0, 2.0);
  CAPTURE(grading);
  std::vector<Real> errors;
  for (Index n : {8, 16, 32}) {
    mesh::BoxSpec spec;
    spec.cells = {n, n, n};
    spec.grading = {grading, 1.0, 1.0 / grading};
    test::TestMesh t;
    t.mesh = mesh::make_box(spec);
    t.geom = fv::make_geometry(t.mesh.points, mesh::build_dual_geometry(t.mesh));
    t.on_boundary.assign(static_cast<std::size_t>(t.mesh.num_nodes()), false);
    for (int p = 0; p < t.geom.num_patches(); ++p) {
      const auto hb = host(t.geom.boundary_node);
      for (Index b = t.geom.patch_begin(p); b < t.geom.patch_end(p); ++b)
        t.on_boundary[static_cast<std::size_t>(hb(b))] = true;
    }
    PressureSolverSettings settings;
    settings.rtol = 1e-12;
    PressurePoisson solver(t.geom, boundary_nodes(t), settings);
    const auto rhs = volume_times(t, [&](const Vec3& x) { return factor * exact(x); });
    auto p = fv::make_scalar("p", t.geom.num_nodes);
    {
      // Boundary values in, zero elsewhere as the initial guess.
      auto hp = host(p);
      for (Index k = 0; k < t.geom.num_nodes; ++k)
        if (t.on_boundary[static_cast<std::size_t>(k)])
          hp(k) = exact(t.mesh.points[static_cast<std::size_t>(k)]);
      Kokkos::deep_copy(p, hp);
    }
    const auto report = solver.solve(rhs, p);
    CHECK(report.converged);
    CHECK(report.relative_residual < 1e-11);
    const auto hp = host(p);
    Real err = 0;
    for (Index k = 0; k < t.geom.num_nodes; ++k)
      err =
          vehaero::test::max_finite(err, std::abs(hp(k) - exact(t.mesh.points[static_cast<std::size_t>(k)])));
    errors.push_back(err);
  }
  CAPTURE(errors[0], errors[1], errors[2]);
  // Observed order between the two finer meshes (the coarsest is pre-asymptotic).
  CHECK(std::log2(errors[1] / errors[2]) > 1.8);
}

TEST_CASE("pure Neumann Poisson problem: null space and reference node", "[flow][poisson]") {
  // p = cos(pi x) cos(pi y) cos(pi z): zero normal derivative on every side of the unit box.
  auto exact = [](const Vec3& x) {
    return std::cos(kPi * x[0]) * std::cos(kPi * x[1]) * std::cos(kPi * x[2]);
  };
  const auto handling = GENERATE(NeumannHandling::null_space, NeumannHandling::reference_node);
  CAPTURE(static_cast<int>(handling));
  std::vector<Real> errors;
  for (Index n : {8, 16}) {
    const auto t = test::make_test_box(mesh::BoxElements::hexa, n, 0.0);
    PressureSolverSettings settings;
    settings.rtol = 1e-12;
    PressurePoisson solver(t.geom, {}, settings, handling);
    CHECK(solver.fixed_nodes().size() == (handling == NeumannHandling::reference_node ? 1u : 0u));
    const auto rhs = volume_times(t, [&](const Vec3& x) { return 3 * kPi * kPi * exact(x); });
    auto p = fv::make_scalar("p", t.geom.num_nodes);
    if (handling == NeumannHandling::reference_node) {
      auto hp = host(p);
      hp(0) = exact(t.mesh.points[0]);  // the pinned node takes the exact value
      Kokkos::deep_copy(p, hp);
    }
    const auto report = solver.solve(rhs, p);
    CHECK(report.converged);
    // The solution is defined up to a constant: compare after matching the mean.
    const auto hp = host(p);
    Real mean_num = 0, mean_exact = 0;
    for (Index k = 0; k < t.geom.num_nodes; ++k) {
      mean_num += hp(k);
      mean_exact += exact(t.mesh.points[static_cast<std::size_t>(k)]);
    }
    const Real shift = (mean_exact - mean_num) / t.geom.num_nodes;
    Real err = 0;
    for (Index k = 0; k < t.geom.num_nodes; ++k)
      err = vehaero::test::max_finite(
          err, std::abs(hp(k) + shift - exact(t.mesh.points[static_cast<std::size_t>(k)])));
    errors.push_back(err);
  }
  CAPTURE(errors[0], errors[1]);
  // Second order: halving h divides the error by about 4 (>= 3.4 accepts pre-asymptotic drift).
  CHECK(errors[0] / errors[1] > 3.4);
}

TEST_CASE("fixed-iteration mode does exactly N iterations", "[flow][poisson]") {
  const auto t = test::make_test_box(mesh::BoxElements::tetra, 8, 0.2);
  PressureSolverSettings settings;
  settings.mode = PressureSolverSettings::Mode::fixed_iterations;
  settings.iterations = 7;
  PressurePoisson solver(t.geom, {}, settings);
  const auto rhs = volume_times(t, [](const Vec3& x) { return std::cos(kPi * x[0]); });
  auto p = fv::make_scalar("p", t.geom.num_nodes);
  const auto report = solver.solve(rhs, p);
  CHECK(report.iterations == 7);
  CHECK(report.converged);
  // Seven ICCG iterations reduce but do not eliminate the residual: the mode really stops early.
  CHECK(report.relative_residual < 1.0);
  CHECK(report.relative_residual > 1e-8);
  // Each further solve starts from the last result and continues to converge.
  const auto again = solver.solve(rhs, p);
  CHECK(again.iterations == 7);
  CHECK(again.relative_residual < report.relative_residual);
}

TEST_CASE("PETSc options reach the pressure solver through its prefix", "[flow][poisson]") {
  const auto t = test::make_test_box(mesh::BoxElements::hexa, 6, 0.1);
  PressureSolverSettings settings;
  settings.options_prefix = "ptest_";
  settings.petsc_options = "-ptest_ksp_max_it 3";
  settings.rtol = 1e-12;
  PressurePoisson solver(t.geom, {0}, settings);
  const auto rhs = volume_times(t, [](const Vec3& x) { return x[0] - 0.5; });
  auto p = fv::make_scalar("p", t.geom.num_nodes);
  const auto report = solver.solve(rhs, p);
  CHECK(report.iterations == 3);
  CHECK_FALSE(report.converged);

  settings.mode = PressureSolverSettings::Mode::fixed_iterations;
  settings.iterations = 0;
  CHECK_THROWS_AS(PressurePoisson(t.geom, {}, settings), vehaero::Error);
}

TEST_CASE("re-assembly after the nodes move", "[flow][poisson]") {
  auto t = test::make_test_box(mesh::BoxElements::hexa, 6, 0.0);
  PressureSolverSettings settings;
  settings.rtol = 1e-12;
  PressurePoisson solver(t.geom, {0}, settings);
  // Stretch the box to twice its length in x: the same node numbering, new geometry.
  auto moved = t.mesh;
  for (auto& x : moved.points) x[0] *= 2;
  const auto g2 = fv::make_geometry(moved.points, mesh::build_dual_geometry(moved));
  solver.assemble(g2);
  // K applied to a linear field in x gives zero at interior nodes; solving K p = K p_lin must
  // return p_lin: build the right-hand side from the operator itself on the moved geometry.
  auto plin = fv::make_scalar("plin", g2.num_nodes);
  auto hpl = host(plin);
  for (Index n = 0; n < g2.num_nodes; ++n) hpl(n) = moved.points[static_cast<std::size_t>(n)][0];
  Kokkos::deep_copy(plin, hpl);
  auto lap = fv::make_scalar("lap", g2.num_nodes);
  auto gamma = fv::make_scalar("gamma", g2.num_nodes);
  Kokkos::deep_copy(gamma, 1.0);
  auto zero = fv::make_vector("zero", g2.num_nodes);
  fv::laplacian(g2, gamma, plin, zero, lap);  // compact part only = -K p
  auto hl = host(lap);
  for (Index n = 0; n < g2.num_nodes; ++n) hl(n) = -hl(n);
  Kokkos::deep_copy(lap, hl);
  auto p = fv::make_scalar("p", g2.num_nodes);
  auto hp = host(p);
  hp(0) = hpl(0);
  Kokkos::deep_copy(p, hp);
  solver.solve(lap, p);
  hp = host(p);
  Real err = 0;
  for (Index n = 0; n < g2.num_nodes; ++n) err = vehaero::test::max_finite(err, std::abs(hp(n) - hpl(n)));
  CHECK(err < 1e-9);
}

TEST_CASE("every preconditioner solves to the tolerance, and says what it runs", "[flow][poisson]") {
  using P = PressureSolverSettings::Preconditioner;
  const auto which = GENERATE(P::icc, P::gamg, P::boomeramg);
  const auto elements = GENERATE(mesh::BoxElements::hexa, mesh::BoxElements::tetra);
  CAPTURE(flow::name(which), mesh::name(elements));
  const auto t = test::make_test_box(elements, 10, 0.2);
  PressureSolverSettings settings;
  settings.preconditioner = which;
  settings.rtol = 1e-9;
  // The options prefix is per preconditioner so that the defaults one sets cannot reach another.
  settings.options_prefix = std::string("pc_") + flow::name(which) + "_";
  PressurePoisson solver(t.geom, boundary_nodes(t), settings);
  const std::string expected = which == P::icc    ? "cg + icc"
                               : which == P::gamg ? "cg + gamg"
                                                  : "cg + hypre boomeramg";
  CHECK(solver.describe() == expected);
  const auto rhs = volume_times(t, [](const Vec3& x) { return std::sin(kPi * x[0]) + x[1] * x[2]; });
  auto p = fv::make_scalar("p", t.geom.num_nodes);
  const auto report = solver.solve(rhs, p);
  CAPTURE(report.iterations, report.relative_residual);
  CHECK(report.converged);
  // The true residual: CG's test is on the unpreconditioned residual, so it holds up to round-off.
  CHECK(report.relative_residual <= 1.0001e-9);
  // The multigrids need far fewer iterations than ICC(0) on the same problem.
  if (which != P::icc) CHECK(report.iterations <= 15);
}

TEST_CASE("automatic preconditioner: ICC for the paper's fixed iterations, the measured best otherwise",
          "[flow][poisson]") {
  using P = PressureSolverSettings::Preconditioner;
  PressureSolverSettings s;
  s.mode = PressureSolverSettings::Mode::fixed_iterations;
  CHECK(flow::resolved_preconditioner(s, 6) == P::icc);
  s.mode = PressureSolverSettings::Mode::relative_tolerance;
  CHECK(flow::resolved_preconditioner(s, 6) == P::boomeramg);
  CHECK(flow::resolved_preconditioner(s, 14) == P::gamg);
  s.preconditioner = P::gamg;
  CHECK(flow::resolved_preconditioner(s, 6) == P::gamg);
  // What the solver counts: a hexahedral box has at most 6 couplings per row (fewer at the
  // boundary), a Kuhn-tetrahedral one 14 inside; 16^3 cells: 2 x 31 024 edges / 4 913 nodes = 12.6.
  for (const auto elements : {mesh::BoxElements::hexa, mesh::BoxElements::tetra}) {
    const auto t = test::make_test_box(elements, 16, 0.0);
    PressureSolverSettings a;
    a.options_prefix = std::string("auto_") + std::string(mesh::name(elements)) + "_";
    PressurePoisson solver(t.geom, {0}, a);
    CAPTURE(mesh::name(elements), solver.couplings_per_row());
    if (elements == mesh::BoxElements::hexa) {
      CHECK(solver.couplings_per_row() <= 6);
      CHECK(solver.preconditioner() == P::boomeramg);
      CHECK(solver.describe() == "cg + hypre boomeramg");
    } else {
      CHECK(solver.couplings_per_row() == 2.0 * 31024 / 4913);  // exact: an integer ratio
      CHECK(solver.preconditioner() == P::gamg);
      CHECK(solver.describe() == "cg + gamg");
    }
  }
}

TEST_CASE("a re-assembled matrix keeps the preconditioner until CG slows down", "[flow][poisson]") {
  using P = PressureSolverSettings::Preconditioner;
  const auto which = GENERATE(P::icc, P::gamg, P::boomeramg);
  CAPTURE(flow::name(which));
  const auto t = test::make_test_box(mesh::BoxElements::hexa, 8, 0.1);
  auto moved_by = [&](Real stretch) {
    auto m = t.mesh;
    for (auto& x : m.points) x[0] *= stretch;
    return fv::make_geometry(m.points, mesh::build_dual_geometry(m));
  };
  const auto rhs = volume_times(t, [](const Vec3& x) { return std::cos(kPi * x[0]) * x[1]; });
  PressureSolverSettings settings;
  settings.preconditioner = which;
  settings.rtol = 1e-10;
  settings.options_prefix = std::string("reuse_") + flow::name(which) + "_";
  const auto fixed = boundary_nodes(t);
  SECTION("kept across small moves, solves still to the tolerance") {
    PressurePoisson solver(t.geom, fixed, settings);
    auto p = fv::make_scalar("p", t.geom.num_nodes);
    const int first = solver.solve(rhs, p).iterations;
    const auto g1 = moved_by(1.01);
    for (int k = 0; k < 3; ++k) {
      solver.assemble(g1);
      Kokkos::deep_copy(p, 0.0);
      const auto r = solver.solve(rhs, p);
      CAPTURE(k, first, r.iterations);
      CHECK(r.converged);
      CHECK(r.relative_residual <= 1.0001e-10);
      CHECK(r.iterations <= 1.5 * first + 2);
    }
    CHECK(solver.preconditioner_use().builds == 1);
    CHECK(solver.preconditioner_use().reuses == 3);
  }
  SECTION("rebuilt after a solve that needed more iterations than the ratio allows") {
    settings.rebuild_iteration_ratio = 0;  // any solve after the first asks for a rebuild (> 0 x + 2)
    PressurePoisson solver(t.geom, fixed, settings);
    auto p = fv::make_scalar("p", t.geom.num_nodes);
    solver.solve(rhs, p);  // the reference count
    const auto g1 = moved_by(1.01);
    solver.assemble(g1);  // kept
    Kokkos::deep_copy(p, 0.0);
    REQUIRE(solver.solve(rhs, p).iterations > 2);  // asks for a rebuild
    solver.assemble(g1);                           // rebuilt
    CHECK(solver.preconditioner_use().builds == 2);
    CHECK(solver.preconditioner_use().reuses == 1);
  }
  SECTION("without re-use, and in fixed-iteration mode, every assembly builds it") {
    for (const bool fixed_mode : {false, true}) {
      CAPTURE(fixed_mode);
      auto s = settings;
      s.reuse_preconditioner = fixed_mode;  // fixed-iteration mode builds it even when re-use is on
      if (fixed_mode) {
        s.mode = PressureSolverSettings::Mode::fixed_iterations;
        s.preconditioner = P::icc;
      }
      PressurePoisson solver(t.geom, fixed, s);
      const auto g1 = moved_by(1.01);
      solver.assemble(g1);
      solver.assemble(g1);
      CHECK(solver.preconditioner_use().builds == 3);
      CHECK(solver.preconditioner_use().reuses == 0);
    }
  }
}
