#pragma once
// CGNS (HDF5) input and output of meshes and vertex-located solution time series.
//
// Layout written (one base "Base", cell and physical dimension 3; one unstructured zone "Zone"):
//   Base/                       DataClass Dimensional, DimensionalUnits SI (kg, m, s, K, rad)
//     Zone                      size {num_nodes, num_elements, 0}
//       GridCoordinates         CoordinateX, CoordinateY, CoordinateZ (RealDouble)
//       Elements                the 3D elements 1..num_elements, in mesh order: a TETRA_4,
//                               PYRA_5, PENTA_6 or HEXA_8 section when all elements share a type,
//                               else one MIXED section (with ElementStartOffset)
//       <patch name> ...        one section per non-empty patch with its boundary faces in mesh
//                               order (TRI_3, QUAD_4 or MIXED), numbered after the elements
//                               (CGNS 3.4 allows no FamilyName under a section)
//       ZoneBC/<patch name>     BC_t: PointRange over that section's element numbers,
//                               GridLocation FaceCenter, FamilyName = patch name, BCType from
//                               bc_type_name_for_patch()
//       FlowSolution0001 ...    (time series only) GridLocation Vertex; scalars by name, vectors
//                               as <name>X, <name>Y, <name>Z (ParaView re-assembles them)
//       ZoneIterativeData       FlowSolutionPointers (char 32 x steps)
//     <patch name>              Family_t with a FamilyBC of the same BCType
//     BaseIterativeData         NumberOfSteps, TimeValues, IterationValues (time series only)
//     SimulationType            TimeAccurate (time series only)
// Node numbering of every element type is that of CGNS, which is the one of mesh/element.hpp.
// Empty patches are not written (CGNS has no empty sections); a read-back mesh lacks them.
//
// Files are written to "<path>.tmp" and renamed to <path> only when complete, so a file at <path>
// is never a partial one.
//
// MPI: the CGNS library here is serial (and links the serial HDF5). Writing happens on ONE rank:
// that rank holds the global mesh (the one distribute() cut from, or one gathered with
// gather_mesh() from a mesh distributed without it), the fields are gathered to it with
// gather_node_field() (io/gather.hpp), and the writers are called there
// only. Reading is independent per rank: any number of ranks may call read_cgns_mesh() (or
// read_cgns_mesh_part(), each its own part) on the same file at once, once the writer has finished
// (a barrier between the write and the reads).
//
// Sizes: this CGNS build has 32-bit cgsize_t, so a zone holds < 2^31 nodes, elements and
// connectivity entries (20 M tetrahedra in a MIXED section need 1e8).
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vehaero/core/parallel.hpp"
#include "vehaero/core/types.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/mesh.hpp"

namespace vehaero::io {

struct CgnsReadOptions {
  int base = 1;  ///< 1-based index of the CGNS base to read
  int zone = 1;  ///< 1-based index of the zone in that base (must be unstructured)
  /// Name a patch after the FamilyName of its BC_t (or of its section) when it has one; else
  /// after the BC_t (or section) itself. BCs that share a family then form one patch.
  bool patch_name_from_family = true;
};

/// Reads one unstructured zone of a CGNS file.
///  - Sections of TETRA_4, PYRA_5, PENTA_6, HEXA_8 (or those inside MIXED) become elements, in
///    file order; TRI_3 and QUAD_4 become boundary faces. NODE and BAR_2 sections are ignored;
///    any other element type is an error.
///  - Patches: each BC_t of ZoneBC whose point set refers to face elements (ElementRange,
///    ElementList, or PointRange/PointList with GridLocation FaceCenter) takes those faces;
///    one with a Vertex point set takes the boundary faces whose nodes all lie in the set (the
///    faces of boundary sections, or the exterior faces of the elements if the file has no
///    boundary section). Faces of boundary sections that no BC claims form a patch named after
///    the section (or its FamilyName, where the CGNS 3.4 library can read one there). Exterior faces derived
///    from the elements that no Vertex BC claims form the patch "unassigned".
/// Errors (missing or unreadable file, bad base/zone index, structured zone, unsupported element
/// type, node numbers out of range, BCs referring to no face) throw vehaero::Error with the file
/// and the CGNS node path ("/base/zone/section") in the message.
mesh::Mesh read_cgns_mesh(const std::string& path, const CgnsReadOptions& options = {});

/// Reads this rank's part of one unstructured zone, for distribute_parts() (mesh/distributed_mesh.hpp),
/// so that no rank reads or holds the whole mesh: of every section the contiguous range
/// [start + n·rank/size, start + n·(rank+1)/size) of its n elements (cg_elements_partial_read /
/// cg_poly_elements_partial_read, in chunks), and the coordinates of the node block
/// mesh::node_block_begin() (cg_coord_read of that range). Every BC's point set is read on every
/// rank (it is boundary-sized). The result is that of read_cgns_mesh() cut in pieces: the same
/// global element, face and node numbers, node coordinates and patches (names and order), each
/// element and face on exactly one rank. Limits: the file needs boundary-face (TRI_3 / QUAD_4)
/// sections (a zone without them has its patches derived from the exterior faces of the
/// elements, which only read_cgns_mesh() does); then this throws saying so. Collective over comm;
/// errors of read_cgns_mesh() (a missing, damaged or truncated file, bad node numbers, ...) are
/// thrown on every rank with the message of the lowest rank that found one.
mesh::MeshPart read_cgns_mesh_part(const std::string& path, const Communicator& comm,
                                   const CgnsReadOptions& options = {});

/// The patch names read_cgns_mesh() gives the zone, read without its volume elements or
/// coordinates (BCs and face sections only; MIXED sections in chunks), or nullopt when the zone
/// has no boundary-face section (its patches then come from the elements, see read_cgns_mesh()).
/// Errors as read_cgns_mesh(). One process.
std::optional<std::vector<std::string>> read_cgns_patch_names(const std::string& path,
                                                              const CgnsReadOptions& options = {});

/// Writes the mesh alone (layout above), atomically.
void write_cgns_mesh(const std::string& path, const mesh::Mesh& mesh);

/// The CGNS BCType written for a patch name (case-insensitive): inlet/inflow -> BCInflow,
/// outlet/outflow -> BCOutflow, wall, walls, vehicle, truck, body, ground or names starting with
/// "wall" -> BCWall, symmetry/slip/top/bottom -> BCSymmetryPlane, farfield -> BCFarfield,
/// anything else BCTypeUserDefined. Returns CGNS's name of the type (cg_BCTypeName: "BCWall",
/// "UserDefined", ...).
std::string bc_type_name_for_patch(std::string_view patch_name);

/// Writes a mesh once and then vertex fields at successive times as a time series that ParaView
/// opens as such. Use on one rank:
///   CgnsSolutionWriter w("out.cgns", mesh);
///   for (...) { w.begin_step(t); w.write_scalar("Pressure", p); w.write_vector("Velocity", u); }
///   w.finalize();   // out.cgns appears here
/// Each step is the FlowSolution node "FlowSolution%04d" (1-based). Times must increase.
/// If the writer is destroyed without finalize() (an exception, a crash of the run), the
/// temporary file is removed and nothing new appears at the path.
class CgnsSolutionWriter {
 public:
  CgnsSolutionWriter(std::string path, const mesh::Mesh& mesh);
  ~CgnsSolutionWriter();
  CgnsSolutionWriter(const CgnsSolutionWriter&) = delete;
  CgnsSolutionWriter& operator=(const CgnsSolutionWriter&) = delete;

  /// Starts the solution of the next step at `time` (and solver iteration `iteration`, written
  /// as IterationValues; by default the step number).
  void begin_step(double time, int iteration = -1);
  /// Adds a scalar field, one value per mesh node, to the current step. Names up to 32 chars.
  void write_scalar(std::string_view name, const Real* values, Index count);
  void write_scalar(std::string_view name, const std::vector<Real>& values) {
    write_scalar(name, values.data(), static_cast<Index>(values.size()));
  }
  /// Adds a 3-vector field as <name>X, <name>Y, <name>Z (structure-of-arrays input).
  void write_vector(std::string_view name, const Real* x, const Real* y, const Real* z, Index count);
  void write_vector(std::string_view name, const std::vector<Vec3>& values);

  /// Makes the steps written so far visible at the path as a complete file (the iterative data
  /// are rewritten, the temporary file is copied and renamed), then goes on writing. Costs a copy
  /// of the whole file: call it every few hundred steps, not every step.
  void flush();
  /// Writes the iterative data, closes and renames the file to the path. No writes after it.
  void finalize();

  int num_steps() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vehaero::io
