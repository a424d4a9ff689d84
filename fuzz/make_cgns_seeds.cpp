// Writes seed files for fuzz_cgns_mesh: small box meshes of each element type (one section of a
// type) and the mixed box (a MIXED section), with their six patches.
//   fuzz_make_cgns_seeds DIR
#include <cstdio>
#include <string>

#include "vehaero/io/cgns.hpp"
#include "vehaero/mesh/box.hpp"

int main(int argc, char** argv) {
  using namespace vehaero;
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_cgns_seeds DIR\n");
    return 1;
  }
  const std::string dir = argv[1];
  for (const auto elements : mesh::kAllBoxElements) {
    mesh::BoxSpec spec;
    spec.cells = {elements == mesh::BoxElements::mixed ? 4 : 2, 2, 1};
    spec.elements = elements;
    io::write_cgns_mesh(dir + "/box_" + std::string(mesh::name(elements)) + ".cgns", mesh::make_box(spec));
  }
  return 0;
}
