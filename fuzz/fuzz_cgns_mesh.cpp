// The CGNS mesh reader (io/cgns.hpp) on mutated files. Seeds: the files of fuzz_make_cgns_seeds
// (box meshes of every element type, single-type and MIXED sections, with their patches).
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/io/cgns.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vehaero;
  const auto path = fuzz::write_input(data, size, "cgns", "mesh.cgns");
  try {
    const mesh::Mesh m = io::read_cgns_mesh(path);
    (void)m;
  } catch (const Error&) {
  }
  return 0;
}
