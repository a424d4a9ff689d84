// The readers of the apps' case files (flow::read_flow_case, coupler::read_crosswind_case,
// coupler::read_quasi_steady_case, with the vehicle parameter file and .tir they refer to), on top
// of what fuzz_case_file covers. Needs the whole library. Seeds: the examples' *.toml files.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/coupler/crosswind_case.hpp"
#include "vehaero/coupler/quasi_steady_case.hpp"
#include "vehaero/flow/flow_case.hpp"

namespace {

template <class Reader>
void attempt(Reader read) {
  try {
    read();
  } catch (const vehaero::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vehaero;
  const auto path = fuzz::write_input(data, size, "case", "case.toml");
  attempt([&] { (void)flow::read_flow_case(path); });
  attempt([&] { (void)coupler::read_crosswind_case(path); });
  attempt([&] { (void)coupler::read_quasi_steady_case(path); });
  return 0;
}
