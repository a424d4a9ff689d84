// The coefficient (yaw sweep) CSV reader and the least-squares fits made from it
// (aero/coefficient_table.hpp). Seeds: examples/crosswind_truck/*.csv.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "vehaero/aero/coefficient_table.hpp"
#include "vehaero/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vehaero;
  const auto path = fuzz::write_input(data, size, "csv", "coefficients.csv");
  try {
    const auto table = aero::AeroCoefficientTable::from_file(path);
    (void)table.evaluate(0.1);
  } catch (const Error&) {
  }
  return 0;
}
