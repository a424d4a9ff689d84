// vehaero-yaw-sweep end to end on the tiny truck mesh (--size 0.3): two angles of a few steps, the
// table read back; a stopped and continued angle equal to an uninterrupted one; finished angles
// skipped by --restart; a bad key reported with file and key before any output.
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_support.hpp"
#include "vehaero/aero/coefficient_table.hpp"
#include "vehaero/aero/yaw_sweep.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::ContainsSubstring;
using namespace vehaero;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// examples/crosswind_truck/sweep.toml with a short window (in flow-through times of the truck) and
// no plot; `extra` is appended to [sweep].
std::string case_text(double skip, double average, const std::string& extra = "") {
  std::istringstream in(slurp(test::source_dir() / "examples" / "crosswind_truck" / "sweep.toml"));
  std::ostringstream out;
  for (std::string line; std::getline(in, line);) {
    const auto starts = [&](const char* key) { return line.rfind(key, 0) == 0; };
    if (starts("skip_flow_throughs"))
      out << "skip_flow_throughs = " << skip << "\n";
    else if (starts("average_flow_throughs"))
      out << "average_flow_throughs = " << average << "\n" << extra;
    else if (starts("batches"))
      out << "batches = 4\n";
    else if (starts("progress_interval"))
      out << "progress_interval = 10\n";
    else if (starts("checkpoint_interval"))
      out << "checkpoint_interval = 20\n";
    else if (!starts("plot_script") && !starts("provisional"))
      out << line << "\n";
  }
  return out.str();
}

struct Result {
  int code = -1;
  std::string out, err;
};

// Runs the app; with `interrupt_when`, it runs in the background and gets SIGINT as soon as its
// output matches that pattern (a progress line: the signal handlers are installed before the first
// step, so the signal never meets the default action, however slow the start-up), or it finishes.
Result run_app(const fs::path& dir, const std::string& case_toml, const std::string& options,
               const std::string& interrupt_when = "") {
  const fs::path case_path = dir / "sweep_case.toml";
  if (!fs::exists(case_path)) std::ofstream(case_path) << case_toml;
  const std::string out = (dir / "stdout.txt").string();
  std::string cmd = std::string(VEHAERO_YAW_SWEEP_APP) + " " + case_path.string() +
                    " --size 0.3 --output-dir " + (dir / "out").string() + " " + options + " > " + out +
                    " 2> " + (dir / "stderr.txt").string();
  if (!interrupt_when.empty())
    cmd = "( " + cmd + " & pid=$!; while kill -0 $pid 2>/dev/null && ! grep -q '" + interrupt_when + "' " +
          out + "; do sleep 0.05; done; kill -INT $pid 2>/dev/null; wait $pid )";
  const int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "stdout.txt");
  r.err = slurp(dir / "stderr.txt");
  return r;
}

}  // namespace

TEST_CASE("vehaero-yaw-sweep: two angles on the tiny mesh, the table read back", "[yaw_sweep][app]") {
  const auto dir = test::scratch_dir("yaw_sweep_app");
  const Result r = run_app(dir, case_text(0.2, 0.3), "--angles 0,20");
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, ContainsSubstring("yaw 20  step"));
  CHECK_THAT(r.out, ContainsSubstring("Co "));
  CHECK_THAT(r.out, ContainsSubstring("p_iter"));
  CHECK_THAT(r.out, ContainsSubstring("ETA"));
  const fs::path out = dir / "out";
  for (const char* f : {"yaw_0deg/loads.csv", "yaw_0deg/summary.csv", "yaw_20deg/checkpoint.0of1",
                        "sweep_coefficients.csv", "sweep_summary.csv"})
    CHECK(fs::exists(out / f));
  const auto table = aero::read_yaw_sweep_csv((out / "sweep_coefficients.csv").string());
  REQUIRE(table.beta.size() == 2);
  CHECK(table.beta[0] == 0.0);
  CHECK(std::abs(table.beta[1] - 20 * 3.14159265358979323846 / 180) < 1e-12);
  const auto& cs = table.coefficient[static_cast<int>(aero::Coefficient::side)];
  const auto& cx = table.coefficient[static_cast<int>(aero::Coefficient::drag)];
  CHECK(cs[1] > 0.1);                    // the crosswind pushes the truck leeward (+y)
  CHECK(std::abs(cs[0]) < 0.1 * cs[1]);  // and not at yaw 0 (symmetric)
  CHECK(cx[0] > 0);                      // drag
  const std::string header = slurp(out / "sweep_coefficients.csv");
  CHECK_THAT(header, ContainsSubstring("--angles 0,20"));
  CHECK_THAT(header, ContainsSubstring("batch means"));
  const auto summary = aero::read_yaw_sweep_summary((out / "sweep_summary.csv").string());
  REQUIRE(summary.size() == 2);
  CHECK(summary[1].standard_error[aero::Coefficient::side] > 0);
  CHECK(summary[1].batches == 4);

  // Finished angles are skipped by --restart, and the table is the same.
  const Result again = run_app(dir, "", "--angles 0,20 --restart");
  INFO(again.out << again.err);
  REQUIRE(again.code == 0);
  CHECK_THAT(again.out, ContainsSubstring("yaw 20 deg: finished earlier, skipped"));
  CHECK(aero::read_yaw_sweep_summary((out / "sweep_summary.csv").string())[1].value.value ==
        summary[1].value.value);
}

TEST_CASE("vehaero-yaw-sweep: an angle stopped by SIGINT and continued equals the uninterrupted one",
          "[yaw_sweep][app]") {
  const std::string text = case_text(2.0, 8.0);
  const auto whole = test::scratch_dir("yaw_sweep_whole");
  const Result a = run_app(whole, text, "--angles 20");
  INFO(a.out << a.err);
  REQUIRE(a.code == 0);
  const auto parts = test::scratch_dir("yaw_sweep_parts");
  // Stopped at its first progress line (or finished before, then the continuation has nothing to do).
  const Result b = run_app(parts, text, "--angles 20", "yaw 20  step");
  INFO(b.out << b.err);
  REQUIRE((b.code == 0 || b.code == 130));
  if (b.code == 0) WARN("the run finished before the signal: the continuation was not exercised");
  if (b.code == 130) {
    CHECK_THAT(b.out, ContainsSubstring("stopped by signal 2"));
    CHECK_FALSE(fs::exists(parts / "out" / "yaw_20deg" / "summary.csv"));
  }
  const Result c = run_app(parts, "", "--angles 20 --restart");
  INFO(c.out << c.err);
  REQUIRE(c.code == 0);
  if (b.code == 130) CHECK_THAT(c.out, ContainsSubstring("continued at t ="));
  const auto pa = aero::read_yaw_sweep_summary((whole / "out" / "yaw_20deg" / "summary.csv").string());
  const auto pc = aero::read_yaw_sweep_summary((parts / "out" / "yaw_20deg" / "summary.csv").string());
  REQUIRE(pa.size() == 1);
  REQUIRE(pc.size() == 1);
  CHECK(pa[0].value.value == pc[0].value.value);  // bit for bit
  CHECK(pa[0].standard_error.value == pc[0].standard_error.value);
  CHECK(pa[0].samples == pc[0].samples);
}

TEST_CASE("vehaero-yaw-sweep: a bad key names the file and the key, no output", "[yaw_sweep][app]") {
  const auto dir = test::scratch_dir("yaw_sweep_bad_key");
  const Result r = run_app(dir, case_text(0.2, 0.3, "skip_flowthroughs = 1.0\n"), "--angles 0");
  INFO(r.out << r.err);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, ContainsSubstring("sweep_case.toml"));
  CHECK_THAT(r.err, ContainsSubstring("skip_flowthroughs"));
  CHECK_FALSE(fs::exists(dir / "out"));
}
