#pragma once
// An incompressible-flow case file (TOML) as a library call: the case read and checked
// (read_flow_case), the mesh built or read, renumbered, partitioned and distributed
// (build_flow_domain), and the checkpoints of a run (flow_checkpoint.hpp). The run with its outputs
// (CGNS fields, history / probe / centreline / force CSVs, checkpoints, SIGINT / SIGTERM) is
// coupler::run_flow_case (coupler/flow_run.hpp: the force output integrates the loads with
// aero::FlowLoadIntegrator, so the run layer sits above aero). vehaero-flow is a thin driver of
// the two; another code can assemble and run the same case through them.
//
// Case file layout (every key is checked; an unknown key is an error naming its file and line,
// reported before any output is written):
//
//   [mesh]
//   generator = "box"              # BoxSpec keys: cells = [nx, ny, nz], lengths, origin, grading,
//                                  #   end_cell_size (per axis, 0 = off: tanh clustering at both
//                                  #   ends, first and last cell this long; a channel's walls),
//                                  #   elements = "hexa" | "tetra" | "prism" | "pyramid" | "mixed"
//   # generator = "truck_in_duct"  # keys of mesh::read_truck_in_duct_options (size, elements, ...)
//   # generator = "square_cylinder"  # keys of mesh::read_square_cylinder_options (width, span, ...)
//   # generator = "circular_cylinder"  # keys of mesh::read_circular_cylinder_options (outer_radius, ...)
//   # file = "mesh.cgns"           # a CGNS mesh, relative to the case file's directory
//   numbering = "rcm"              # nodes renumbered by reverse Cuthill-McKee for cache locality
//                                  #   (mesh/renumber.hpp); "as_given" keeps the mesh's numbering
//
//   [flow]                         # flow/case_settings.hpp: fluid, schemes, time step, pressure
//   ...                            #   solver, and [[flow.boundary]] patch = ..., type = ...
//
//   [run]
//   steps = 1000                   # largest number of steps (required unless end_time is given)
//   end_time = 10.0                # stop once t >= end_time (optional)
//   initial_field = "uniform"      # or "taylor_green": u = V0 sin(x/L) cos(y/L) cos(z/L),
//                                  #   v = -V0 cos(x/L) sin(y/L) cos(z/L), w = 0 and its pressure
//                                  #   rho V0^2/16 (cos(2x/L) + cos(2y/L)) (cos(2z/L) + 2), or
//                                  #   "channel": the laminar profile of a channel whose walls
//                                  #   are at the mesh's extremes along y, with bulk velocity
//                                  #   |initial_velocity| along initial_velocity, plus
//                                  #   initial_perturbation (below) times that speed
//   taylor_green = { velocity = 1.0, length = 1.0 }   # V0 [m/s], L [m] of "taylor_green"
//   [run.channel]                  # options of "channel" (walls at the mesh's extremes along y,
//   profile = "laminar"            #   eta = y / h from the centre): "laminar" 1.5 U_b (1 - eta^2),
//                                  #   or "power_law" (8/7) U_b (1 - |eta|)^(1/7) (a turbulent-like
//                                  #   mean with the same bulk velocity, so transition is quicker)
//   vortices = 0.0                 # plus divergence-free streamwise vortices and streaks that vanish
//                                  #   at the walls; the streaks' u' and the vortices' v' peak at
//                                  #   vortices U_b (coupler/flow_run.cpp)
//   modes = [2, 3]                 # their wavenumbers: this many periods along x and along z
//   initial_velocity = [0, 0, 0]   # uniform initial field
//   initial_perturbation = 0.0     # plus a random field of this amplitude times |initial_velocity|
//                                  #   (each component uniform in [-a, a], fixed seed; it breaks the
//                                  #   symmetry of a bluff-body start so that shedding sets in early)
//   steady_tolerance = 1e-4        # stop when max |u(t) - u(t - T)| / T < tolerance (0 = off),
//   steady_interval = 200          #   T = this many steps
//   progress_interval = 100        # a progress line every N steps
//
//   [output]
//   directory = "out"              # relative to the working directory; --output-dir overrides
//   fields = "fields.cgns"         # CGNS time series of Velocity and Pressure ("" = none)
//   fields_interval = 500          # every N steps, plus the first and last (0: those two only)
//   history = "history.csv"        # integral quantities every history_interval steps ("" = none)
//   history_interval = 10
//   probes = "probes.csv"          # u, v, w, p at the nodes nearest to the probes, every
//                                  #   history_interval steps
//   [[output.probe]]
//   name = "centre"
//   point = [0.5, 0.5, 0.0]
//   [output.centrelines]           # u along x = x, v along y = y, both in the plane z = z, in
//   file = "centrelines.csv"       #   the layout of tests/data/reference/ghia1982_re100.csv
//   x = 0.5
//   y = 0.5
//   z = 0.0
//   [output.forces]                # pressure + viscous loads on patches (aero::SurfaceLoadIntegrator)
//   file = "forces.csv"            #   every history_interval steps: forces, moments about
//   patches = ["cylinder"]         #   reference_point, their pressure parts, and coefficients
//   reference_point = [0, 0, 0]    #   C = F / (0.5 rho V^2 A), CM = M / (0.5 rho V^2 A L)
//   reference_speed = 1.0          # V [m/s]
//   reference_area = 0.1           # A [m^2]; default for the square cylinder: D x span
//   reference_length = 1.0         # L [m]; default for the square cylinder: D
//   [frame]                        # optional: solve in a non-inertial frame (motion/frame.hpp): the
//   motion = "harmonic"            #   frame moves as amplitude sin(2 pi t / period) direction; inlets
//   amplitude = 0.7958             #   give earth-frame velocities (shifted by -V(t)), the fluid carries
//   period = 5.0                   #   the fictitious force -a(t), walls are at rest in the frame
//   direction = [-1, 0, 0]
//
//   [output.statistics]            # optional (flow/statistics.hpp)
//   energy = "energy.csv"          # volume averages every history_interval steps: kinetic energy
//                                  #   <|u|^2>/2, dissipation 2 nu <S:S>, subgrid 2 <nu_SGS S:S>,
//                                  #   enstrophy, mean velocity, the driving acceleration
//   profiles = "profiles.csv"      # time- and plane-averaged profiles along `axis`: mean velocity,
//   axis = "y"                     #   covariances u_i u_j, nu_SGS; written at the end (and at every
//   start_time = 0.0               #   checkpoint), sampled every `interval` steps from start_time
//   interval = 10                  #   (a restart starts the averaging again)
//   [output.checkpoint]            # FlowState + step/time per rank, binary, atomic
//   file = "checkpoint"            # written as <file>.<rank>of<ranks>
//   interval = 0                   # every N steps (0 = only at the end)
//
// MPI: no rank keeps the whole mesh. A generator's mesh is built (and renumbered) on every rank,
// which keeps its slice of it only (mesh::slice_mesh); a CGNS mesh file is read in parts
// (io::read_cgns_mesh_part: each rank its range of every section). Either is partitioned in
// parallel and migrated (mesh::distribute_parts). A file's node numbering is then the file's
// (numbering = "rcm" needs the whole mesh: it applies to generators and to one rank). Fields are
// gathered to rank 0 for the CGNS and centreline files: rank 0 gathers the mesh for the fields
// file while it writes the mesh at the start, and the coordinates for the centrelines.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vehaero/core/parallel.hpp"
#include "vehaero/core/types.hpp"
#include "vehaero/flow/driving_force.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/fv/geometry.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/mesh/circular_cylinder.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/halo_exchange.hpp"
#include "vehaero/mesh/periodic.hpp"
#include "vehaero/mesh/square_cylinder.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"

namespace vehaero::flow {

/// [mesh]: a generator with its options, or a CGNS file.
struct FlowMeshSpec {
  enum class Kind { box, truck_in_duct, square_cylinder, circular_cylinder, file };
  Kind kind = Kind::box;
  mesh::BoxSpec box;
  mesh::TruckInDuctOptions truck;
  mesh::SquareCylinderOptions cylinder;
  mesh::CircularCylinderOptions circle;
  std::string file;
  bool renumber = true;                  ///< reverse Cuthill-McKee (numbering = "rcm")
  std::vector<std::string> patch_names;  ///< known before the mesh is built (for [flow])
  /// [[flow.periodic]]: pairs of patch_names folded into one (empty: none).
  std::vector<mesh::PeriodicPair> periodic;
  /// A mesh file as read while checking the case (for its patch names), kept so that the run does
  /// not read the file a second time; build_flow_domain() takes it (moved out, not copied).
  std::optional<mesh::Mesh> file_mesh;
};

/// [[output.probe]]
struct ProbeSpec {
  std::string name;
  Vec3 point = Vec3::Zero();
};

/// [output.centrelines]
struct CentrelineSpec {
  std::string file;  ///< empty: none
  Real x = 0.5, y = 0.5, z = 0.0;
};

/// [output.forces]
struct ForceSpec {
  std::string file;  ///< empty: none
  std::vector<std::string> patches;
  Vec3 reference_point = Vec3::Zero();
  Real speed = 1, area = 1, length = 1;
};

/// [output.statistics]
struct StatisticsSpec {
  std::string energy;    ///< empty: none
  std::string profiles;  ///< empty: none
  int axis = 1;
  Real start_time = 0;
  long interval = 1;
};

/// [run] initial_field
struct InitialField {
  enum class Kind { uniform, taylor_green, channel };
  Kind kind = Kind::uniform;
  Real taylor_green_velocity = 1;          ///< V0
  Real taylor_green_length = 1;            ///< L
  bool channel_power_law = false;          ///< [run.channel] profile = "power_law" (else laminar)
  Real channel_vortices = 0;               ///< [run.channel] vortices: amplitude over U_b
  std::array<int, 2> channel_modes{2, 3};  ///< [run.channel] modes: periods along x and z
};

struct FlowCase {
  std::string path;
  FlowMeshSpec mesh;
  FlowSettings flow;
  DrivingSpec driving;  ///< [flow.driving] (flow/driving_force.hpp): none by default
  long steps = 0;       ///< 0: unlimited (end_time given)
  Real end_time = 0;
  InitialField initial_field;
  Vec3 initial_velocity = Vec3::Zero();
  Real initial_perturbation = 0;
  Real steady_tolerance = 0;
  long steady_interval = 200;
  long progress_interval = 100;
  std::string output_dir = ".";
  std::string fields;
  long fields_interval = 0;
  std::string history;
  long history_interval = 1;
  std::string probes_file;
  std::vector<ProbeSpec> probes;
  CentrelineSpec centrelines;
  ForceSpec forces;
  StatisticsSpec statistics;
  std::string checkpoint;
  long checkpoint_interval = 0;
};

/// Reads and checks the case file at `path` (every key; a mesh file is read here for its patch
/// names and kept in `mesh.file_mesh`). Throws vehaero::Error naming the file, line and key, before
/// anything is written.
FlowCase read_flow_case(const std::string& path);

/// The mesh of a case on this rank.
struct FlowDomain {
  /// The global mesh on one rank; empty on several ranks (dm holds this rank's part).
  mesh::Mesh global;
  GlobalIndex num_global_elements = 0;
  bool read_in_parts = false;               ///< a mesh file read with io::read_cgns_mesh_part (several ranks)
  std::optional<mesh::DistributedMesh> dm;  ///< several ranks only
  std::optional<mesh::HaloExchange> exchange;  ///< several ranks only
  std::optional<ParallelLayout> layout;        ///< several ranks only
  fv::Geometry geometry;
  mesh::DualGeometry dual;  ///< of the global mesh (one rank: the LES wall data); empty as `global`
  /// Periodic pairs: the folded dual (geometry is made of it; one rank); the nodes of the solver
  /// are the folded nodes, and node fields are expanded to the global mesh for output.
  std::optional<mesh::FoldedDualGeometry> folded;
  std::vector<GlobalIndex> local_to_global;  ///< per local node (identity on one rank)
  std::uint64_t fingerprint = 0;             ///< of the local node coordinates (checkpoints)
};

/// Builds (or takes the read file's) global mesh of `spec`, renumbers it when asked, and on several
/// ranks partitions (PT-Scotch) and distributes it; a mesh file on several ranks is read in parts
/// and distributed without the global mesh (see above). Collective over `comm`.
void build_flow_domain(FlowDomain& d, FlowMeshSpec& spec, const Communicator& comm);

/// FNV-1a over the coordinates' bytes, in node order (the checkpoints' mesh fingerprint).
std::uint64_t node_fingerprint(const std::vector<Vec3>& points);

}  // namespace vehaero::flow
