#pragma once
// OpenFOAM's polyMesh format (ASCII): the primal mesh as OpenFOAM reads it, so that a case can be
// run on the same cells by both codes. Written into <case>/constant/polyMesh/: points, faces,
// owner, neighbour, boundary.
//
// What OpenFOAM (and its checkMesh) require, and this writer guarantees:
//   - every element becomes a cell (same index), every node a point (same index);
//   - faces: the internal faces first, in upper-triangular order (sorted by owner, then by
//     neighbour), owner < neighbour, the right-hand-rule normal pointing from owner to neighbour;
//     then the boundary faces, patch after patch in the mesh's patch order, each normal pointing
//     out of its owner cell;
//   - boundary: one entry per patch (also empty ones) with its contiguous range startFace, nFaces.
// A face of one element only that is on no patch, a patch face that is no element's face, or a
// face shared by more than two elements is refused before anything is written.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "vehaero/core/types.hpp"
#include "vehaero/mesh/mesh.hpp"

namespace vehaero::io {

struct OpenFoamOptions {
  /// OpenFOAM patch type by patch name ("wall", "symmetry", ...); others are "patch".
  std::map<std::string, std::string> patch_types;
};

/// The polyMesh face lists of a mesh (the content of the faces/owner/neighbour/boundary files).
struct PolyMeshFaces {
  std::vector<std::vector<Index>> faces;  ///< node lists, internal faces first
  std::vector<Index> owner;               ///< one per face
  std::vector<Index> neighbour;           ///< one per internal face
  std::vector<Index> patch_start;         ///< first face of each patch (mesh patch order)
  std::vector<Index> patch_size;          ///< number of faces of each patch
  Index num_internal() const { return static_cast<Index>(neighbour.size()); }
};

/// Builds the polyMesh faces of `mesh`; throws vehaero::Error (naming the element or the patch
/// face) when the mesh is not closed by its patches.
PolyMeshFaces build_polymesh_faces(const mesh::Mesh& mesh);

/// Writes <case_dir>/constant/polyMesh/{points,faces,owner,neighbour,boundary}, each file atomically
/// (a file there is never a partial one); the faces are checked before the first file is written.
void write_openfoam_polymesh(const mesh::Mesh& mesh, const std::filesystem::path& case_dir,
                             const OpenFoamOptions& options = {});

}  // namespace vehaero::io
