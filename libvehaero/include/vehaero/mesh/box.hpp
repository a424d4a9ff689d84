#pragma once
// Canonical box meshes for tests and simple cases: an axis-aligned box of nx x ny x nz cells,
// optionally graded, made of hexahedra, or of conforming tetrahedra, prisms or a mix of all four
// element types. Boundary patches are xmin xmax ymin ymax zmin zmax (patch indices 0..5).
#include <array>
#include <cstdint>
#include <string_view>

#include "vehaero/core/types.hpp"
#include "vehaero/mesh/mesh.hpp"

namespace vehaero::mesh {

enum class BoxElements : std::uint8_t {
  hexa,   ///< one hexa8 per cell
  tetra,  ///< six tetra4 per cell (Kuhn split along the cell diagonal; conforming)
  prism,  ///< two prism6 per cell, axis along z, split by the diagonal (i, j) - (i+1, j+1)
  /// six pyramid5 per cell, one on each cell face, apex at an extra node in the cell centre
  pyramid,
  /// Slabs along x: hexahedra in the first quarter of the cells, prisms in the second, pyramids
  /// (six per cell, apex at an extra node in the cell centre) in the third and tetrahedra (Kuhn)
  /// in the last; the pyramid on the face towards the tetrahedra is split into two tetrahedra, so
  /// all interfaces are conforming. Needs nx >= 4.
  mixed,
};

/// All BoxElements, and the names case files use for them ("hexa", "tetra", "prism", "pyramid",
/// "mixed").
inline constexpr BoxElements kAllBoxElements[] = {BoxElements::hexa, BoxElements::tetra, BoxElements::prism,
                                                  BoxElements::pyramid, BoxElements::mixed};
std::string_view name(BoxElements elements);

struct BoxSpec {
  std::array<Index, 3> cells{4, 4, 4};  ///< cells along x, y, z (each >= 1)
  Vec3 lengths{1.0, 1.0, 1.0};          ///< edge lengths of the box (each > 0)
  Vec3 origin{0.0, 0.0, 0.0};           ///< corner with the smallest coordinates
  /// Per axis, size of the last cell over size of the first (geometric progression); 1 = uniform.
  std::array<Real, 3> grading{1.0, 1.0, 1.0};
  BoxElements elements = BoxElements::hexa;
  /// Per axis, > 0: the cells cluster at both ends of the axis, symmetrically (tanh stretching,
  /// see clustered_axis), the first and the last cell of this size, for the two walls of a
  /// channel; 0 = not clustered (grading applies). Excludes grading != 1 on the same axis.
  std::array<Real, 3> end_cell_size{0.0, 0.0, 0.0};
};

/// The box mesh of `spec`. Lattice node (i, j, k) has index i + (nx + 1) (j + (ny + 1) k); the
/// mixed layout appends its cell-centre nodes after the lattice. Boundary faces are the element
/// faces on the box's sides, oriented outward. Throws vehaero::Error on an invalid spec.
Mesh make_box(const BoxSpec& spec);

/// Node coordinates of a graded axis: n + 1 values from origin to origin + length, cell sizes in
/// geometric progression with last / first = grading.
std::vector<Real> graded_axis(Index n, Real origin, Real length, Real grading);

/// Node coordinates of an axis clustered symmetrically at both ends: n + 1 values from origin to
/// origin + length, s_i = (L / 2) (1 + tanh(g (2i / n - 1)) / tanh g), with the stretching g > 0
/// solved (to round-off) so that the first and the last cell are `end_cell` long. Needs n >= 3
/// and 0 < end_cell < length / n (a uniform axis has end_cell = length / n). The second half is
/// the mirror image of the first, so the axis is symmetric to round-off.
std::vector<Real> clustered_axis(Index n, Real origin, Real length, Real end_cell);

/// Moves every node that is on no boundary face by a random vector with components uniform in
/// [-fraction h, fraction h], h = the shortest edge at that node (computed before any node moves).
/// Reproducible for a given seed on every platform (own generator, not <random>'s distributions).
/// fraction <= 0.25 keeps a hexahedral box valid; check with check_mesh() after larger values.
void perturb_interior_nodes(Mesh& mesh, Real fraction, std::uint64_t seed);

}  // namespace vehaero::mesh
