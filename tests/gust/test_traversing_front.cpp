// The gust front on the windward side wall over time, read off the boundary function itself: in the
// inertial frame with the vehicle at rest it stays put; in the vehicle's non-inertial frame it moves
// downstream (towards -x) at the vehicle speed, also when the vehicle decelerates.
#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <memory>

#include "error_message.hpp"
#include "error_norms.hpp"
#include "vehaero/aero/traversing_gust.hpp"

using namespace vehaero;
using namespace vehaero::aero;
using Catch::Approx;

namespace {

constexpr Real kSpeed = 25.1;
constexpr Real kWallY = -63.0;  // the truck duct's windward wall (any y gives the same answer)

std::shared_ptr<const GustShape> paper_gust(Real ramp) {
  CrosswindProfile::Parameters p;
  p.start_X = 120;  // the front: upstream edge, half strength there when ramped
  p.length = 50;
  p.max_speed = kSpeed;
  p.ramp_length = ramp;
  return std::make_shared<StepGust>(CrosswindProfile(p));
}

// The fluid-frame x of the wall point where the lateral velocity of u first reaches `level` (the
// front), by bisection down to adjacent doubles between x_lo (calm) and x_hi (inside the gust): a
// bracket 60 m wide around `guess`, which only has to be within 20 m of the front (the region is 50 m).
Real front_x(const EarthAirVelocity& u, Real t, Real level, Real guess) {
  Real x_lo = guess - 40, x_hi = guess + 20;
  const auto windy = [&](Real x) { return u(Vec3(x, kWallY, 0.5), t).y() >= level; };
  REQUIRE(!windy(x_lo));
  REQUIRE(windy(x_hi));
  for (int k = 0; k < 200; ++k) {
    const Real mid = 0.5 * (x_lo + x_hi);
    if (mid <= x_lo || mid >= x_hi) break;
    (windy(mid) ? x_hi : x_lo) = mid;
  }
  return 0.5 * (x_lo + x_hi);
}

}  // namespace

TEST_CASE("traversing gust: inertial frame, vehicle at rest: the front stays put", "[gust]") {
  const Vec3 cg(37.0, -0.4, 0.0);
  for (Real ramp : {0.0, 8.0}) {
    const auto u = gust_inlet_velocity(paper_gust(ramp), [cg](Real) { return cg; });
    const Real level = ramp > 0 ? 0.5 * kSpeed : kSpeed;  // half strength at the ramp's centre
    for (Real t : {0.0, 0.3, 1.0, 2.5, 7.0}) {
      const Real xf = front_x(u, t, level, 120.0 - cg.x() + 7);
      INFO("ramp " << ramp << " t " << t << ": x_f - (X_front - X_cg) = " << xf - (120.0 - cg.x()) << " m");
      CHECK(std::abs(xf - (120.0 - cg.x())) <= 1e-12);
    }
    // The air is still outside the gust and blows purely laterally inside it (earth frame).
    CHECK(u(Vec3(0, kWallY, 0), 1.0) == Vec3::Zero());
    CHECK(u(Vec3(120 - cg.x() + 10, kWallY, 0), 1.0) == Vec3(0, kSpeed, 0));
  }
}

TEST_CASE("traversing gust: non-inertial frame at 25.1 m/s: the front moves downstream at 25.1 m/s",
          "[gust]") {
  const Real X0 = -10.0;
  auto frame = std::make_shared<KinematicFrame>(0.0, Vec3(X0, 0, 0), Vec3(kSpeed, 0, 0), Vec3::Zero());
  for (Real ramp : {0.0, 8.0}) {
    const auto u = gust_inlet_velocity(paper_gust(ramp), path_of(frame));
    const Real level = ramp > 0 ? 0.5 * kSpeed : kSpeed;
    // The guess is off by 7 m and by 1 % of the distance travelled.
    const auto xf = [&](Real t) { return front_x(u, t, level, 127.0 - 0.99 * (X0 + kSpeed * t)); };
    Real worst = 0;
    for (Real t : {0.0, 0.25, 1.0, 2.0, 3.7, 5.0}) {
      const Real exact = 120.0 - (X0 + kSpeed * t);  // X_front - X_cg(t)
      worst = vehaero::test::max_finite(worst, std::abs(xf(t) - exact));
    }
    INFO("ramp " << ramp << ": worst |x_f - (X_front - X_cg)| = " << worst << " m");
    // Measured: 2.8e-14 m (sharp step) and 1.4e-14 m (ramped): the ulp of X_cg + x near 100 m.
    CHECK(worst <= 1e-12);
    // The speed by central differences: the front runs towards -x at the vehicle speed.
    const Real h = 0.1;
    for (Real t : {0.5, 2.0, 4.5}) {
      const Real speed = (xf(t + h) - xf(t - h)) / (2 * h);
      INFO("t " << t << ": front speed + 25.1 = " << speed + kSpeed << " m/s");
      CHECK(std::abs(speed + kSpeed) <= 1e-10 * kSpeed);
    }
  }
}

TEST_CASE("traversing gust: a decelerating vehicle: the front moves at the vehicle speed at each time",
          "[gust]") {
  // Braking at 3 m/s^2 from 25.1 m/s: X_cg = X0 + 25.1 t - 1.5 t^2, V = 25.1 - 3 t.
  const Real X0 = 5.0, a = -3.0;
  auto frame = std::make_shared<KinematicFrame>(0.0, Vec3(X0, 1.0, 0), Vec3(kSpeed, 0.2, 0), Vec3(a, 0, 0));
  const auto u = gust_inlet_velocity(paper_gust(0.0), path_of(frame));
  const auto xf = [&](Real t) { return front_x(u, t, kSpeed, 127.0 - 0.99 * frame->position(t).x()); };
  const Real h = 0.05;
  for (Real t : {0.0, 1.0, 2.5, 4.0, 6.0}) {
    const Real V = kSpeed + a * t;
    CHECK(frame->velocity(t).x() == Approx(V).epsilon(1e-15));
    CHECK(std::abs(xf(t) - (120.0 - (X0 + kSpeed * t + 0.5 * a * t * t))) <= 1e-12);
    // Central differences are exact for the quadratic path: only the bisection's round-off remains
    // (measured |speed + V| <= 2.2e-13 m/s, here and at constant speed).
    const Real speed = (xf(t + h) - xf(t - h)) / (2 * h);
    INFO("t " << t << " V " << V << ": front speed + V = " << speed + V << " m/s");
    CHECK(std::abs(speed + V) <= 1e-10 * kSpeed);
  }
  // A later set_state() (the next coupled step) moves the gust with it: the path is shared.
  frame->set_state(6.0, Vec3(50.0, 0, 0), Vec3(7.1, 0, 0), Vec3::Zero());
  CHECK(std::abs(xf(6.0) - 70.0) <= 1e-12);
  CHECK(std::abs(xf(7.0) - (70.0 - 7.1)) <= 1e-12);
}

TEST_CASE("traversing gust: the boundary function refuses a missing gust or path", "[gust]") {
  CHECK_THROWS_AS(gust_inlet_velocity(nullptr, [](Real) { return Vec3::Zero(); }), vehaero::Error);
  CHECK_THROWS_AS(gust_inlet_velocity(paper_gust(0), CgPath{}), vehaero::Error);
  CHECK_THROWS_AS(path_of(nullptr), vehaero::Error);
}
