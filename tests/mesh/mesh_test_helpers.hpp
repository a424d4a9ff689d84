#pragma once
// Helpers shared by the mesh tests.
#include <algorithm>
#include <string>
#include <vector>

#include "error_norms.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/dual_geometry.hpp"

namespace vehaero::mesh::test {

inline std::string kind_name(BoxElements k) {
  return std::string(name(k));
}

/// Largest |sum of outward area vectors| / (sum of their magnitudes) over all dual cells.
inline Real worst_closure(const DualGeometry& dual) {
  std::vector<Real> scale;
  const std::vector<Vec3> sum = dual_cell_closure(dual, &scale);
  Real worst = 0.0;
  for (Index i = 0; i < dual.num_nodes(); ++i)
    worst = vehaero::test::max_finite(worst, sum[i].norm() / scale[i]);
  return worst;
}

/// Nodes on no boundary face.
inline std::vector<char> interior_nodes(const Mesh& mesh) {
  std::vector<char> interior(mesh.num_nodes(), 1);
  for (Index v : mesh.face_nodes) interior[v] = 0;
  return interior;
}

/// A box that is not a cube, off the origin, graded on two axes.
inline BoxSpec test_box(BoxElements kind) {
  BoxSpec spec;
  spec.cells = {5, 4, 3};
  spec.lengths = Vec3(2.0, 1.5, 0.7);
  spec.origin = Vec3(-1.0, 0.25, 3.0);
  spec.grading = {1.0, 2.0, 0.5};
  spec.elements = kind;
  return spec;
}

}  // namespace vehaero::mesh::test
