// bench_les_step: the added cost per time step of the LES closure, the wall model and the limited
// convection region (issue 4), on the truck-in-duct mesh of bench_flow_step with hexahedra.
//
// Every variant solves the same case (air, 25.1 m/s through the inlet ahead of the truck, outlet
// behind it, free-slip duct walls and road; the truck no-slip unless wall-modelled) with a FIXED
// number of ICCG iterations per pressure solve, so the pressure work is the same in all of them
// and the difference of step times is the cost of the closure / scheme alone:
//   laminar            no closure, central + 5 % upwind (the reference)
//   smagorinsky        Smagorinsky C_Sm = 0.15, Delta = V^(1/3), no damping
//   smagorinsky_vd     Smagorinsky + Van Driest damping (A+ = 26; wall distance, u_tau)
//   wale               WALE C_w = 0.325, no damping
//   smagorinsky_vd_wm  Smagorinsky + Van Driest, the vehicle patch wall-modelled (Spalding)
//   limited_front      laminar; Venkatakrishnan-limited 3rd-order upwind in a box ahead of the
//                      truck front (seed paper Section 2.3.2), central + 5 % upwind elsewhere
//   limited_all        laminar; the limited scheme on every edge
//   paper              smagorinsky_vd + limited_front (the paper's set-up)
//
//   bench_les_step [--size 1.0 | --target-nodes 100000] [--steps 30] [--warmup 5]
//                  [--iterations 200] [--variants laminar,smagorinsky,...]
//   mpiexec -np 2 bench_les_step ...   (the mesh distributed as in bench_flow_step; a limited
//                                       region that misses a rank's part hung VelocityConvection
//                                       until the fix of session 2, test_limiter_distributed)
//
// Method. All the variants' solvers are built first and then stepped INTERLEAVED: time step k
// advances every variant once, in an order rotated by one each step, so that a change of the
// machine's load (shared machine) hits every variant alike. Per variant and step: the solver's own
// phase times (flow::StepTimes: closure, momentum, predictor, pressure rhs, pressure solve,
// correction, halo, total), each the max over ranks. The added cost of a variant is the median over
// the timed steps of the paired difference x_variant(k) - x_laminar(k) (same k: seconds apart),
// with its interquartile range as the noise, for x = the whole step and for x = the step without
// the pressure solve: the pressure work is the same by construction (fixed iterations), so the
// second difference is the same cost without the noise of the largest phase. The closure formula
// alone (SubgridModel::compute, host code) is replayed on the last velocity gradient; the one-off
// set-up (set_wall_geometry: wall distance and wall-model stencils) is timed per variant, and its
// two parts once more separately.
#include <Kokkos_Core.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "support/truck_case.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/core/timer.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/fv/operators.hpp"
#include "vehaero/fv/reconstruction.hpp"
#include "vehaero/les/subgrid_model.hpp"
#include "vehaero/les/wall_model.hpp"
#include "vehaero/les/wall_units.hpp"
#include "vehaero/mesh/distributed_mesh.hpp"
#include "vehaero/mesh/dual_geometry.hpp"
#include "vehaero/mesh/halo_exchange.hpp"
#include "vehaero/mesh/partition.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"

namespace {

using namespace vehaero;

// ---- mesh and distribution: support/truck_case.hpp ----

// ---- the variants ----

struct Variant {
  std::string name;
  std::string description;
  flow::FlowSettings settings;
  bool needs_wall_data = false;
};

/// The box of the limited scheme ahead of the truck: the paper (Section 2.3.2) says only "the front
/// region of the truck"; here `length` metres upstream of the front plane, the truck's width plus
/// `side` on each side, from the road to `above` over the roof.
fv::AxisBox front_region(const mesh::TruckInDuct& t, Real length, Real side, Real above) {
  fv::AxisBox b;
  b.min = Vec3(t.truck.hi[0], t.truck.lo[1] - side, t.domain.lo[2]);
  b.max = Vec3(t.truck.hi[0] + length, t.truck.hi[1] + side, t.truck.hi[2] + above);
  return b;
}

const std::vector<std::string> kAllVariants = {
    "laminar",           "smagorinsky",   "smagorinsky_vd", "wale",
    "smagorinsky_vd_wm", "limited_front", "limited_all",    "paper"};

Variant make_variant(const std::string& name, const flow::FlowSettings& base, const fv::AxisBox& front) {
  Variant v;
  v.name = name;
  v.settings = base;
  auto& s = v.settings;
  auto smagorinsky = [] {
    return std::make_shared<les::SmagorinskyModel>(0.15, std::make_unique<les::CubeRootVolumeWidth>());
  };
  auto smagorinsky_vd = [] {
    return std::make_shared<les::SmagorinskyModel>(
        0.15,
        std::make_unique<les::VanDriestDampedWidth>(std::make_unique<les::CubeRootVolumeWidth>(), 26.0));
  };
  auto limited = [&s](const fv::AxisBox& region) {
    s.convection.scheme = fv::ConvectionScheme::upwind3_limited;
    s.convection.region = region;  // limiter_K = 5, kappa = 1/3: the defaults
  };
  if (name == "laminar") {
    v.description = "no closure, central + 5 % upwind";
  } else if (name == "smagorinsky") {
    s.les.model = smagorinsky();
  } else if (name == "smagorinsky_vd") {
    s.les.model = smagorinsky_vd();
  } else if (name == "wale") {
    s.les.model = std::make_shared<les::WaleModel>();
  } else if (name == "smagorinsky_vd_wm") {
    s.les.model = smagorinsky_vd();
    s.boundary["vehicle"] = flow::BoundaryCondition::wall_modelled();
    v.description = "vehicle wall-modelled (Spalding); ";
  } else if (name == "limited_front") {
    limited(front);
    v.description = "laminar, limited 3rd-order upwind ahead of the truck";
  } else if (name == "limited_all") {
    limited(fv::AxisBox::everywhere());
    v.description = "laminar, limited 3rd-order upwind everywhere";
  } else if (name == "paper") {
    s.les.model = smagorinsky_vd();
    limited(front);
    v.description = "limited region ahead of the truck; ";
  } else {
    throw Error(
        fmt::format("--variants: unknown variant '{}' (known: {})", name, fmt::join(kAllVariants, ", ")));
  }
  if (s.les.model) v.description += s.les.model->describe();
  v.needs_wall_data = s.les.model && s.les.model->needs_wall_data();
  for (const auto& [patch, bc] : s.boundary)
    v.needs_wall_data = v.needs_wall_data || bc.wall_model == flow::BoundaryCondition::WallModel::spalding;
  return v;
}

std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  if (!(in >> a >> b >> c)) return "unknown";
  return a + " " + b + " " + c;
}

double max_speed(const fv::VectorField& u, Index num_owned, const Communicator& comm) {
  Real m = 0;
  Kokkos::parallel_reduce(
      "bench::max_speed", Kokkos::RangePolicy<fv::ExecSpace>(0, num_owned),
      KOKKOS_LAMBDA(const Index n, Real& v) {
        const Real s = std::sqrt(u(n, 0) * u(n, 0) + u(n, 1) * u(n, 1) + u(n, 2) * u(n, 2));
        v = s > v ? s : v;
      },
      Kokkos::Max<Real>(m));
  return comm.max(m);
}

/// The phases of flow::StepTimes, in its order, with the names of the report.
struct PhaseField {
  const char* name;
  Real flow::StepTimes::*field;
};
const PhaseField kPhases[] = {
    {"closure", &flow::StepTimes::closure},
    {"momentum", &flow::StepTimes::momentum},
    {"predictor", &flow::StepTimes::predictor},
    {"p rhs", &flow::StepTimes::pressure_rhs},
    {"p solve", &flow::StepTimes::pressure_solve},
    {"correction", &flow::StepTimes::correction},
    {"halo", &flow::StepTimes::halo},
    {"total", &flow::StepTimes::total},
};

/// Every phase of one step, the max over ranks of each (one reduction per phase).
flow::StepTimes max_over_ranks(const flow::StepTimes& t, const Communicator& comm) {
  flow::StepTimes m;
  for (const auto& p : kPhases) m.*(p.field) = comm.max(t.*(p.field));
  return m;
}

struct Result {
  std::vector<flow::StepTimes> steps;  ///< per timed step, each phase the max over ranks
  double construct_seconds = 0;        ///< IncompressibleFlow constructor
  double assembly_seconds = 0;         ///< of which: boundary, region, pressure matrix + ICC
  double wall_setup_seconds = 0;       ///< set_wall_geometry
  double closure_replay_seconds = 0;   ///< SubgridModel::compute alone, median of the repeats
  double max_u = 0, max_nu_sgs = 0, mean_nu_sgs = 0, max_u_tau = 0, max_divergence = 0;
  GlobalIndex region_edges = 0;

  std::vector<double> series(Real flow::StepTimes::*field) const {
    std::vector<double> out;
    for (const auto& t : steps) out.push_back(t.*field);
    return out;
  }
  /// Step time without the pressure solve.
  std::vector<double> without_solve() const {
    std::vector<double> out;
    for (const auto& t : steps) out.push_back(t.total - t.pressure_solve);
    return out;
  }
};

/// Median and interquartile range of a - b, element by element (paired steps).
std::pair<double, double> paired_difference(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) d[k] = a[k] - b[k];
  return {quantile(d, 0.5), quantile(d, 0.75) - quantile(d, 0.25)};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "LES cost per step on the truck-in-duct mesh (hexahedra): closures, wall model, limited region"};
  double courant = 0.5;
  bench::TruckMeshArguments mesh_args;
  int steps = 30, warmup = 5, iterations = 200, closure_repeats = 20;
  double region_length = 5.0, region_side = 1.5, region_above = 1.0;
  std::string variant_list = fmt::format("{}", fmt::join(kAllVariants, ","));
  mesh_args.add_to(app);
  app.add_option("--steps", steps, "timed time steps per variant")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--warmup", warmup, "untimed steps first")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--iterations", iterations, "fixed ICCG iterations per pressure solve")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--variants", variant_list, "comma-separated list of variants")->capture_default_str();
  app.add_option("--courant", courant, "target Courant number of the time step")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--region-length", region_length, "limited region: metres ahead of the truck front")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--region-side", region_side, "limited region: metres beyond each side of the truck")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--region-above", region_above, "limited region: metres above the roof")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--closure-repeats", closure_repeats, "repetitions of the replayed closure evaluation")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    Environment env(argc, argv);
    const Communicator comm = env.world();
    const bool root = comm.is_root();
    auto say = [&](const std::string& s) {
      if (root) {
        std::fputs(s.c_str(), stdout);
        std::fflush(stdout);
      }
    };
    const std::string load_start = load_average();

    mesh::TruckInDuctOptions options;
    options.elements =
        mesh::TruckMeshElements::hexa;  // as measured in docs/performance.md (the tetrahedral mesh runs too)
    mesh_args.apply_size(options);

    WallTimer setup;
    bench::TruckProblem p;
    bench::build_truck_problem(p, options, comm, bench::numbering_from_name(mesh_args.numbering));
    const fv::Geometry& g = p.geometry;
    say(fmt::format(
        "bench_les_step: truck in duct, size {:.4f}, hexahedra: {} nodes, {} edges, {} rank(s), numbering "
        "{}; "
        "mesh + partition + geometry {:.2f} s\n",
        options.spacing.size, p.global_nodes, p.global_edges, comm.size(), mesh_args.numbering,
        setup.seconds()));
    say(fmt::format("  load average at start (1, 5, 15 min): {}\n", load_start));

    const auto base = bench::truck_headwind_settings(iterations, courant);
    const auto front = front_region(p.truck, region_length, region_side, region_above);
    std::vector<Variant> variants;
    for (const auto& name : split_list(variant_list)) variants.push_back(make_variant(name, base, front));
    require(!variants.empty(), "--variants: the list is empty");
    say(fmt::format(
        "  limited region ahead of the truck: x [{:.2f}, {:.2f}], y [{:.2f}, {:.2f}], z [{:.2f}, {:.2f}] m\n",
        front.min[0], front.max[0], front.min[1], front.max[1], front.min[2], front.max[2]));

    // ---- set-up of every variant ----
    require(!variants.empty(), "--variants: no variant can run");
    const auto laminar_it =
        std::find_if(variants.begin(), variants.end(), [](const Variant& v) { return v.name == "laminar"; });
    const int laminar = laminar_it == variants.end() ? -1 : static_cast<int>(laminar_it - variants.begin());

    const std::size_t nv = variants.size();
    std::vector<std::unique_ptr<flow::IncompressibleFlow>> solvers;
    std::vector<flow::FlowState> states;
    std::vector<Result> results(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      comm.barrier();
      WallTimer t;
      solvers.push_back(std::make_unique<flow::IncompressibleFlow>(g, variants[v].settings,
                                                                   p.layout ? &*p.layout : nullptr));
      comm.barrier();
      results[v].construct_seconds = comm.max(t.seconds());
      if (variants[v].needs_wall_data) {
        t.restart();
        if (p.dm)
          solvers[v]->set_wall_geometry(*p.dm);
        else
          solvers[v]->set_wall_geometry(p.truck.mesh, p.dual);
        comm.barrier();
        results[v].wall_setup_seconds = comm.max(t.seconds());
      }
      states.push_back(solvers[v]->make_state([](const Vec3&) { return Vec3(-25.1, 0, 0); }));
      results[v].assembly_seconds = comm.max(solvers[v]->assembly_seconds());
      if (variants[v].settings.convection.scheme == fv::ConvectionScheme::upwind3_limited) {
        // Edges whose midpoint is in the region (the solver's criterion), on the global dual.
        const auto& region = variants[v].settings.convection.region;
        GlobalIndex count = 0;
        for (const auto& e : p.dual.edges) {
          const Vec3 mid = 0.5 * (p.truck.mesh.points[static_cast<std::size_t>(e[0])] +
                                  p.truck.mesh.points[static_cast<std::size_t>(e[1])]);
          count += region.contains(mid) ? 1 : 0;
        }
        results[v].region_edges = count;
      }
    }

    // ---- the interleaved steps ----
    for (int k = 0; k < warmup + steps; ++k) {
      const bool timed = k >= warmup;
      for (std::size_t r = 0; r < nv; ++r) {
        const std::size_t v = (r + static_cast<std::size_t>(k)) % nv;  // rotated order
        comm.barrier();
        const auto report = solvers[v]->advance(states[v]);
        results[v].max_divergence =
            std::max(results[v].max_divergence, static_cast<double>(report.max_divergence));
        const auto times = max_over_ranks(report.times, comm);
        if (timed) results[v].steps.push_back(times);
      }
      if (k == warmup - 1 || (k + 1) % 10 == 0 || k + 1 == warmup + steps)
        say(fmt::format("  step {} of {} done ({} warm-up), load average {}\n", k + 1, warmup + steps, warmup,
                        load_average()));
    }
    const std::string load_end = load_average();

    // ---- set-up parts, closure replay, flow sanity ----
    auto grad = fv::make_tensor("bench::grad_u", g.num_nodes);
    std::vector<Real> nu_out(static_cast<std::size_t>(g.num_nodes));
    std::optional<les::WallUnits> wall_units;  // the Van Driest wall distance, for the replay
    double wall_distance_seconds = 0, stencil_seconds = 0;
    const bool any_wall =
        std::any_of(variants.begin(), variants.end(), [](const Variant& v) { return v.needs_wall_data; });
    if (any_wall) {
      // The two parts of set_wall_geometry, once more on their own: the wall distance (les::WallUnits:
      // extract + gather the vehicle triangles, BVH, nearest wall of every node) and the
      // wall-model stencil (first off-wall node of every vehicle node).
      const std::vector<std::string> walls = {"vehicle"};
      comm.barrier();
      WallTimer t;
      if (p.dm)
        wall_units.emplace(*p.dm, walls);
      else
        wall_units.emplace(p.truck.mesh, walls);
      comm.barrier();
      wall_distance_seconds = comm.max(t.seconds());
      t.restart();
      const auto stencil = p.dm ? les::build_wall_model_stencil(p.dm->geometry, p.dm->mesh.points, walls)
                                : les::build_wall_model_stencil(p.dual, p.truck.mesh.points, walls);
      comm.barrier();
      stencil_seconds = comm.max(t.seconds());
    }
    auto volume = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g.volume);
    for (std::size_t v = 0; v < nv; ++v) {
      auto& res = results[v];
      res.max_u = max_speed(states[v].velocity, g.num_owned, comm);
      auto nu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solvers[v]->subgrid_viscosity());
      Real nu_max = 0, nu_sum = 0;
      for (Index n = 0; n < g.num_owned; ++n) {
        nu_max = std::max(nu_max, nu(n));
        nu_sum += nu(n);
      }
      res.max_nu_sgs = comm.max(nu_max);
      res.mean_nu_sgs = comm.sum(nu_sum) / static_cast<double>(p.global_nodes);
      const auto& ut = solvers[v]->friction_velocity();
      Real ut_max = 0;
      for (Index n = 0; n < g.num_owned && static_cast<std::size_t>(n) < ut.size(); ++n)
        ut_max = std::max(ut_max, ut[static_cast<std::size_t>(n)]);
      res.max_u_tau = comm.max(ut_max);
      const auto& model = variants[v].settings.les.model;
      if (model) {
        // What advance() evaluates for the closure (incompressible_flow.cpp): compute() on the nodal
        // gradient of u^n at every local node, with the wall distance and u_tau when damped.
        fv::least_squares_gradient(g, states[v].velocity, grad);
        les::SubgridInputs in;
        in.num_nodes = g.num_nodes;
        in.velocity_gradient = les::NodalTensor::component_major(grad.data(), g.num_nodes);
        in.volume = volume.data();
        in.kinematic_viscosity = variants[v].settings.kinematic_viscosity;
        if (model->needs_wall_data()) {
          in.wall_distance = wall_units->wall_distance().data();
          in.friction_velocity = ut.data();
        }
        model->compute(in, nu_out.data());  // first call: page in
        std::vector<double> times;
        for (int r = 0; r < closure_repeats; ++r) {
          comm.barrier();
          WallTimer t;
          model->compute(in, nu_out.data());
          times.push_back(comm.max(t.seconds()));
        }
        res.closure_replay_seconds = quantile(times, 0.5);
      }
    }

    // ---- report ----
    const double cores = comm.size();
    const Result* lam = laminar >= 0 ? &results[static_cast<std::size_t>(laminar)] : nullptr;
    const double lam_step = lam ? quantile(lam->series(&flow::StepTimes::total), 0.5) : 0.0;
    say(fmt::format(
        "\n{} timed steps per variant (after {} warm-up), interleaved; {} fixed ICCG iterations per "
        "pressure solve; Courant {}; load average at end: {}\n",
        steps, warmup, iterations, courant, load_end));
    say(fmt::format(
        "medians over the timed steps; 'added' = median of the paired per-step difference to laminar "
        "(IQR in brackets);\n'w/o solve' = the step without its pressure solve (the same {}-iteration "
        "work in every variant)\n",
        iterations));
    say(fmt::format("{:<18} {:>8} {:>10} {:>20} {:>7} {:>9} {:>20} {:>7}\n", "variant", "s/step", "node-st/s",
                    "added s/step", "added", "w/o solve", "added w/o solve", "added"));
    say(fmt::format("{:<18} {:>8} {:>10} {:>20} {:>7} {:>9} {:>20} {:>7}\n", "", "", "per core", "(IQR)", "%",
                    "s", "s (IQR)", "%"));
    for (std::size_t v = 0; v < nv; ++v) {
      const auto& res = results[v];
      const auto total = res.series(&flow::StepTimes::total);
      const auto rest = res.without_solve();
      const double med = quantile(total, 0.5);
      std::string added = "-", added_pct = "-", added_rest = "-", added_rest_pct = "-";
      if (lam && &res != lam) {
        const auto [d, iqr] = paired_difference(total, lam->series(&flow::StepTimes::total));
        const auto [dr, iqr_r] = paired_difference(rest, lam->without_solve());
        added = fmt::format("{:+.4f} ({:.4f})", d, iqr);
        added_pct = fmt::format("{:+.1f}", 100 * d / lam_step);
        added_rest = fmt::format("{:+.4f} ({:.4f})", dr, iqr_r);
        added_rest_pct = fmt::format("{:+.1f}", 100 * dr / lam_step);
      }
      say(fmt::format("{:<18} {:>8.4f} {:>10.3e} {:>20} {:>7} {:>9.4f} {:>20} {:>7}\n", variants[v].name, med,
                      static_cast<double>(p.global_nodes) / med / cores, added, added_pct,
                      quantile(rest, 0.5), added_rest, added_rest_pct));
    }
    say("\nper-phase split (flow::StepTimes), median seconds per step, max over ranks:\n");
    std::string header = fmt::format("{:<18}", "variant");
    for (const auto& ph : kPhases) header += fmt::format(" {:>10}", ph.name);
    say(header + fmt::format(" {:>10}\n", "SGS replay"));
    for (std::size_t v = 0; v < nv; ++v) {
      std::string line = fmt::format("{:<18}", variants[v].name);
      for (const auto& ph : kPhases)
        line += fmt::format(" {:>10.5f}", quantile(results[v].series(ph.field), 0.5));
      say(line + fmt::format(" {:>10.5f}\n", results[v].closure_replay_seconds));
    }
    if (lam) {
      say("\nper-phase added cost vs laminar (median of the paired differences, seconds per step):\n");
      say(header + "\n");
      for (std::size_t v = 0; v < nv; ++v) {
        if (&results[v] == lam) continue;
        std::string line = fmt::format("{:<18}", variants[v].name);
        for (const auto& ph : kPhases)
          line += fmt::format(" {:>+10.5f}",
                              paired_difference(results[v].series(ph.field), lam->series(ph.field)).first);
        say(line + "\n");
      }
    }
    say("\none-off set-up (max over ranks):\n");
    for (std::size_t v = 0; v < nv; ++v)
      say(fmt::format(
          "  {:<18} solver construction {:.4f} s (assembly {:.4f} s), set_wall_geometry {:.4f} s{}\n",
          variants[v].name, results[v].construct_seconds, results[v].assembly_seconds,
          results[v].wall_setup_seconds,
          results[v].region_edges > 0 ? fmt::format(", {} of {} edges in the limited region",
                                                    static_cast<long long>(results[v].region_edges),
                                                    static_cast<long long>(p.global_edges))
                                      : ""));
    if (any_wall)
      say(
          fmt::format("  its parts, again on their own: wall distance (les::WallUnits, vehicle) {:.4f} s, "
                      "wall-model stencil {:.4f} s\n",
                      wall_distance_seconds, stencil_seconds));
    say("\nflow after the steps (sanity):\n");
    for (std::size_t v = 0; v < nv; ++v)
      say(fmt::format(
          "  {:<18} t = {:.4e} s, max |u| = {:.4g} m/s, largest divergence {:.2e} 1/s, nu_SGS mean "
          "{:.3e} max {:.3e} m^2/s, max u_tau = {:.3g} m/s  [{}]\n",
          variants[v].name, states[v].time, results[v].max_u, results[v].max_divergence,
          results[v].mean_nu_sgs, results[v].max_nu_sgs, results[v].max_u_tau, variants[v].description));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_les_step: error: %s\n", e.what());
    return 1;
  }
}
