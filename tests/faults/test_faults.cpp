// Faults in a run: a diverging flow stops with a message that names the step, the time, the field
// and the node's coordinates (the same on every rank); truncated or foreign checkpoints, CGNS and
// .tir files are refused with their names; an output directory that cannot be written is reported.
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "error_message.hpp"
#include "test_support.hpp"
#include "vehaero/core/atomic_file.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/flow/flow_case.hpp"
#include "vehaero/flow/flow_checkpoint.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/io/cgns.hpp"
#include "vehaero/mesh/box.hpp"
#include "vehaero/tyre/magic_formula.hpp"

using Catch::Matchers::ContainsSubstring;
using vehaero::test::error_of;
namespace fs = std::filesystem;
using namespace vehaero;

namespace {

const fs::path kSourceDir = VEHAERO_SOURCE_DIR;
const fs::path kDivergingCase = kSourceDir / "tests" / "faults" / "diverging_cavity.toml";
const fs::path kTir = kSourceDir / "examples" / "tyres" / "truck_315_80R22.5_pac2002.tir";

// The first `fraction` of a file's bytes, copied to `to`.
void copy_truncated(const fs::path& from, const fs::path& to, double fraction) {
  std::ifstream in(from, std::ios::binary);
  std::stringstream all;
  all << in.rdbuf();
  const std::string bytes = all.str();
  std::ofstream(to, std::ios::binary) << bytes.substr(0, static_cast<std::size_t>(fraction * bytes.size()));
}

// The largest |u| or NaN/Inf flag of the owned nodes, on every rank.
bool all_finite(const flow::FlowState& st, Index owned, const Communicator& comm) {
  auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.velocity);
  auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.pressure);
  bool ok = true;
  for (Index n = 0; n < owned; ++n)
    ok = ok && std::isfinite(u(n, 0)) && std::isfinite(u(n, 1)) && std::isfinite(u(n, 2)) &&
         std::isfinite(p(n));
  return !comm.any(!ok);
}

}  // namespace

TEST_CASE("a diverging flow stops with the step, time, field and the node's coordinates", "[faults]") {
  const Communicator comm;
  flow::FlowCase c = flow::read_flow_case(kDivergingCase.string());
  // With the speed limit (100 x the lid speed), and with NaN / Inf alone (ratio 0).
  const Real ratio = GENERATE(100.0, 0.0);
  c.flow.max_speed_ratio = ratio;
  flow::FlowDomain d;
  flow::build_flow_domain(d, c.mesh, comm);
  flow::IncompressibleFlow solver(d.geometry, c.flow, d.layout ? &*d.layout : nullptr);
  auto state = solver.make_state([](const Vec3&) { return Vec3::Zero(); });
  std::string message;
  long failed_step = -1;
  for (int k = 0; k < 5000 && message.empty(); ++k) {
    // Every state the guard let through is finite (the guard cannot be late by more than a step).
    REQUIRE(all_finite(state, d.geometry.num_owned, comm));
    try {
      solver.advance(state);
    } catch (const flow::DivergenceError& e) {
      message = e.what();
      failed_step = state.step;
    }
  }
  INFO(message);
  REQUIRE(!message.empty());
  // "the flow diverged at step N (t = T s): field velocity: ... at the node at (x, y, z) m"
  const std::regex pattern(
      R"(diverged at step (\d+) \(t = ([-0-9.e+]+) s\): field (velocity|pressure):.* at the node at \(([-0-9.e+]+), ([-0-9.e+]+), ([-0-9.e+]+)\) m)");
  std::smatch m;
  REQUIRE(std::regex_search(message, m, pattern));
  CHECK(std::stol(m[1]) == failed_step);
  if (ratio > 0)
    CHECK_THAT(message, ContainsSubstring("more than 100 times the flow's velocity scale 1 m/s"));
  else
    CHECK(std::regex_search(message, std::regex(R"((u_[xyz]|p) = -?(nan|inf)|\|u\| overflows)")));
  // Fixed dt = 1 s: the time of step N is N s.
  CHECK(std::stod(m[2]) == static_cast<double>(failed_step));
  // The coordinates are those of a mesh node (printed with 6 significant digits).
  const Vec3 x(std::stod(m[4]), std::stod(m[5]), std::stod(m[6]));
  // (On several ranks each holds its part of the mesh: the nearest over all ranks' nodes.)
  double nearest = 1e300;
  for (const Vec3& node : d.dm ? d.dm->mesh.points : d.global.points)
    nearest = std::min(nearest, (node - x).norm());
  CHECK(comm.min(nearest) < 1e-5);
  // Every rank throws the same message: compare lengths and a character sum across the ranks.
  double checksum = 0;
  for (const char ch : message) checksum += static_cast<unsigned char>(ch);
  CHECK(comm.max(checksum) == comm.min(checksum));
  CHECK(comm.max(static_cast<double>(message.size())) == comm.min(static_cast<double>(message.size())));
}

TEST_CASE("the divergence guard leaves a stable flow alone", "[faults]") {
  // The same cavity at a stable step (Courant 0.5, viscous): 100 steps without a guard error, so
  // the speed limit (100 x the lid speed) is not a false alarm for an ordinary run.
  const Communicator comm;
  flow::FlowCase c = flow::read_flow_case(kDivergingCase.string());
  c.flow.kinematic_viscosity = 0.01;
  c.flow.upwind_fraction = 0.05;
  c.flow.time_step.mode = flow::TimeStepSettings::Mode::courant;
  c.flow.time_step.target_courant = 0.5;
  flow::FlowDomain d;
  flow::build_flow_domain(d, c.mesh, comm);
  flow::IncompressibleFlow solver(d.geometry, c.flow, d.layout ? &*d.layout : nullptr);
  auto state = solver.make_state([](const Vec3&) { return Vec3::Zero(); });
  for (int k = 0; k < 100; ++k) REQUIRE_NOTHROW(solver.advance(state));
  CHECK(all_finite(state, d.geometry.num_owned, comm));
}

TEST_CASE("truncated and foreign checkpoints are refused with their names", "[faults]") {
  const Communicator comm = Communicator::self();
  if (Communicator().rank() != 0) return;  // files of one rank
  const auto dir = vehaero::test::scratch_dir("faults_checkpoint");
  flow::FlowCase c = flow::read_flow_case(kDivergingCase.string());
  flow::FlowDomain d;
  flow::build_flow_domain(d, c.mesh, comm);
  flow::IncompressibleFlow solver(d.geometry, c.flow);
  auto state = solver.make_state([](const Vec3&) { return Vec3(0.5, 0, 0); });
  const std::uint64_t fingerprint = d.fingerprint;
  const auto good = (dir / "good.checkpoint").string();
  flow::write_flow_checkpoint(good, state, d.geometry, fingerprint);
  REQUIRE_NOTHROW(flow::read_flow_checkpoint(good, state, d.geometry, fingerprint));
  for (const double fraction : {0.02, 0.5, 0.999}) {
    const auto cut = (dir / "cut.checkpoint").string();
    copy_truncated(good, cut, fraction);
    const std::string e = error_of([&] { flow::read_flow_checkpoint(cut, state, d.geometry, fingerprint); });
    CHECK_THAT(e, ContainsSubstring(cut) && ContainsSubstring("truncated"));
  }
  const auto foreign = (dir / "foreign.checkpoint").string();
  fs::copy_file(kTir, foreign);
  CHECK_THAT(error_of([&] { flow::read_flow_checkpoint(foreign, state, d.geometry, fingerprint); }),
             ContainsSubstring(foreign) && ContainsSubstring("not a vehaero-flow checkpoint"));
}

TEST_CASE("truncated and foreign CGNS files are refused with their names", "[faults]") {
  if (Communicator().rank() != 0) return;
  const auto dir = vehaero::test::scratch_dir("faults_cgns");
  mesh::BoxSpec spec;
  spec.cells = {3, 3, 3};
  const auto good = (dir / "good.cgns").string();
  io::write_cgns_mesh(good, mesh::make_box(spec));
  REQUIRE_NOTHROW(io::read_cgns_mesh(good));
  for (const double fraction : {0.01, 0.3, 0.7, 0.99}) {
    const auto cut = (dir / "cut.cgns").string();
    copy_truncated(good, cut, fraction);
    CHECK_THAT(error_of([&] { io::read_cgns_mesh(cut); }), ContainsSubstring(cut));
  }
  const auto foreign = (dir / "foreign.cgns").string();
  fs::copy_file(kTir, foreign);
  CHECK_THAT(error_of([&] { io::read_cgns_mesh(foreign); }), ContainsSubstring(foreign));
  const auto empty = (dir / "empty.cgns").string();
  std::ofstream(empty).close();
  CHECK_THAT(error_of([&] { io::read_cgns_mesh(empty); }), ContainsSubstring(empty));
}

TEST_CASE("truncated and foreign .tir files are refused with their names", "[faults]") {
  if (Communicator().rank() != 0) return;
  const auto dir = vehaero::test::scratch_dir("faults_tir");
  REQUIRE_NOTHROW(tyre::MagicFormulaTyre::from_tir(kTir.string()));
  // Cut anywhere (mid-line or between lines): a missing section or coefficient, or a broken line.
  for (const double fraction : {0.05, 0.25, 0.5, 0.75, 0.9}) {
    const auto cut = (dir / "cut.tir").string();
    copy_truncated(kTir, cut, fraction);
    CHECK_THAT(error_of([&] { tyre::MagicFormulaTyre::from_tir(cut); }), ContainsSubstring(cut));
  }
  mesh::BoxSpec spec;
  const auto cgns = (dir / "mesh.cgns").string();
  io::write_cgns_mesh(cgns, mesh::make_box(spec));
  const auto foreign = (dir / "foreign.tir").string();
  fs::copy_file(cgns, foreign);
  CHECK_THAT(error_of([&] { tyre::MagicFormulaTyre::from_tir(foreign); }), ContainsSubstring(foreign));
  const auto toml = (dir / "case.tir").string();
  fs::copy_file(kDivergingCase, toml);
  CHECK_THAT(error_of([&] { tyre::MagicFormulaTyre::from_tir(toml); }), ContainsSubstring(toml));
}

TEST_CASE("an output directory that cannot be written is reported with its name and reason", "[faults]") {
  if (Communicator().rank() != 0) return;
  const auto dir = vehaero::test::scratch_dir("faults_output_dir");
  const auto file = (dir / "a_file").string();
  std::ofstream(file) << "not a directory\n";
  CHECK_THAT(error_of([&] { prepare_output_directory(file); }), ContainsSubstring(file));
  CHECK_THAT(error_of([&] { prepare_output_directory(file + "/out"); }),
             ContainsSubstring(file + "/out") && ContainsSubstring("cannot create the output directory"));
  // A directory that exists and takes files is accepted, and left as it was (the probe is removed).
  REQUIRE_NOTHROW(prepare_output_directory((dir / "out").string()));
  CHECK(fs::is_empty(dir / "out"));
}

TEST_CASE("a full disk: an atomic file reports it and leaves the earlier file intact", "[faults]") {
  if (Communicator().rank() != 0) return;
  if (!fs::exists("/dev/full")) SKIP("no /dev/full on this system");
  const auto dir = vehaero::test::scratch_dir("faults_disk_full");
  const auto path = (dir / "history.csv").string();
  std::ofstream(path) << "earlier output\n";
  // The partial file is /dev/full: every write of its data fails with ENOSPC.
  fs::create_symlink("/dev/full", path + ".partial");
  const std::string e = error_of([&] {
    AtomicFile f(path);
    for (int k = 0; k < 10000; ++k) f.stream() << "row " << k << '\n';
    f.commit();
  });
  CHECK_THAT(e, ContainsSubstring(path) && ContainsSubstring("disk full"));
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  CHECK(line == "earlier output");
}
