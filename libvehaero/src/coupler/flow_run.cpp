#include "vehaero/coupler/flow_run.hpp"

#include <Kokkos_Core.hpp>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "vehaero/aero/flow_loads.hpp"
#include "vehaero/core/atomic_file.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/flow/flow_checkpoint.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/flow/statistics.hpp"
#include "vehaero/fv/geometry.hpp"
#include "vehaero/io/cgns.hpp"
#include "vehaero/io/csv_writer.hpp"
#include "vehaero/io/gather.hpp"

namespace vehaero::coupler {
namespace fs = std::filesystem;
namespace {

/// A node field gathered to rank 0 in global order (component c of a vector field), empty
/// elsewhere. `data` points at one contiguous component array over the local nodes.
std::vector<Real> gather(const flow::FlowDomain& d, const Real* data) {
  if (d.folded) return d.folded->expand(std::vector<Real>(data, data + d.geometry.num_nodes));
  if (!d.dm) return std::vector<Real>(data, data + d.geometry.num_nodes);
  return io::gather_node_field(*d.dm, data, 1, 0);
}

struct GlobalFields {
  std::vector<Real> u[3], p;
};

GlobalFields gather_fields(const flow::FlowDomain& d, const flow::FlowState& st) {
  auto hu = Kokkos::create_mirror_view(st.velocity);
  Kokkos::deep_copy(hu, st.velocity);
  auto hp = Kokkos::create_mirror_view(st.pressure);
  Kokkos::deep_copy(hp, st.pressure);
  GlobalFields g;
  for (int c = 0; c < 3; ++c) g.u[c] = gather(d, &hu(0, c));  // LayoutLeft: component arrays
  g.p = gather(d, hp.data());
  return g;
}

// ---------------------------------------------------------------------------------------------
// Outputs

std::string out_path(const flow::FlowCase& c, const std::string& name) {
  return (fs::path(c.output_dir) / name).string();
}

/// Largest absolute change of the owned velocities since `snapshot`, which is then updated.
Real velocity_change(const flow::FlowState& st, const fv::VectorField& snapshot, Index num_owned) {
  const fv::VectorField u = st.velocity, s = snapshot;
  Real change = 0;
  Kokkos::parallel_reduce(
      "flow_app::velocity_change", Kokkos::RangePolicy<fv::ExecSpace>(0, num_owned),
      KOKKOS_LAMBDA(const Index n, Real& m) {
        for (int c = 0; c < 3; ++c) {
          const Real d = u(n, c) - s(n, c);
          m = d > m ? d : (-d > m ? -d : m);
        }
      },
      Kokkos::Max<Real>(change));
  Kokkos::deep_copy(snapshot, u);
  return change;
}

Real kinetic_energy(const flow::FlowState& st, const fv::Geometry& g, Real rho) {
  const fv::VectorField u = st.velocity;
  const fv::ScalarField vol = g.volume;
  Real e = 0;
  Kokkos::parallel_reduce(
      "flow_app::kinetic_energy", Kokkos::RangePolicy<fv::ExecSpace>(0, g.num_owned),
      KOKKOS_LAMBDA(const Index n, Real& sum) {
        sum += 0.5 * rho * vol(n) * (u(n, 0) * u(n, 0) + u(n, 1) * u(n, 1) + u(n, 2) * u(n, 2));
      },
      e);
  return e;
}

/// Probes at the nodes of the global mesh nearest to the given points (ties: lowest number).
struct ProbeSet {
  std::vector<GlobalIndex> node;
  std::vector<Vec3> point;   // the node's coordinates
  std::vector<Index> local;  // local owned node, or -1 if another rank owns it
};

ProbeSet locate_probes(const std::vector<flow::ProbeSpec>& probes, const flow::FlowDomain& d,
                       const Communicator& comm) {
  ProbeSet s;
  for (const auto& p : probes) {
    if (d.dm) {
      // Several ranks: the nearest owned node of each rank, then the nearest of those (ties:
      // lowest global number, as the serial search), its coordinates from its owner.
      const mesh::DistributedMesh& dm = *d.dm;
      Real best_d = std::numeric_limits<Real>::infinity();
      GlobalIndex best = std::numeric_limits<GlobalIndex>::max();
      Index local = -1;
      for (Index n = 0; n < dm.num_owned; ++n) {
        const Real dist = (dm.mesh.points[static_cast<std::size_t>(n)] - p.point).squaredNorm();
        const GlobalIndex g = dm.local_to_global[static_cast<std::size_t>(n)];
        if (dist < best_d || (dist == best_d && g < best)) best_d = dist, best = g, local = n;
      }
      const Real nearest = comm.min(best_d);
      long long candidate = best_d == nearest ? best : std::numeric_limits<long long>::max();
      MPI_Allreduce(MPI_IN_PLACE, &candidate, 1, MPI_LONG_LONG, MPI_MIN, comm.raw());
      if (best != candidate) local = -1;
      std::vector<double> x(3, 0.0);
      if (local >= 0)
        for (int k = 0; k < 3; ++k) x[k] = dm.mesh.points[static_cast<std::size_t>(local)][k];
      comm.sum_in_place(x);
      s.node.push_back(candidate);
      s.point.emplace_back(x[0], x[1], x[2]);
      s.local.push_back(local);
      continue;
    }
    GlobalIndex best = 0;
    Real best_d = std::numeric_limits<Real>::infinity();
    for (std::size_t n = 0; n < d.global.points.size(); ++n) {
      const Real dist = (d.global.points[n] - p.point).squaredNorm();
      if (dist < best_d) best_d = dist, best = static_cast<GlobalIndex>(n);
    }
    s.node.push_back(best);
    s.point.push_back(d.global.points[static_cast<std::size_t>(best)]);
    Index local = -1;
    if (d.folded) {  // the solver's node is the folded node of the nearest mesh node
      local = d.folded->node_map[static_cast<std::size_t>(best)];
    } else {
      for (Index n = 0; n < d.geometry.num_owned; ++n)
        if (d.local_to_global[static_cast<std::size_t>(n)] == best) local = n;
    }
    s.local.push_back(local);
  }
  return s;
}

/// u, v, w, p per probe, summed over ranks (only the owner contributes).
std::vector<double> probe_values(const ProbeSet& s, const flow::FlowState& st, const Communicator& comm) {
  auto hu = Kokkos::create_mirror_view(st.velocity);
  Kokkos::deep_copy(hu, st.velocity);
  auto hp = Kokkos::create_mirror_view(st.pressure);
  Kokkos::deep_copy(hp, st.pressure);
  std::vector<double> v(4 * s.node.size(), 0.0);
  for (std::size_t k = 0; k < s.node.size(); ++k) {
    const Index n = s.local[k];
    if (n < 0) continue;
    for (int c = 0; c < 3; ++c) v[4 * k + c] = hu(n, c);
    v[4 * k + 3] = hp(n);
  }
  comm.sum_in_place(v);
  return v;
}

/// Nodes on the line through `a` along axis `along` (the other two coordinates equal to a's),
/// sorted along it.
std::vector<Index> nodes_on_line(const mesh::Mesh& m, const Vec3& a, int along) {
  Vec3 lo = m.points.front(), hi = m.points.front();
  for (const Vec3& x : m.points) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const Real tol = 1e-9 * (hi - lo).maxCoeff();  // round-off of generated coordinates
  std::vector<Index> nodes;
  for (std::size_t n = 0; n < m.points.size(); ++n) {
    bool on = true;
    for (int d = 0; d < 3; ++d)
      if (d != along && std::abs(m.points[n][d] - a[d]) > tol) on = false;
    if (on) nodes.push_back(static_cast<Index>(n));
  }
  std::sort(nodes.begin(), nodes.end(), [&](Index p, Index q) {
    return m.points[static_cast<std::size_t>(p)][along] < m.points[static_cast<std::size_t>(q)][along];
  });
  return nodes;
}

/// Both centreline profiles in the layout of Ghia et al.'s table (ghia1982_re100.csv):
/// point, j_grid, y, u_at_x<x>, k_grid, x, v_at_y<y>, one row per node along the lines.
void write_centrelines(const flow::FlowCase& c, const mesh::Mesh& m, const GlobalFields& g,
                       const flow::FlowState& st) {
  const flow::CentrelineSpec& cl = c.centrelines;
  const auto vertical = nodes_on_line(m, Vec3(cl.x, 0, cl.z), 1);
  const auto horizontal = nodes_on_line(m, Vec3(0, cl.y, cl.z), 0);
  require(!vertical.empty() && vertical.size() == horizontal.size(),
          Location{c.path, 0, "output.centrelines"},
          "the lines x = {}, z = {} and y = {}, z = {} must pass through the same number (> 0) of mesh nodes "
          "(found {} and {})",
          cl.x, cl.z, cl.y, cl.z, vertical.size(), horizontal.size());
  io::CsvWriter w(
      out_path(c, cl.file),
      {"point", "j_grid", "y", fmt::format("u_at_x{}", cl.x), "k_grid", "x", fmt::format("v_at_y{}", cl.y)},
      {fmt::format("vehaero-flow centreline profiles of {} at t = {:.9g} (step {})", c.path, st.time,
                   st.step),
       fmt::format("u along the line x = {}, z = {}; v along y = {}, z = {}; j_grid, k_grid: 1-based node "
                   "index along each line",
                   cl.x, cl.z, cl.y, cl.z),
       "Columns as in tests/data/reference/ghia1982_re100.csv; the two profiles merely share a row."},
      15);
  for (std::size_t k = 0; k < vertical.size(); ++k) {
    const auto nv = static_cast<std::size_t>(vertical[k]), nh = static_cast<std::size_t>(horizontal[k]);
    const double row = static_cast<double>(k + 1);
    w.write_row({row, row, m.points[nv][1], g.u[0][nv], row, m.points[nh][0], g.u[1][nh]});
  }
  w.close();
}

// ---------------------------------------------------------------------------------------------
// Loads on the [output.forces] patches (aero::FlowLoadIntegrator: pressure + viscous traction).

class BodyForces {
 public:
  BodyForces(const flow::FlowCase& c, const flow::FlowDomain& d)
      : options_(c.forces),
        density_(c.flow.density),
        loads_(d.dm ? d.dm->mesh : d.global, d.dm ? d.dm->geometry : d.dual, d.geometry, c.forces.patches,
               c.forces.reference_point, c.flow.density, c.flow.kinematic_viscosity,
               d.dm ? d.dm->num_owned : -1) {}

  aero::SurfaceLoads evaluate(const flow::FlowState& st, const flow::IncompressibleFlow& solver,
                              const Communicator& comm) {
    solver.modelled_wall_traction(modelled_nodes_, modelled_traction_);  // wall-modelled patches
    return loads_.integrate(st.velocity, st.pressure, solver.subgrid_viscosity(), comm, modelled_nodes_,
                            modelled_traction_);
  }

  /// Column names and the row of one evaluation.
  static std::vector<std::string> columns() {
    return {"step",        "time",        "Fx", "Fy", "Fz", "Mx",  "My",  "Mz", "Fx_pressure",
            "Fy_pressure", "Fz_pressure", "Cx", "Cy", "Cz", "CMx", "CMy", "CMz"};
  }
  std::vector<double> row(const flow::FlowState& st, const aero::SurfaceLoads& l) const {
    const AeroLoads t = l.total();
    const Real q = 0.5 * density_ * options_.speed * options_.speed * options_.area;
    std::vector<double> r = {static_cast<double>(st.step), st.time};
    for (int c = 0; c < 3; ++c) r.push_back(t.force[c]);
    for (int c = 0; c < 3; ++c) r.push_back(t.moment[c]);
    for (int c = 0; c < 3; ++c) r.push_back(l.pressure.force[c]);
    for (int c = 0; c < 3; ++c) r.push_back(t.force[c] / q);
    for (int c = 0; c < 3; ++c) r.push_back(t.moment[c] / (q * options_.length));
    return r;
  }
  std::vector<std::string> notes() const {
    std::string patches;
    for (const auto& p : options_.patches) patches += (patches.empty() ? "" : " ") + p;
    const Vec3& r = options_.reference_point;
    return {fmt::format("loads of the fluid on patches [{}] in the mesh axes: F [N] = pressure + viscous "
                        "traction, M [N m] about ({:.9g}, {:.9g}, {:.9g}); F*_pressure = pressure part",
                        patches, r[0], r[1], r[2]),
            fmt::format(
                "C = F / (0.5 rho V^2 A), CM = M / (0.5 rho V^2 A L) with rho = {:.9g} kg/m^3, V = {:.9g} "
                "m/s, A = {:.9g} m^2, L = {:.9g} m",
                density_, options_.speed, options_.area, options_.length)};
  }

 private:
  flow::ForceSpec options_;
  Real density_;
  std::vector<Index> modelled_nodes_;
  std::vector<Vec3> modelled_traction_;
  aero::FlowLoadIntegrator loads_;
};

// ---------------------------------------------------------------------------------------------

// A number in [0, 1) from the bits of a point's coordinates and a component (splitmix64).
Real hash_unit(const Vec3& x, int component) {
  std::uint64_t h = 0x9e3779b97f4a7c15ull * static_cast<std::uint64_t>(component + 1);
  for (int k = 0; k < 3; ++k) {
    std::uint64_t bits;
    std::memcpy(&bits, &x[k], sizeof bits);
    h ^= bits + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h += 0x9e3779b97f4a7c15ull;
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
    h ^= h >> 31;
  }
  return static_cast<Real>(h >> 11) * 0x1.0p-53;
}

std::string format_seconds(double s) {
  if (s < 120) return fmt::format("{:.1f} s", s);
  if (s < 7200) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.2f} h", s / 3600);
}

// ---------------------------------------------------------------------------------------------
// Initial fields ([run] initial_field, flow/flow_case.hpp).

std::function<Vec3(const Vec3&)> initial_velocity_field(const flow::FlowCase& c, const flow::FlowDomain& d) {
  const Vec3 u0 = c.initial_velocity;
  const Real a = c.initial_perturbation * u0.norm();
  // The perturbation is a function of position (a hash of the coordinates), so it is the same on
  // any number of ranks.
  const auto perturbed = [a](const Vec3& x, Vec3 u) {
    if (a == 0) return u;
    for (int k = 0; k < 3; ++k) u[k] += a * (2 * hash_unit(x, k) - 1);
    return u;
  };
  switch (c.initial_field.kind) {
    case flow::InitialField::Kind::taylor_green: {
      const Real v0 = c.initial_field.taylor_green_velocity, l = c.initial_field.taylor_green_length;
      return [v0, l](const Vec3& x) {
        const Real sx = std::sin(x[0] / l), cx = std::cos(x[0] / l), sy = std::sin(x[1] / l),
                   cy = std::cos(x[1] / l), cz = std::cos(x[2] / l);
        return Vec3(v0 * sx * cy * cz, -v0 * cx * sy * cz, 0.0);
      };
    }
    case flow::InitialField::Kind::channel: {
      require(u0.norm() > 0, Location{c.path, 0, "run.initial_velocity"},
              "initial_field = \"channel\" takes its bulk velocity from a non-zero initial_velocity");
      Vec3 lo = Vec3::Constant(std::numeric_limits<Real>::infinity()), hi = -lo;
      for (const Vec3& x : d.global.points) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
      if (d.dm) {  // the owned nodes of every rank cover the mesh (d.global may be empty)
        for (Index n = 0; n < d.dm->num_owned; ++n) {
          const Vec3& x = d.dm->mesh.points[static_cast<std::size_t>(n)];
          lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
        }
        for (int k = 0; k < 3; ++k) lo[k] = d.dm->comm.min(lo[k]), hi[k] = d.dm->comm.max(hi[k]);
      }
      const Real centre = 0.5 * (lo[1] + hi[1]), half = 0.5 * (hi[1] - lo[1]);
      const bool power_law = c.initial_field.channel_power_law;
      const Real ub = u0.norm();
      // Divergence-free modes with f(eta) = (1 - eta^2)^2, which vanishes at the walls with its
      // slope: streamwise vortices (v, w) = (-d phi/dz, d phi/dy), phi = A f sin(b z) cos(a x), and
      // streaks (u, v) = (d chi/dy, -d chi/dx), chi = B f sin(a x) cos(b z); A b = B max|f'| / h =
      // vortices U_b: the vortices' v and the streaks' u peak at vortices U_b (the streaks' own v adds
      // a h / max|f'| times that). Laid out
      // for a channel along x with walls normal to y (periodic in x and z).
      const Real amp = c.initial_field.channel_vortices * ub;
      const Real a = 2 * M_PI * c.initial_field.channel_modes[0] / (hi[0] - lo[0]);
      const Real b = 2 * M_PI * c.initial_field.channel_modes[1] / (hi[2] - lo[2]);
      const Real max_slope = 8 / (3 * std::sqrt(3.0));  // max |f'| at eta = 1 / sqrt(3)
      const Real A = amp / b, B = amp * half / max_slope;
      return [=](const Vec3& x) {
        const Real eta = (x[1] - centre) / half;
        const Real mean = power_law ? (8.0 / 7.0) * std::pow(std::max<Real>(0, 1 - std::abs(eta)), 1.0 / 7.0)
                                    : 1.5 * (1 - eta * eta);
        Vec3 u = mean * u0;
        if (amp != 0) {
          const Real g = 1 - eta * eta, f = g * g, df = -4 * eta * g / half;  // f and df/dy
          const Real sx = std::sin(a * (x[0] - lo[0])), cx = std::cos(a * (x[0] - lo[0]));
          const Real sz = std::sin(b * (x[2] - lo[2])), cz = std::cos(b * (x[2] - lo[2]));
          u += Vec3(B * df * sx * cz, -A * f * b * cz * cx - B * f * a * cx * cz, A * df * sz * cx);
        }
        return perturbed(x, u);
      };
    }
    case flow::InitialField::Kind::uniform:
      break;
  }
  return [u0, perturbed](const Vec3& x) { return perturbed(x, u0); };
}

/// The Taylor-Green vortex's pressure rho V0^2/16 (cos 2x/L + cos 2y/L)(cos 2z/L + 2), so that the
/// first step starts from the balanced field rather than from a pressure at rest.
void set_taylor_green_pressure(const flow::FlowCase& c, const flow::FlowDomain& d, flow::FlowState& state) {
  const Real v0 = c.initial_field.taylor_green_velocity, l = c.initial_field.taylor_green_length;
  const Real q = c.flow.density * v0 * v0 / 16;
  auto hp = Kokkos::create_mirror_view(state.pressure);
  for (Index n = 0; n < d.geometry.num_nodes; ++n) {
    const Vec3& x = d.folded ? d.folded->points[static_cast<std::size_t>(n)]
                    : d.dm   ? d.dm->mesh.points[static_cast<std::size_t>(n)]
                             : d.global.points[static_cast<std::size_t>(n)];
    hp(n) = q * (std::cos(2 * x[0] / l) + std::cos(2 * x[1] / l)) * (std::cos(2 * x[2] / l) + 2);
  }
  Kokkos::deep_copy(state.pressure, hp);
}

/// The coordinate along `axis` of every node of the domain and of this rank's owned nodes.
void node_coordinates(const flow::FlowDomain& d, int axis, std::vector<Real>& all, std::vector<Real>& owned) {
  all.clear();
  owned.clear();
  if (d.folded) {
    for (const Vec3& x : d.folded->points) all.push_back(x[axis]);
    owned = all;
    return;
  }
  if (d.dm) {
    for (Index n = 0; n < d.geometry.num_owned; ++n)
      owned.push_back(d.dm->mesh.points[static_cast<std::size_t>(n)][axis]);
    // Every rank's owned coordinates (the planes need them all; their order does not matter).
    const int size = d.dm->comm.size(), mine = static_cast<int>(owned.size());
    std::vector<int> counts(size), displs(size, 0);
    MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, d.dm->comm.raw());
    for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
    all.resize(static_cast<std::size_t>(displs[size - 1] + counts[size - 1]));
    MPI_Allgatherv(owned.data(), mine, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE,
                   d.dm->comm.raw());
    return;
  }
  for (const Vec3& x : d.global.points) all.push_back(x[axis]);
  owned = all;
}

/// The global mesh's node coordinates on rank 0 (a Mesh with points only; empty elsewhere), for
/// the centrelines: the global mesh itself when the ranks hold it, else gathered. Collective.
mesh::Mesh global_points(const flow::FlowDomain& d) {
  if (!d.global.points.empty() || !d.dm) {
    mesh::Mesh m;
    if (d.dm == std::nullopt || d.dm->comm.is_root()) m.points = d.global.points;
    return m;
  }
  std::vector<Real> xyz(3 * static_cast<std::size_t>(d.dm->num_owned));
  for (Index n = 0; n < d.dm->num_owned; ++n)
    for (int k = 0; k < 3; ++k)
      xyz[3 * static_cast<std::size_t>(n) + k] = d.dm->mesh.points[static_cast<std::size_t>(n)][k];
  const std::vector<Real> all = io::gather_node_field(*d.dm, xyz.data(), 3, 0);
  mesh::Mesh m;
  for (std::size_t g = 0; 3 * g < all.size(); ++g)
    m.points.emplace_back(all[3 * g], all[3 * g + 1], all[3 * g + 2]);
  return m;
}

// ---------------------------------------------------------------------------------------------
// Stopping and continuing. SIGINT / SIGTERM only set a flag; the loop ends after the step in
// progress (every rank agrees through one reduction per step), and the run closes as at its end:
// outputs and a checkpoint written, files under their final names.

volatile std::sig_atomic_t g_flow_stop_signal = 0;
extern "C" void request_flow_stop(int signal) {
  g_flow_stop_signal = signal;
}

// The rows of an earlier segment of this run, for a restart into the same output directory: from
// <path> or, if newer (a run that was killed), <path>.partial; only rows up to the checkpoint's
// step (later ones are computed again). Read before the new writer truncates the .partial file.
// A file with other columns is not this run's: an error naming it, before anything is written.
std::vector<std::vector<double>> earlier_rows(const std::string& path,
                                              const std::vector<std::string>& columns, long up_to_step) {
  namespace fs = std::filesystem;
  std::string from;
  const std::string partial = path + ".partial";
  if (fs::exists(path)) from = path;
  if (fs::exists(partial) && (from.empty() || fs::last_write_time(partial) > fs::last_write_time(path)))
    from = partial;
  if (from.empty()) return {};
  const io::CsvTable t = io::read_csv(from);
  require(t.columns == columns, Location{from, 0, ""},
          "has other columns than this case writes: not an earlier part of this run (move it away or "
          "choose another --output-dir)");
  std::vector<std::vector<double>> rows;
  for (const auto& r : t.rows)
    if (!r.empty() && r[0] <= static_cast<double>(up_to_step)) rows.push_back(r);
  return rows;
}

}  // namespace

int run_flow_case(flow::FlowCase c, const FlowRunOptions& options, const Communicator& comm) {
  const std::string& restart = options.restart;
  const bool root = comm.is_root();
  WallTimer setup_timer;
  flow::FlowDomain d;
  flow::build_flow_domain(d, c.mesh, comm);
  // [flow.driving]: the force acts through the solver's frame (flow/driving_force.hpp).
  std::optional<flow::DrivingForce> driving;
  if (c.driving.mode != flow::DrivingSpec::Mode::none) {
    driving.emplace(c.driving, d.geometry, c.flow, comm);
    c.flow.frame = driving->frame();
  }
  flow::IncompressibleFlow solver(d.geometry, c.flow, d.layout ? &*d.layout : nullptr);
  // Wall distance and wall-model stencils, needed by an LES closure or a wall-modelled patch.
  bool needs_wall_data = c.flow.les.model != nullptr;
  for (const auto& [patch, bc] : c.flow.boundary)
    needs_wall_data = needs_wall_data || bc.wall_model == flow::BoundaryCondition::WallModel::spalding;
  if (needs_wall_data) {
    if (d.folded)
      solver.set_wall_geometry(d.global, *d.folded);
    else if (d.dm)
      solver.set_wall_geometry(*d.dm);
    else
      solver.set_wall_geometry(d.global, d.dual);
  }
  auto state = solver.make_state(initial_velocity_field(c, d));
  if (c.initial_field.kind == flow::InitialField::Kind::taylor_green) set_taylor_green_pressure(c, d, state);
  if (!restart.empty())
    flow::read_flow_checkpoint(flow::checkpoint_file_name(restart, comm), state, d.geometry, d.fingerprint);
  const ProbeSet probes = locate_probes(c.probes, d, comm);
  const auto owned_nodes = comm.sum(static_cast<long long>(d.geometry.num_owned));
  if (root) {
    fmt::print(
        "vehaero-flow: {}: {} nodes, {} elements, {} rank{}, set-up {:.2f} s{}\n", c.path, owned_nodes,
        d.num_global_elements, comm.size(), comm.size() > 1 ? "s" : "", setup_timer.seconds(),
        restart.empty() ? "" : fmt::format(", restarted at step {} (t = {:.6g})", state.step, state.time));
    if (c.flow.les.model) fmt::print("  LES closure: {}\n", c.flow.les.model->describe());
    fmt::print("  pressure: {} ({:.1f} couplings per row), matrix + preconditioner {:.3f} s\n",
               solver.pressure_solver_description(), solver.pressure_couplings_per_row(),
               solver.assembly_seconds());
    if (d.dm)
      fmt::print("{}", d.read_in_parts
                           ? "  mesh read in parts and distributed without the whole mesh on any rank "
                             "(the file's node numbering kept)\n"
                           : "  mesh built whole on every rank, then sliced and distributed: no rank "
                             "keeps the whole mesh\n");
    for (std::size_t k = 0; k < c.probes.size(); ++k) {
      const Vec3& x = probes.point[k];
      fmt::print("  probe {} at node {} ({:.6g}, {:.6g}, {:.6g})\n", c.probes[k].name, probes.node[k], x[0],
                 x[1], x[2]);
    }
    std::fflush(stdout);
  }

  // Outputs (rank 0 writes; every rank joins the gathers). After a restart the CSV histories go on
  // from the rows the earlier segment wrote up to the checkpoint's step, and a fields file that
  // exists is kept: this segment's steps go to <name>.from<step>.cgns.
  if (root) prepare_output_directory(c.output_dir);
  const bool restarted = !restart.empty();
  std::optional<io::CsvWriter> history, probe_csv, forces_csv, energy_csv;
  const auto open_csv = [&](std::optional<io::CsvWriter>& w, const std::string& path,
                            const std::vector<std::string>& columns, const std::vector<std::string>& notes) {
    std::vector<std::vector<double>> rows;
    if (restarted) rows = earlier_rows(path, columns, state.step);
    w.emplace(path, columns, notes, io::CsvWriter::round_trip);
    for (const auto& r : rows) w->write_row(r);
    if (restarted)
      fmt::print("  {}: continues {} earlier row{}\n", path, rows.size(), rows.size() == 1 ? "" : "s");
  };
  std::optional<BodyForces> forces;
  if (!c.forces.file.empty()) forces.emplace(c, d);
  std::optional<io::CgnsSolutionWriter> fields;
  // A mesh read in parts: rank 0 gathers it for the fields file, which writes it once at the start.
  std::optional<mesh::Mesh> gathered_mesh;
  if (!c.fields.empty() && d.dm && d.global.points.empty()) gathered_mesh.emplace(io::gather_mesh(*d.dm));
  if (root) {
    const std::vector<std::string> provenance = {
        fmt::format("vehaero-flow {} on {} rank(s)", c.path, comm.size())};
    if (!c.history.empty())
      open_csv(history, out_path(c, c.history),
               {"step", "time", "dt", "courant", "pressure_iterations", "pressure_residual", "kinetic_energy",
                "max_divergence", "net_outflow", "inflow", "wall_seconds"},
               {provenance[0],
                "SI units: kinetic_energy = sum 0.5 rho |u|^2 V [J]; max_divergence = "
                "max |div mdot| / (rho V) [1/s]; net_outflow, inflow [kg/s]"});
    if (!c.probes.empty()) {
      std::vector<std::string> cols = {"step", "time"};
      std::vector<std::string> notes = provenance;
      for (std::size_t k = 0; k < c.probes.size(); ++k) {
        for (const char* q : {"u", "v", "w", "p"}) cols.push_back(c.probes[k].name + "_" + q);
        const Vec3& x = probes.point[k];
        notes.push_back(
            fmt::format("probe {}: nearest node {} at ({:.9g}, {:.9g}, {:.9g}); u, v, w [m/s], p [Pa]",
                        c.probes[k].name, probes.node[k], x[0], x[1], x[2]));
      }
      open_csv(probe_csv, out_path(c, c.probes_file), cols, notes);
    }
    if (!c.fields.empty()) {
      std::string path = out_path(c, c.fields);
      if (restarted && (fs::exists(path) || fs::exists(path + ".partial"))) {
        const fs::path p(path);
        path = (p.parent_path() /
                fmt::format("{}.from{}{}", p.stem().string(), state.step, p.extension().string()))
                   .string();
        fmt::print("  fields of this segment: {} (the earlier file is kept)\n", path);
      }
      fields.emplace(path, gathered_mesh ? *gathered_mesh : d.global);
    }
    if (forces) {
      std::vector<std::string> notes = provenance;
      for (auto& n : forces->notes()) notes.push_back(n);
      open_csv(forces_csv, out_path(c, c.forces.file), BodyForces::columns(), notes);
    }
  }
  gathered_mesh.reset();  // written: not kept for the run
  // [output.statistics]: volume averages every history_interval steps, plane-averaged profiles.
  const flow::StatisticsSpec& stats = c.statistics;
  std::optional<flow::FlowIntegrator> integrator;
  std::optional<flow::PlaneStatistics> planes;
  const fv::ScalarField no_sgs;
  const auto nu_sgs = [&]() { return c.flow.les.model ? solver.subgrid_viscosity() : no_sgs; };
  Vec3 driving_impulse = Vec3::Zero();  // sum of a dt over the averaging window
  Real window = 0, window_start = -1;
  if (!stats.energy.empty()) {
    integrator.emplace(d.geometry);
    if (root)
      open_csv(
          energy_csv, out_path(c, stats.energy),
          {"step", "time", "kinetic_energy", "dissipation", "subgrid_dissipation", "enstrophy", "mean_u",
           "mean_v", "mean_w", "body_acceleration_x", "body_acceleration_y", "body_acceleration_z"},
          {fmt::format("vehaero-flow {} on {} rank(s)", c.path, comm.size()),
           "volume averages <f> = sum V f / sum V: kinetic_energy = <|u|^2>/2 [m^2/s^2]; dissipation = "
           "2 nu <S:S>, subgrid_dissipation = 2 <nu_SGS S:S> [m^2/s^3]; enstrophy = <|omega|^2>/2 [1/s^2]; "
           "mean velocity [m/s]; body_acceleration: the driving force per unit mass of the step [m/s^2]"});
  }
  if (!stats.profiles.empty()) {
    std::vector<Real> all, owned;
    node_coordinates(d, stats.axis, all, owned);
    planes.emplace(all, owned, stats.axis);
  }
  const auto write_energy = [&]() {
    const Vec3 a = driving ? driving->acceleration() : Vec3::Zero();
    const flow::FlowIntegrals fi =
        integrator->evaluate(state.velocity, nu_sgs(), c.flow.kinematic_viscosity, comm);
    if (energy_csv)
      energy_csv->write_row({static_cast<double>(state.step), state.time, fi.kinetic_energy, fi.dissipation,
                             fi.subgrid_dissipation, fi.enstrophy, fi.mean_velocity[0], fi.mean_velocity[1],
                             fi.mean_velocity[2], a[0], a[1], a[2]});
  };
  const auto write_profiles = [&]() {
    const auto rows = planes->rows(comm);  // collective
    if (!root) return;
    const char* axis_name[3] = {"x", "y", "z"};
    const Vec3 a = window > 0 ? Vec3(driving_impulse / window) : Vec3::Zero();
    io::CsvWriter w(
        out_path(c, stats.profiles), flow::PlaneStatistics::column_names(),
        {fmt::format("vehaero-flow {}: profiles along {} at t = {:.9g} (step {})", c.path,
                     axis_name[stats.axis], state.time, state.step),
         fmt::format(
             "averaged over {} samples (every {} steps) from t = {:.9g} and over the nodes of each plane "
             "(dual-volume weights): means u, v, w [m/s], covariances uu ... vw = <u_i u_j> - <u_i><u_j> "
             "[m^2/s^2], nu_sgs [m^2/s]; nodes per plane",
             planes->samples(), stats.interval, window_start),
         fmt::format(
             "mean driving acceleration over the window: ({:.9g}, {:.9g}, {:.9g}) m/s^2 over {:.9g} s", a[0],
             a[1], a[2], window)},
        io::CsvWriter::round_trip);
    for (const auto& r : rows) w.write_row(r);
    w.close();
  };

  auto write_fields = [&]() {
    const GlobalFields g = gather_fields(d, state);
    std::vector<Real> nu_sgs;  // gathered on every rank (collective), written by rank 0
    if (c.flow.les.model) {
      auto h = Kokkos::create_mirror_view(solver.subgrid_viscosity());
      Kokkos::deep_copy(h, solver.subgrid_viscosity());
      nu_sgs = gather(d, h.data());
    }
    if (root && fields) {
      fields->begin_step(state.time, static_cast<int>(state.step));
      fields->write_vector("Velocity", g.u[0].data(), g.u[1].data(), g.u[2].data(),
                           static_cast<Index>(g.u[0].size()));
      fields->write_scalar("Pressure", g.p);
      if (c.flow.les.model) fields->write_scalar("EddyViscosity", nu_sgs);
      fields->flush();  // visible as a complete file during a long run
    }
    return g;
  };
  if (!c.fields.empty()) write_fields();         // every rank joins the gather
  if (integrator && !restarted) write_energy();  // the initial field

  auto snapshot = fv::make_vector("flow_app::snapshot", d.geometry.num_nodes);
  Kokkos::deep_copy(snapshot, state.velocity);
  Real snapshot_time = state.time, change_rate = std::numeric_limits<Real>::infinity();
  const long first_step = state.step;
  const long last_step = c.steps > 0 ? c.steps : std::numeric_limits<long>::max();
  WallTimer loop_timer, interval_timer;
  long interval_steps = 0;
  bool steady = false;
  flow::StepReport r;
  PhaseTimers phase_sum;  // the steps' phases ("flow.closure", ...), for the closing split
  g_flow_stop_signal = 0;
  std::signal(SIGINT, request_flow_stop);
  std::signal(SIGTERM, request_flow_stop);
  int stop_signal = 0;
  // The last checkpoint written (or read), for the message of a diverged run.
  std::string good_checkpoint = restart;
  long good_checkpoint_step = state.step;
  while (state.step < last_step && !(c.end_time > 0 && state.time >= c.end_time * (1 - 1e-12))) {
    WallTimer step_timer;
    try {
      if (driving) {  // the force of the step needs its length: chosen here, given to advance()
        const Real dt = solver.next_dt(state);
        driving->before_step(state, dt);
        r = solver.advance(state, dt);
      } else {
        r = solver.advance(state);
      }
    } catch (const flow::DivergenceError& e) {
      // Nothing of the failed step is written: the last checkpoint holds the last good state.
      throw flow::DivergenceError(
          e.where(), e.message() + (good_checkpoint.empty()
                                        ? std::string("; no checkpoint was written before it")
                                        : fmt::format("; the last good checkpoint is {} (step {}), written "
                                                      "before it",
                                                      good_checkpoint, good_checkpoint_step)));
    }
    const double wall = step_timer.seconds();
    r.times.accumulate(phase_sum);
    ++interval_steps;
    const bool done_after =
        state.step >= last_step || (c.end_time > 0 && state.time >= c.end_time * (1 - 1e-12));

    if (c.steady_tolerance > 0 && (state.step - first_step) % c.steady_interval == 0) {
      change_rate =
          comm.max(velocity_change(state, snapshot, d.geometry.num_owned)) / (state.time - snapshot_time);
      snapshot_time = state.time;
      steady = change_rate < c.steady_tolerance;
    }
    // One rank may have the signal before another: the largest number decides for all.
    stop_signal = static_cast<int>(comm.max(static_cast<long long>(g_flow_stop_signal)));
    const bool last = done_after || steady || stop_signal != 0;
    if (!c.history.empty() && (state.step % c.history_interval == 0 || last)) {
      const Real ke = comm.sum(kinetic_energy(state, d.geometry, c.flow.density));
      if (history)
        history->write_row({static_cast<double>(state.step), state.time, r.dt, r.courant,
                            static_cast<double>(r.pressure.iterations), r.pressure.relative_residual, ke,
                            r.max_divergence, r.net_outflow, r.inflow, wall});
    }
    if (!c.probes.empty() && (state.step % c.history_interval == 0 || last)) {
      const auto v = probe_values(probes, state, comm);
      if (probe_csv) {
        std::vector<double> row = {static_cast<double>(state.step), state.time};
        row.insert(row.end(), v.begin(), v.end());
        probe_csv->write_row(row);
      }
    }
    if (integrator && (state.step % c.history_interval == 0 || last)) write_energy();
    if (planes && state.time >= stats.start_time * (1 - 1e-12)) {
      if (window_start < 0) window_start = state.time;
      if (driving) driving_impulse += r.dt * driving->acceleration();
      window += r.dt;
      if ((state.step - first_step) % stats.interval == 0)
        planes->sample(d.geometry, state.velocity, nu_sgs());
    }
    if (forces && (state.step % c.history_interval == 0 || last)) {
      const auto loads = forces->evaluate(state, solver, comm);  // collective
      if (forces_csv) forces_csv->write_row(forces->row(state, loads));
    }
    if (!c.fields.empty() && ((c.fields_interval > 0 && state.step % c.fields_interval == 0) || last))
      write_fields();
    if (!c.checkpoint.empty() && c.checkpoint_interval > 0 && state.step % c.checkpoint_interval == 0) {
      flow::write_flow_checkpoint(out_path(c, flow::checkpoint_file_name(c.checkpoint, comm)), state,
                                  d.geometry, d.fingerprint);
      if (planes) write_profiles();
      good_checkpoint = out_path(c, c.checkpoint);
      good_checkpoint_step = state.step;
    }

    if (state.step % c.progress_interval == 0 || last) {
      const double per_step = interval_timer.seconds() / static_cast<double>(interval_steps);
      interval_timer.restart();
      interval_steps = 0;
      // Steps still to go: to the step limit, or to end_time at this time step.
      double remaining = c.steps > 0 ? static_cast<double>(last_step - state.step) : 1e300;
      if (c.end_time > 0)
        remaining = std::min(remaining, std::ceil(std::max(0.0, c.end_time - state.time) / r.dt));
      if (root) {
        fmt::print(
            "step {:>7d}  t {:.6e}  dt {:.3e}  Co {:.3f}  p_iter {:>4d}  p_res {:.2e}  div {:.2e}  wall/step "
            "{:.3e} s  "
            "ETA {}{}{}\n",
            state.step, state.time, r.dt, r.courant, r.pressure.iterations, r.pressure.relative_residual,
            r.max_divergence, per_step, c.steady_tolerance > 0 ? "<= " : "",
            format_seconds(remaining * per_step),
            c.steady_tolerance > 0 && std::isfinite(change_rate) ? fmt::format("  du/dt {:.2e}", change_rate)
                                                                 : "");
        std::fflush(stdout);
      }
    }
    if (steady || stop_signal != 0) break;
  }
  std::signal(SIGINT, SIG_DFL);  // a second signal during the closing writes ends the process
  std::signal(SIGTERM, SIG_DFL);
  const double loop_seconds = loop_timer.seconds();

  // Final outputs: centrelines (rank 0 with the gathered field), checkpoint, closing the files.
  if (!c.centrelines.file.empty()) {
    const GlobalFields g = gather_fields(d, state);
    const mesh::Mesh points = global_points(d);
    if (root) write_centrelines(c, points, g, state);
  }
  if (!c.checkpoint.empty())
    flow::write_flow_checkpoint(out_path(c, flow::checkpoint_file_name(c.checkpoint, comm)), state,
                                d.geometry, d.fingerprint);
  if (planes) write_profiles();
  if (history) history->close();
  if (energy_csv) energy_csv->close();
  if (probe_csv) probe_csv->close();
  if (forces_csv) forces_csv->close();
  if (fields) fields->finalize();
  if (root) {
    const long steps = state.step - first_step;
    fmt::print("vehaero-flow: {} steps to t = {:.6g} in {} ({:.3e} s per step){}\n", steps, state.time,
               format_seconds(loop_seconds), steps > 0 ? loop_seconds / static_cast<double>(steps) : 0.0,
               c.steady_tolerance > 0 ? (steady ? fmt::format(", steady: max |du|/dt = {:.3e} < {:.3e}",
                                                              change_rate, c.steady_tolerance)
                                                : fmt::format(", NOT steady: max |du|/dt = {:.3e} >= {:.3e}",
                                                              change_rate, c.steady_tolerance))
                                      : "");
  }
  if (root && state.step > first_step) {
    const double n = static_cast<double>(state.step - first_step), total = phase_sum.seconds("flow.total");
    auto share = [&](const char* name, const char* phase) {
      const double t = phase_sum.seconds(std::string("flow.") + phase);
      return fmt::format("{} {:.3e} s ({:.0f} %)", name, t / n, total > 0 ? 100 * t / total : 0.0);
    };
    fmt::print("  per step: {}; {}; {}; {}; {}; {}; {}\n", share("closure", "closure"),
               share("momentum", "momentum"), share("predictor", "predictor"),
               share("pressure rhs", "pressure_rhs"), share("pressure solve", "pressure_solve"),
               share("correction", "correction"), share("halo", "halo"));
  }
  if (stop_signal != 0) {
    if (root)
      fmt::print("vehaero-flow: stopped by signal {} after step {} (t = {:.6g}); outputs closed{}\n",
                 stop_signal, state.step, state.time,
                 c.checkpoint.empty()
                     ? " (no [output.checkpoint]: cannot be continued)"
                     : fmt::format(", continue with --restart {}", out_path(c, c.checkpoint)));
    return 128 + stop_signal;  // the shell's convention for a process ended by a signal
  }
  // A run asked to reach a steady state that did not is a failure (the profiles are not steady).
  return c.steady_tolerance > 0 && !steady ? 2 : 0;
}

}  // namespace vehaero::coupler
