#pragma once
// Gathering node fields of a distributed mesh to one rank, for the serial writers (cgns.hpp).
// A DistributedMesh built from a global mesh every rank holds (distribute()) needs no gathering:
// the root writes that one. One built without it (distribute_parts(), e.g. from a CGNS file read
// in parts) is gathered with gather_mesh() when a writer needs the whole mesh.
#include <vector>

#include "vehaero/core/types.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"

namespace vehaero::io {

/// The values of a node field at the owned nodes of every rank, assembled on `root` in global node
/// order: num_global_nodes * components values (components interleaved, as in `local_values`).
/// `local_values` holds `components` values per local node of dm; ghost values are not used.
/// Collective over dm.comm; returns an empty vector on the other ranks. Throws vehaero::Error on
/// every rank if the owned nodes do not cover the global nodes exactly once.
std::vector<Real> gather_node_field(const mesh::DistributedMesh& dm, const Real* local_values,
                                    int components = 1, int root = 0);

/// The global mesh assembled on `root` from the local meshes (global node, element and face
/// numbers as in dm; each element and face taken from the lowest rank that owns one of its nodes),
/// an empty Mesh elsewhere. The root then holds the whole mesh: for serial writers only (CGNS
/// output), freed once written. Collective over dm.comm; throws vehaero::Error on every rank if the
/// elements or faces of the ranks do not number 0..n-1 exactly once.
mesh::Mesh gather_mesh(const mesh::DistributedMesh& dm, int root = 0);

}  // namespace vehaero::io
