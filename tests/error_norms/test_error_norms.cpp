// The tests' error norms fail on NaN and Inf (std::max(err, NaN) returns err and would pass).
#include <algorithm>
#include <cmath>
#include <limits>

#include <catch2/catch_test_macros.hpp>

#include "error_norms.hpp"

using vehaero::test::max_finite;

TEST_CASE("max_finite: the maximum of finite samples, +Inf once one is NaN or infinite", "[support]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(std::max(0.5, nan) == 0.5);  // the trap this guards against
  CHECK(max_finite(0.5, 0.25) == 0.5);
  CHECK(max_finite(0.25, 0.5) == 0.5);
  CHECK(max_finite(-1.0, -2.0) == -1.0);
  CHECK(max_finite(0.5, nan) == inf);
  CHECK(max_finite(nan, 0.5) == inf);
  CHECK(max_finite(0.5, -inf) == inf);
  double err = 0;
  for (const double sample : {1e-3, nan, 2e-3}) err = max_finite(err, sample);
  CHECK_FALSE(err < 1.0);  // a NaN anywhere fails a bound, also when later samples are finite
  CHECK(max_finite({1e-3, 4e-3, 2e-3}) == 4e-3);
  CHECK(max_finite({-3.0, -2.0}) == -2.0);
  CHECK(max_finite({1e-3, nan, 2e-3}) == inf);
  CHECK(max_finite({nan, 1e-3}) == inf);
  CHECK(max_finite(0.5f, 0.75) == 0.75);  // mixed float/double: the common type
}
