#pragma once
// Node numbering for memory locality. The edge kernels gather node values at both ends of every
// edge and scatter back to them; when the two ends of most edges are numbered close together,
// those values are still in cache from the neighbouring edges. Generators number nodes block by
// block (and CGNS files arrive in whatever order their writer chose), which leaves far-apart
// ends; reverse Cuthill–McKee narrows the band of the node adjacency. Measured on the 1 M-node
// truck mesh (docs/performance.md): a random numbering makes the convection kernel 7x and the
// Laplacian 14-18x slower, and RCM restores them; on the generator's own block-wise numbering it
// changes neither measurably.
#include <vector>

#include "vehaero/mesh/mesh.hpp"

namespace vehaero::mesh {

/// The reverse Cuthill–McKee ordering of the mesh's node graph (nodes joined by element edges),
/// computed by the Boost Graph Library, every connected component from a pseudo-peripheral
/// node: `new_of_old[n]` is the new number of node n. Cost: O(edges log degree).
std::vector<Index> reverse_cuthill_mckee(const Mesh& mesh);

/// Renumbers the nodes: node n becomes `new_of_old[n]` (points, element and boundary-face
/// connectivity; elements, faces and patches keep their order). Throws vehaero::Error, leaving
/// the mesh unchanged, when `new_of_old` is not a permutation of 0 .. num_nodes - 1 (the message
/// names the first offending entry).
void renumber_nodes(Mesh& mesh, const std::vector<Index>& new_of_old);

/// Largest |i - j| over the mesh's edges (the half-bandwidth of the node adjacency).
Index node_bandwidth(const Mesh& mesh);

}  // namespace vehaero::mesh
