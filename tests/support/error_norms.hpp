#pragma once
// Error norms for the tests that fail on NaN and Inf. std::max(err, NaN) returns err, so a maximum
// accumulated with std::max passes on a field full of NaN; these make a non-finite sample infinite.
#include <cmath>
#include <initializer_list>
#include <limits>
#include <type_traits>

namespace vehaero::test {

/// The larger of a running maximum and a new sample; +Inf once any sample (or the maximum so far) is
/// NaN or infinite, so that `max < tolerance` fails.
template <class A, class B>
std::common_type_t<A, B> max_finite(A so_far, B sample) {
  using T = std::common_type_t<A, B>;
  static_assert(std::is_floating_point_v<T>, "max_finite is for floating-point error norms");
  if (!std::isfinite(so_far) || !std::isfinite(sample)) return std::numeric_limits<T>::infinity();
  return so_far < sample ? T(sample) : T(so_far);
}

/// The largest of several samples, +Inf if any of them is NaN or infinite.
template <class T>
T max_finite(std::initializer_list<T> samples) {
  static_assert(std::is_floating_point_v<T>, "max_finite is for floating-point error norms");
  T m = *samples.begin();  // an empty list does not compile into a call: {} has no type
  if (!std::isfinite(m)) return std::numeric_limits<T>::infinity();
  for (const T s : samples) m = max_finite(m, s);
  return m;
}

}  // namespace vehaero::test
