// The reduced turbulent channels through the case file and the run layer (what vehaero-flow runs for
// examples/channel/retau180_*.toml and retau2000_wm_*.toml): the mesh clustered at both walls, the
// bulk velocity held by the driving force, the power-law start with vortices, the plane profiles.
// The runs are seconds long, transitional and not statistically steady; what they check holds at
// every instant, so also for any window: with the bulk velocity held, the momentum the force puts
// in is what the walls take out (x-momentum of a periodic channel: pressure and convection are
// periodic and conservative), so the mean force per unit mass a over the window balances the mean
// wall stress, a h = tau_w / rho (the identity the full cases use to report u_tau).
#include <algorithm>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "test_support.hpp"
#include "vehaero/coupler/flow_run.hpp"
#include "vehaero/flow/flow_case.hpp"
#include "vehaero/io/csv_writer.hpp"
#include "vehaero/les/wall_law.hpp"

using namespace vehaero;
using Catch::Matchers::ContainsSubstring;

namespace {

/// The x component of "mean driving acceleration over the window: (ax, ay, az)" in the profiles' notes.
Real window_acceleration(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("# mean driving acceleration", 0) == 0) return std::stod(line.substr(line.find('(') + 1));
  return std::nan("");
}

struct WallRows {
  Real y1_lower, u1_lower, y1_upper, u1_upper;  // first off-wall plane of each wall: distance, mean u
  std::size_t planes;
};

WallRows wall_rows(const io::CsvTable& t) {
  const auto y = t.column("coordinate"), u = t.column("u");
  auto rows = t.rows;
  std::sort(rows.begin(), rows.end(), [y](const auto& a, const auto& b) { return a[y] < b[y]; });
  const std::size_t n = rows.size();
  return {rows[1][y] - rows[0][y], rows[1][u], rows[n - 1][y] - rows[n - 2][y], rows[n - 2][u], n};
}

flow::FlowCase run_case(const char* file, const char* scratch) {
  const auto dir = test::scratch_dir(scratch);
  flow::FlowCase c = flow::read_flow_case((test::source_dir() / "tests/les_benchmarks" / file).string());
  c.output_dir = dir.string();
  REQUIRE(coupler::run_flow_case(c, {}, Communicator::self()) == 0);
  return c;
}

}  // namespace

TEST_CASE("wall-resolved channel, Re_tau 178, 8 x 24 x 8 to t = 2: the force balances the wall stress",
          "[les_benchmarks][channel]") {
  const flow::FlowCase c = run_case("channel_resolved_reduced.toml", "channel_resolved_reduced");
  const auto dir = std::filesystem::path(c.output_dir);
  const auto profiles = io::read_csv((dir / "profiles.csv").string());
  const WallRows w = wall_rows(profiles);
  REQUIRE(w.planes == 25);
  // The clustered mesh: the first plane off each wall at the asked 2 / 178.12 (y+ = 2 at u_tau = 1).
  CHECK(std::abs(w.y1_lower - 0.011228385358) < 1e-12);
  CHECK(std::abs(w.y1_upper - 0.011228385358) < 1e-12);
  // The flow moved: streamwise fluctuations of order 1 m/s near the walls (0.25 - 0.85 m^2/s^2 in
  // the first planes, measured), not a laminar profile.
  Real uu_max = 0;
  for (const auto& r : profiles.rows) uu_max = std::max(uu_max, r[profiles.column("uu")]);
  CHECK(uu_max > 0.1);
  // The balance on the median dual: the force acts on the nodes whose velocity is not prescribed,
  // i.e. on the volume 2h - y1 (the wall nodes' dual cells are y1 / 2 thick), and a wall takes
  // nu (u1 - 0) / y1 per unit area (no subgrid model here; the edge between a wall node and the one
  // above it is normal to the wall, and the dual faces of those edges tile the wall). Both are
  // linear in u, so the window means obey it with the mean u1 of the profiles (sampled every step).
  const Real a = window_acceleration((dir / "profiles.csv").string());
  const Real nu = c.flow.kinematic_viscosity;
  const Real tau = 0.5 * nu * (w.u1_lower / w.y1_lower + w.u1_upper / w.y1_upper);
  const Real force = a * (1.0 - 0.5 * w.y1_lower);  // a (2h - y1) / 2, h = 1
  INFO("a = " << a << ", a (h - y1/2) = " << force << ", nu <u1> / y1 = " << tau);
  // Measured 1.7e-5 relative: the bulk velocity drifts by the controller's per-step residual over
  // the window and the force is dt-weighted while the profiles are per-step; bound 6x that.
  CHECK(std::abs(force / tau - 1) < 1e-4);
  CHECK(a > 0.26);  // above the laminar 3 nu U_b / h^2 = 0.264: the start is turbulent-like (0.66 measured)
  // The bulk velocity is held: every step's dual-volume average is U_b (to the controller's 3.6e-3
  // relative in the first steps, from the power-law start's own node average).
  const auto energy = io::read_csv((dir / "energy.csv").string());
  for (const auto& r : energy.rows) {
    REQUIRE(std::isfinite(r[energy.column("kinetic_energy")]));
    if (r[energy.column("time")] > 0.1) CHECK(std::abs(r[energy.column("mean_u")] / 15.679 - 1) < 1e-4);
  }
}

TEST_CASE("wall-modelled channel, Re_tau 1995, 12^3 to t = 3: the force balances the modelled wall stress",
          "[les_benchmarks][channel]") {
  const flow::FlowCase c = run_case("channel_wm_reduced.toml", "channel_wm_reduced");
  const auto dir = std::filesystem::path(c.output_dir);
  const auto profiles = io::read_csv((dir / "profiles.csv").string());
  const WallRows w = wall_rows(profiles);
  REQUIRE(w.planes == 13);
  // Every node's velocity is free (the wall nodes slip tangentially under the modelled stress), so
  // a h = <u_tau^2> of the wall model. The law applied to the mean first-node velocity gives that
  // u_tau up to the law's curvature over the fluctuations of u1 (Jensen), small at these intensities.
  const Real a = window_acceleration((dir / "profiles.csv").string());
  const les::SpaldingLaw law(0.41, 5.2);
  const Real nu = c.flow.kinematic_viscosity;
  const Real ut_law = 0.5 * (law.friction_velocity(w.u1_lower, w.y1_lower, nu) +
                             law.friction_velocity(w.u1_upper, w.y1_upper, nu));
  const Real ut_force = std::sqrt(a * 1.0);
  INFO("u_tau from the force " << ut_force << ", from the law at <u1> " << ut_law);
  // Measured 3.3e-4 relative; bound 6x that. A wall stress off by the dual area, by rho or by the
  // direction of the tangential velocity would break it by far more.
  CHECK(std::abs(ut_force / ut_law - 1) < 2e-3);
  // Against Lee & Moser's u_tau (1 for this U_b and nu): 0.950 measured over t in [1, 3] from the
  // power-law start (the first node at y+ = 332 sits in the log layer, where the power law and the
  // log law are close); bound: twice that error.
  CHECK(std::abs(ut_force - 1.0) < 0.1);
}

TEST_CASE("laminar channel on the clustered mesh: the wall stress on tetrahedra is the hexahedra's",
          "[les_benchmarks][channel]") {
  // The viscous wall flux on cells 70 times longer than high at the wall, hexahedra against six Kuhn
  // tetrahedra per cell (whose edges from the wall cross the first cell diagonally): the force that
  // holds U_b = 1 over t in [0.5, 1] from the parabola. Measured 0.0605533 (hexa) and 0.0606198
  // (tetra): 0.11 % apart, bound 0.5 %; both 1 % above 3 nu U_b / h^2 = 0.06 (the node-sampled
  // parabola's discrete bulk and the adjustment of the first steps), bound 2 %.
  flow::FlowCase hexa = run_case("channel_laminar_clustered.toml", "channel_laminar_clustered_hexa");
  flow::FlowCase tetra = flow::read_flow_case(
      (test::source_dir() / "tests/les_benchmarks/channel_laminar_clustered.toml").string());
  tetra.mesh.box.elements = mesh::BoxElements::tetra;
  tetra.output_dir = test::scratch_dir("channel_laminar_clustered_tetra").string();
  REQUIRE(coupler::run_flow_case(tetra, {}, Communicator::self()) == 0);
  const Real a_hexa = window_acceleration((std::filesystem::path(hexa.output_dir) / "profiles.csv").string());
  const Real a_tetra =
      window_acceleration((std::filesystem::path(tetra.output_dir) / "profiles.csv").string());
  INFO("force: hexa " << a_hexa << ", tetra " << a_tetra);
  CHECK(std::abs(a_tetra / a_hexa - 1) < 5e-3);
  CHECK(std::abs(a_hexa / 0.06 - 1) < 0.02);
  CHECK(std::abs(a_tetra / 0.06 - 1) < 0.02);
}

TEST_CASE("channel case keys: bad end_cell_size and [run.channel] are refused naming the key",
          "[les_benchmarks][channel]") {
  std::ifstream in((test::source_dir() / "tests/les_benchmarks/channel_resolved_reduced.toml").string());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string base = ss.str();
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = base;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    t.replace(at, from.size(), to);
    const auto path = test::scratch_dir("channel_keys") / "case.toml";
    std::ofstream(path) << t;
    return path.string();
  };
  const std::string cell = "end_cell_size = [0, 0.011228385358, 0]";
  CHECK_THROWS_WITH(
      flow::read_flow_case(with(cell, "end_cell_size = [0, 0.1, 0]")),
      ContainsSubstring("end_cell_size") && ContainsSubstring("not below the uniform cell size"));
  CHECK_THROWS_WITH(flow::read_flow_case(with(cell, cell + "\ngrading = [1, 2, 1]")),
                    ContainsSubstring("end_cell_size") && ContainsSubstring("also has a grading"));
  CHECK_THROWS_WITH(flow::read_flow_case(with(cell, "end_cell_size = [0, -0.01, 0]")),
                    ContainsSubstring("end_cell_size"));
  const std::string channel = "channel = { profile = \"power_law\", vortices = 0.1, modes = [2, 3] }";
  CHECK_THROWS_WITH(flow::read_flow_case(with(channel, "channel = { profile = \"plug\" }")),
                    ContainsSubstring("profile") && ContainsSubstring("power_law"));
  CHECK_THROWS_WITH(flow::read_flow_case(with(channel, "channel = { modes = [2.5, 3] }")),
                    ContainsSubstring("modes") && ContainsSubstring("integers"));
  CHECK_THROWS_WITH(flow::read_flow_case(with("initial_field = \"channel\"", "initial_field = \"uniform\"")),
                    ContainsSubstring("[run.channel] is for initial_field"));
}
