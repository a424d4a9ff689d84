// Spalding's law and the friction velocity solver (les/wall_law.hpp).
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <vector>

#include "error_norms.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/les/wall_law.hpp"

using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinRel;
using vehaero::Error;
using vehaero::Real;
using vehaero::Vec3;
using vehaero::les::SpaldingLaw;

namespace {

// The law written out directly in long double: an evaluation independent of the library's series.
// Cancellation in the bracket at small u+ costs digits of the bracket only, whose weight there is
// ~1e-4 u+^3 of y+, so y+ is still good to ~1e-18.
long double spalding_y_plus(long double u_plus, long double kappa = 0.41L, long double B = 5.2L) {
  const long double x = kappa * u_plus;
  return u_plus + std::exp(-kappa * B) * (std::exp(x) - 1.0L - x - x * x / 2.0L - x * x * x / 6.0L);
}

std::vector<Real> log_spaced(Real lo, Real hi, int n) {
  std::vector<Real> v;
  for (int i = 0; i < n; ++i) v.push_back(lo * std::pow(hi / lo, static_cast<Real>(i) / (n - 1)));
  return v;
}

}  // namespace

TEST_CASE("Spalding law: y+(u+) matches the direct formula and u+(y+) inverts it", "[les][wall]") {
  const SpaldingLaw law;
  for (Real u_plus : log_spaced(1e-4, 60.0, 300)) {
    // 1e-14: the library sums the bracket as a series below kappa u+ = 2, the reference cancels in
    // long double; both are accurate to a few ulps of y+.
    CHECK_THAT(law.y_plus(u_plus), WithinRel(static_cast<Real>(spalding_y_plus(u_plus)), 1e-14));
    CHECK_THAT(law.u_plus(law.y_plus(u_plus)), WithinRel(u_plus, 1e-13));
    // Derivative against a central difference of the long-double law (truncation ~ h^2 y''' ).
    const long double h = 1e-6L * u_plus;
    const auto fd =
        static_cast<Real>((spalding_y_plus(u_plus + h) - spalding_y_plus(u_plus - h)) / (2.0L * h));
    CHECK_THAT(law.dy_plus_du_plus(u_plus), WithinRel(fd, 1e-8));
  }
  CHECK(law.u_plus(0.0) == 0.0);
}

TEST_CASE("friction velocity recovers u_tau from points of the law over y+ in [1e-3, 1e6]", "[les][wall]") {
  const SpaldingLaw law;
  const Real u_tau = 0.7, nu = 1.5e-5;
  int max_iterations = 0;
  // u+ from 1e-3 (y+ = 1e-3) to 38.95 (y+ ~ 1.0e6).
  for (Real u_plus : log_spaced(1e-3, 38.95, 400)) {
    const auto y_plus = static_cast<Real>(spalding_y_plus(u_plus));
    const Real U = u_plus * u_tau, y = y_plus * nu / u_tau;
    // 1e-12 as asked; the solver reaches ~1e-15 (the rounding of U and y is 1e-16).
    CHECK_THAT(law.friction_velocity(U, y, nu), WithinRel(u_tau, 1e-12));
    max_iterations = std::max(max_iterations, SpaldingLaw::last_iterations());
  }
  CHECK(spalding_y_plus(38.95L) > 1e6L);
  // Newton from the sublayer or log-law guess: a handful of steps, never the bisection's ~60.
  CHECK(max_iterations <= 12);
  // Last step's u_tau as the guess: converged in at most 2 steps (one to land, one to confirm).
  const Real U = 20.0 * u_tau, y = static_cast<Real>(spalding_y_plus(20.0L)) * nu / u_tau;
  const Real exact = law.friction_velocity(U, y, nu);
  CHECK_THAT(law.friction_velocity(U, y, nu, exact), WithinRel(u_tau, 1e-12));
  CHECK(SpaldingLaw::last_iterations() <= 2);
}

TEST_CASE("friction velocity: viscous-sublayer and log-region limits", "[les][wall]") {
  const SpaldingLaw law;
  const Real nu = 1.5e-5;
  // Sublayer: y+ = u+ + O(e^{-kappa B} (kappa u+)^4 / 24), a relative departure ~1.4e-4 u+^3 of y+,
  // so u_tau = sqrt(nu U / y) holds to ~1e-10 for u+ <= 1e-2.
  for (Real U : {1e-6, 1e-5, 1e-4}) {
    const Real y = 1e-5;
    const Real expected = std::sqrt(nu * U / y);
    REQUIRE(U / expected <= 1e-2);
    CHECK_THAT(law.friction_velocity(U, y, nu), WithinRel(expected, 1e-9));
    CHECK_THAT(vehaero::les::sublayer_friction_velocity(U, y, nu), WithinRel(expected, 1e-15));
  }
  // Log region: u_tau from U / u_tau = ln(y u_tau / nu) / kappa + B (fixed point, contracting since
  // d/du_tau of the right side is small). Spalding's law departs from the log law by
  // ~ (1 + x + x^2/2 + x^3/6) e^{-x} / kappa in u+ (x = kappa u+), below 2e-4 relative for y+ >= 1e4.
  for (Real U : {10.0, 25.0, 40.0}) {
    for (Real y : {0.5, 5.0}) {
      Real u_log = 1.0;
      for (int k = 0; k < 200; ++k) u_log = U / (std::log(y * u_log / nu) / 0.41 + 5.2);
      REQUIRE(y * u_log / nu >= 1e4);
      CHECK_THAT(law.friction_velocity(U, y, nu), WithinRel(u_log, 2e-4));
    }
  }
}

TEST_CASE("friction velocity: zero speed, tiny viscosity, huge y+, bad input", "[les][wall]") {
  const SpaldingLaw law;
  CHECK(law.friction_velocity(0.0, 0.1, 1.5e-5) == 0.0);
  // Re_y = 1e295: y+ ~ 1e293, u+ ~ 1650, exp(kappa u+) ~ 1e293, still finite; the result satisfies
  // the law (checked through y+ = y u_tau / nu against y+(u+)).
  for (Real nu : {1e-30, 1e-100, 1e-290}) {
    const Real U = 100.0, y = 1e3;
    const Real u_tau = law.friction_velocity(U, y, nu);
    REQUIRE(std::isfinite(u_tau));
    REQUIRE(u_tau > 0.0);
    CHECK_THAT(law.y_plus(U / u_tau), WithinRel(y * u_tau / nu, 1e-12));
  }
  CHECK_THROWS_AS(law.friction_velocity(1.0, 0.0, 1e-5), Error);
  CHECK_THROWS_AS(law.friction_velocity(1.0, 0.1, 0.0), Error);
  CHECK_THROWS_AS(law.friction_velocity(-1.0, 0.1, 1e-5), Error);
  CHECK_THROWS_AS(law.friction_velocity(std::nan(""), 0.1, 1e-5), Error);
  CHECK_THROWS_AS(SpaldingLaw(0.0, 5.2), Error);
}

TEST_CASE("wall shear stress: along -t, rho u_tau^2, monotone in U_t", "[les][wall]") {
  const SpaldingLaw law;
  const Real nu = 1.5e-5, rho = 1.2, y = 0.01;
  const Vec3 n(0.0, 0.0, 1.0);
  // Velocity with a normal part: only the tangential part (3, 4, 0), |U_t| = 5, counts.
  const auto shear = vehaero::les::wall_shear_stress(law, Vec3(3.0, 4.0, 2.0), n, y, nu, rho);
  const Real u_tau = law.friction_velocity(5.0, y, nu);
  CHECK_THAT(shear.friction_velocity, WithinRel(u_tau, 1e-15));
  CHECK_THAT(shear.stress.norm(), WithinRel(rho * u_tau * u_tau, 1e-14));
  CHECK_THAT(shear.stress.dot(Vec3(3.0, 4.0, 0.0) / 5.0), WithinRel(-rho * u_tau * u_tau, 1e-14));
  CHECK(std::abs(shear.stress.z()) == 0.0);
  // The sense of the normal does not matter; a purely normal velocity gives no stress.
  CHECK((vehaero::les::wall_shear_stress(law, Vec3(3.0, 4.0, 2.0), -n, y, nu, rho).stress - shear.stress)
            .norm() < 1e-15);
  CHECK(vehaero::les::wall_shear_stress(law, Vec3(0.0, 0.0, 2.0), n, y, nu, rho).stress.norm() == 0.0);

  // tau_w strictly increasing in U_t from the sublayer to the log region, decreasing in y at fixed U_t.
  Real previous = -1.0;
  for (Real U : log_spaced(1e-6, 100.0, 500)) {
    const Real tau = rho * std::pow(law.friction_velocity(U, y, nu), 2);
    CHECK(tau > previous);
    previous = tau;
  }
  previous = 1e300;
  for (Real yy : log_spaced(1e-6, 10.0, 200)) {
    const Real u = law.friction_velocity(10.0, yy, nu);
    CHECK(u < previous);
    previous = u;
  }
}

TEST_CASE("Spalding law constants from the case file", "[les][wall]") {
  auto cf =
      vehaero::CaseFile::from_string("[wall_model]\nkappa = 0.40\nB = 5.5\n[bad]\nkappa = 4.0\n", "w.toml");
  const auto law = SpaldingLaw::from_case(cf.root().table("wall_model"));
  CHECK(law.kappa() == 0.40);
  CHECK(law.B() == 5.5);
  try {
    (void)SpaldingLaw::from_case(cf.root().table("bad"));
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK_THAT(std::string(e.what()), ContainsSubstring("w.toml:5") && ContainsSubstring("bad.kappa"));
  }
}
