// The .tir reader and the Magic Formula parameters taken from it (tyre/tir_file.hpp,
// tyre/magic_formula.hpp). Seeds: examples/tyres/*.tir.
#include <cstddef>
#include <cstdint>
#include <string>

#include "vehaero/core/error.hpp"
#include "vehaero/tyre/magic_formula.hpp"
#include "vehaero/tyre/tir_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vehaero;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    tyre::TirFile file = tyre::TirFile::parse(text, "fuzz.tir");
    const auto tyre = tyre::MagicFormulaTyre::from_parameters(std::move(file));
    (void)tyre;
  } catch (const Error&) {
    // a bad file, reported with its name: the expected answer
  }
  return 0;
}
