#include "vehaero/mesh/box.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>  // cross products

#include "vehaero/core/error.hpp"

namespace vehaero::mesh {

std::string_view name(BoxElements elements) {
  switch (elements) {
    case BoxElements::hexa:
      return "hexa";
    case BoxElements::tetra:
      return "tetra";
    case BoxElements::prism:
      return "prism";
    case BoxElements::pyramid:
      return "pyramid";
    case BoxElements::mixed:
      return "mixed";
  }
  return "unknown";
}

namespace {

// Local corners of a hexa8 cell (CGNS order) as offsets (dx, dy, dz).
constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                               {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

int corner_index(int dx, int dy, int dz) {
  static constexpr int in_layer[2][2] = {{0, 3}, {1, 2}};  // [dx][dy]
  return 4 * dz + in_layer[dx][dy];
}

Real det3(const int a[3], const int b[3], const int c[3]) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

/// The six Kuhn tetrahedra of the unit cell: (0,0,0) -> +e_a -> +e_b -> (1,1,1) for every
/// permutation (a, b, c) of the axes. Every cell face is cut by the diagonal from its corner with
/// the smallest coordinates to the opposite one, so neighbouring cells conform.
std::array<std::array<int, 4>, 6> kuhn_tets() {
  std::array<std::array<int, 4>, 6> tets{};
  int perm[3] = {0, 1, 2};
  int t = 0;
  do {
    int p[3] = {0, 0, 0};
    std::array<int, 4> tet{};
    tet[0] = corner_index(0, 0, 0);
    p[perm[0]] = 1;
    tet[1] = corner_index(p[0], p[1], p[2]);
    p[perm[1]] = 1;
    tet[2] = corner_index(p[0], p[1], p[2]);
    tet[3] = corner_index(1, 1, 1);
    // Positive volume: det(x1 - x0, x2 - x0, x3 - x0) > 0 (x0 is the origin here).
    if (det3(kCorner[tet[1]], kCorner[tet[2]], kCorner[tet[3]]) < 0) std::swap(tet[1], tet[2]);
    tets[t++] = tet;
  } while (std::next_permutation(perm, perm + 3));
  return tets;
}

inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
/// Uniform in [0, 1) with 53 random bits.
inline Real uniform01(std::uint64_t& state) {
  return static_cast<Real>(splitmix64(state) >> 11) * 0x1.0p-53;
}

}  // namespace

std::vector<Real> graded_axis(Index n, Real origin, Real length, Real grading) {
  require(n >= 1, "box: need at least one cell along each axis, got {}", n);
  require(std::isfinite(length) && length > 0, "box: lengths must be positive, got {}", length);
  require(std::isfinite(grading) && grading > 0,
          "box: grading (last / first cell size) must be positive, got {}", grading);
  std::vector<Real> x(static_cast<std::size_t>(n) + 1);
  x[0] = origin;
  if (n == 1 || std::abs(grading - 1.0) < 1e-14) {
    for (Index i = 1; i <= n; ++i) x[i] = origin + length * static_cast<Real>(i) / n;
  } else {
    const Real r = std::pow(grading, 1.0 / (n - 1));  // ratio of consecutive cell sizes
    const Real first = length * (r - 1.0) / (std::pow(r, n) - 1.0);
    Real size = first, s = 0.0;
    for (Index i = 1; i <= n; ++i) {
      s += size;
      x[i] = origin + s;
      size *= r;
    }
  }
  x[n] = origin + length;  // no round-off at the far side
  return x;
}

namespace {

/// Offset of node i of a clustered axis of n cells over its length: (1 + tanh(g (2i/n - 1)) / tanh g) / 2,
/// written as sinh(2 g i / n) / (2 sinh g cosh(g (1 - 2i/n))) (tanh a - tanh b = sinh(a - b) / (cosh a
/// cosh b)), which has no cancellation near the ends, where the cells are small.
Real clustered_offset(Real g, Index i, Index n) {
  const Real t = static_cast<Real>(i) / static_cast<Real>(n);
  return std::sinh(2.0 * g * t) / (2.0 * std::sinh(g) * std::cosh(g * (1.0 - 2.0 * t)));
}

}  // namespace

std::vector<Real> clustered_axis(Index n, Real origin, Real length, Real end_cell) {
  require(n >= 3, "box: end_cell_size needs at least 3 cells along the axis, got {}", n);
  require(std::isfinite(length) && length > 0, "box: lengths must be positive, got {}", length);
  const Real uniform = length / static_cast<Real>(n);
  require(std::isfinite(end_cell) && end_cell > 0 && end_cell < uniform,
          "box: end_cell_size must lie in (0, length / cells) = (0, {}), got {}", uniform, end_cell);
  // The first cell's fraction of the length falls monotonically from 1/n (g -> 0) to 0 (g -> inf):
  // bracket the g that gives end_cell / length, then bisect to round-off.
  const Real target = end_cell / length;
  Real lo = 0.0, hi = 1.0;
  while (clustered_offset(hi, 1, n) > target) {
    lo = hi;
    hi *= 2.0;
    require(hi < 700.0,
            "box: end_cell_size {} is too small for {} cells of a length {} (tanh stretching overflows)",
            end_cell, n, length);
  }
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const Real mid = 0.5 * (lo + hi);
    (clustered_offset(mid, 1, n) > target ? lo : hi) = mid;
  }
  const Real g = 0.5 * (lo + hi);
  std::vector<Real> x(static_cast<std::size_t>(n) + 1);
  for (Index i = 0; 2 * i <= n; ++i) {
    const Real s = length * clustered_offset(g, i, n);
    x[i] = origin + s;
    x[n - i] = origin + (length - s);
  }
  x[0] = origin;
  x[n] = origin + length;
  return x;
}

Mesh make_box(const BoxSpec& spec) {
  const Index nx = spec.cells[0], ny = spec.cells[1], nz = spec.cells[2];
  std::array<std::vector<Real>, 3> axis;
  for (int d = 0; d < 3; ++d) {
    if (spec.end_cell_size[d] != 0.0) {
      require(spec.grading[d] == 1.0,
              "box: axis {} has both a grading ({}) and an end_cell_size ({}); give one", "xyz"[d],
              spec.grading[d], spec.end_cell_size[d]);
      axis[d] = clustered_axis(spec.cells[d], spec.origin[d], spec.lengths[d], spec.end_cell_size[d]);
    } else {
      axis[d] = graded_axis(spec.cells[d], spec.origin[d], spec.lengths[d], spec.grading[d]);
    }
  }
  require(spec.elements != BoxElements::mixed || nx >= 4,
          "box: the mixed layout needs at least 4 cells along x (hexa, prism, pyramid, tetra slabs), got {}",
          nx);
  const double lattice = static_cast<double>(nx + 1) * (ny + 1) * (nz + 1);
  require(lattice < 0.5 * std::numeric_limits<Index>::max(),
          "box: {} x {} x {} cells is too many for 32-bit indices", nx, ny, nz);

  Mesh mesh;
  const char* names[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  for (const char* n : names) mesh.add_patch(n);

  const auto node = [&](Index i, Index j, Index k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  mesh.points.reserve(static_cast<std::size_t>(lattice));
  std::vector<std::uint8_t> plane_mask;  // bit 2d + side: node lies on that side of axis d
  plane_mask.reserve(static_cast<std::size_t>(lattice));
  for (Index k = 0; k <= nz; ++k)
    for (Index j = 0; j <= ny; ++j)
      for (Index i = 0; i <= nx; ++i) {
        mesh.points.emplace_back(axis[0][i], axis[1][j], axis[2][k]);
        const Index ijk[3] = {i, j, k};
        std::uint8_t mask = 0;
        for (int d = 0; d < 3; ++d) {
          if (ijk[d] == 0) mask |= static_cast<std::uint8_t>(1u << (2 * d));
          if (ijk[d] == spec.cells[d]) mask |= static_cast<std::uint8_t>(1u << (2 * d + 1));
        }
        plane_mask.push_back(mask);
      }

  // Slab bounds of the mixed layout: [0, i1) hexa, [i1, i2) prism, [i2, i3) pyramid, [i3, nx) tetra.
  const Index i1 = std::max<Index>(1, nx / 4);
  const Index i2 = std::max<Index>(i1 + 1, nx / 2);
  const Index i3 = std::max<Index>(i2 + 1, (3 * nx) / 4);
  const auto kuhn = kuhn_tets();
  const std::size_t cells = static_cast<std::size_t>(nx) * ny * nz;
  mesh.element_types.reserve(cells * (spec.elements == BoxElements::hexa ? 1 : 6));
  mesh.element_offsets.reserve(mesh.element_types.capacity() + 1);
  mesh.element_nodes.reserve(cells * 24);

  Index c[8];
  for (Index k = 0; k < nz; ++k)
    for (Index j = 0; j < ny; ++j)
      for (Index i = 0; i < nx; ++i) {
        for (int q = 0; q < 8; ++q) c[q] = node(i + kCorner[q][0], j + kCorner[q][1], k + kCorner[q][2]);
        BoxElements kind = spec.elements;
        bool pyramids = kind == BoxElements::pyramid;
        if (kind == BoxElements::mixed) {
          if (i < i1)
            kind = BoxElements::hexa;
          else if (i < i2)
            kind = BoxElements::prism;
          else if (i < i3)
            pyramids = true;
          else
            kind = BoxElements::tetra;
        }
        if (pyramids) {
          Vec3 centre = Vec3::Zero();
          for (int q = 0; q < 8; ++q) centre += mesh.points[c[q]];
          const Index apex = mesh.add_point(centre / 8.0);
          plane_mask.push_back(0);
          for (int lf = 0; lf < 6; ++lf) {
            const LocalFace& f = kHexa8.faces[lf];
            // Base ordered inward (towards the apex): the outward face reversed.
            int base[4] = {f.nodes[0], f.nodes[3], f.nodes[2], f.nodes[1]};
            if (spec.elements == BoxElements::mixed && lf == 3 && i == i3 - 1) {
              // Face towards the tetrahedra: two tetrahedra cut along the Kuhn diagonal, which
              // joins the face's corner with the smallest offsets to the opposite corner.
              int first = 0;
              for (int q = 1; q < 4; ++q) {
                const int* a = kCorner[base[q]];
                const int* b = kCorner[base[first]];
                if (a[0] + a[1] + a[2] < b[0] + b[1] + b[2]) first = q;
              }
              std::rotate(base, base + first, base + 4);
              mesh.add_element(ElementType::tetra4, {c[base[0]], c[base[1]], c[base[2]], apex});
              mesh.add_element(ElementType::tetra4, {c[base[0]], c[base[2]], c[base[3]], apex});
            } else {
              mesh.add_element(ElementType::pyramid5, {c[base[0]], c[base[1]], c[base[2]], c[base[3]], apex});
            }
          }
          continue;
        }
        switch (kind) {
          case BoxElements::hexa:
            mesh.add_element(ElementType::hexa8, c, 8);
            break;
          case BoxElements::prism:
            mesh.add_element(ElementType::prism6, {c[0], c[1], c[2], c[4], c[5], c[6]});
            mesh.add_element(ElementType::prism6, {c[0], c[2], c[3], c[4], c[6], c[7]});
            break;
          default:
            for (const auto& t : kuhn)
              mesh.add_element(ElementType::tetra4, {c[t[0]], c[t[1]], c[t[2]], c[t[3]]});
            break;
        }
      }

  // Boundary faces: element faces whose nodes all lie on one side of the box, outward as in the
  // element.
  Index fn[4];
  for (Index e = 0; e < mesh.num_elements(); ++e) {
    const ElementTopology& t = topology(mesh.element_type(e));
    const NodeList en = mesh.element(e);
    for (int lf = 0; lf < t.num_faces; ++lf) {
      const LocalFace& f = t.faces[lf];
      std::uint8_t mask = 0x3f;
      for (int q = 0; q < f.size; ++q) {
        fn[q] = en[f.nodes[q]];
        mask &= plane_mask[fn[q]];
      }
      if (mask == 0) continue;
      int patch = 0;
      while (!(mask & (1u << patch))) ++patch;
      mesh.add_boundary_face(patch, fn, f.size);
    }
  }
  return mesh;
}

void perturb_interior_nodes(Mesh& mesh, Real fraction, std::uint64_t seed) {
  require(std::isfinite(fraction) && fraction >= 0, "perturb_interior_nodes: fraction must be >= 0, got {}",
          fraction);
  const Index n = mesh.num_nodes();
  std::vector<char> on_boundary(n, 0);
  for (Index f = 0; f < mesh.num_boundary_faces(); ++f)
    for (Index v : mesh.boundary_face(f)) on_boundary[v] = 1;
  std::vector<Real> spacing(n, std::numeric_limits<Real>::infinity());
  for (Index e = 0; e < mesh.num_elements(); ++e) {
    const ElementTopology& t = topology(mesh.element_type(e));
    const NodeList en = mesh.element(e);
    for (int le = 0; le < t.num_edges; ++le) {
      const Index a = en[t.edges[le].a], b = en[t.edges[le].b];
      const Real h = (mesh.points[a] - mesh.points[b]).norm();
      spacing[a] = std::min(spacing[a], h);
      spacing[b] = std::min(spacing[b], h);
    }
  }
  std::uint64_t state = seed;
  for (Index v = 0; v < n; ++v) {
    // Draw for every node so that a node's displacement does not depend on which nodes are interior.
    Vec3 u(uniform01(state), uniform01(state), uniform01(state));
    if (on_boundary[v] || !std::isfinite(spacing[v])) continue;
    mesh.points[v] += fraction * spacing[v] * (2.0 * u - Vec3::Ones());
  }
}

}  // namespace vehaero::mesh
