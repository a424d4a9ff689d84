// The reduced Taylor-Green Re 1600 benchmark through the case file and the run layer (what
// vehaero-flow runs): triply periodic box folded from the case's [[flow.periodic]] pairs, the
// Taylor-Green initial field, the energy statistics and plane profiles; compared with the 512^3
// spectral DNS of the high-order CFD workshop (tests/data/reference/tgv_re1600_spectral512.csv).
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <filesystem>

#include "test_support.hpp"
#include "vehaero/coupler/flow_run.hpp"
#include "vehaero/flow/flow_case.hpp"
#include "vehaero/io/csv_writer.hpp"

using namespace vehaero;

namespace {
Real interpolate(const io::CsvTable& t, const std::string& x, const std::string& y, Real at) {
  const auto cx = t.column(x), cy = t.column(y);
  for (std::size_t k = 1; k < t.rows.size(); ++k)
    if (at <= t.rows[k][cx]) {
      const Real w = (at - t.rows[k - 1][cx]) / (t.rows[k][cx] - t.rows[k - 1][cx]);
      return (1 - w) * t.rows[k - 1][cy] + w * t.rows[k][cy];
    }
  return t.rows.back()[cy];
}
}  // namespace

TEST_CASE("Taylor-Green Re 1600, 32^3 to t = 2: energy decay against the 512^3 spectral DNS",
          "[les_benchmarks][taylor_green]") {
  const auto dir = test::scratch_dir("tgv_reduced");
  flow::FlowCase c =
      flow::read_flow_case((test::source_dir() / "tests/les_benchmarks/tgv_reduced.toml").string());
  c.output_dir = dir.string();
  REQUIRE(c.mesh.periodic.size() == 3);
  REQUIRE(c.flow.boundary.empty());  // every patch is periodic
  REQUIRE(coupler::run_flow_case(c, {}, Communicator::self()) == 0);

  const auto energy = io::read_csv((dir / "energy.csv").string());
  const auto ref = io::read_csv((test::reference_dir() / "tgv_re1600_spectral512.csv").string());
  const auto ke = energy.column("kinetic_energy"), time = energy.column("time");
  REQUIRE(energy.rows.size() > 20);
  // The initial field is the Taylor-Green vortex with E = V0^2 / 8, sampled at the nodes: the
  // dual-volume sum of sin^2 cos^2 cos^2 over a periodic lattice is exact. Its dissipation 2 nu <S:S>
  // = 6 nu E from least-squares gradients: 1.3 % low on 32^3 (the gradient's (k h)^2 / 6 error).
  CHECK(std::abs(energy.rows.front()[ke] - 0.125) < 1e-12);
  CHECK(std::abs(energy.rows.front()[energy.column("dissipation")] - 0.125 * 6 / 1600) < 0.02 * 4.6875e-4);
  for (const auto& row : energy.rows) REQUIRE(std::isfinite(row[ke]));
  // Energy lost by t = 2: the DNS loses 0.00108 (0.9 %); this scheme on 32^3 loses 2.8 times that
  // (mostly its 5 % upwind share; docs/validation.md): E(2) = 0.12195, 1.6 % below the DNS's
  // 0.12392. The bounds: a factor 1.3 around the measured ratio, so that a change of the scheme's
  // dissipation by more than that fails, while E must stay below the DNS (no energy produced).
  const Real e2 = interpolate(energy, "time", "kinetic_energy", 2.0);
  const Real e2_ref = interpolate(ref, "time", "kinetic_energy", 2.0);
  const Real loss = 0.125 - e2, loss_ref = 0.125 - e2_ref;
  INFO("E(2) = " << e2 << ", DNS " << e2_ref << "; loss ratio " << loss / loss_ref);
  CHECK(e2 < e2_ref);
  CHECK(loss / loss_ref > 2.82 / 1.3);
  CHECK(loss / loss_ref < 2.82 * 1.3);
  // Mean velocity zero (periodic, antisymmetric field) to round-off.
  for (const char* m : {"mean_u", "mean_v", "mean_w"})
    CHECK(std::abs(energy.rows.back()[energy.column(m)]) < 1e-12);
  CHECK(energy.rows.back()[time] >= 2.0);

  // Plane profiles along z, averaged over t in [1, 2]: the Taylor-Green field keeps its symmetries
  // (x <-> y with u <-> v, and z -> -z), so <u> = <v> = 0 on every plane, uu = vv, and uu(z) =
  // uu(-z), to round-off and the pressure tolerance (1e-6 relative); <u^2> starts as cos^2(z) / 4
  // and has moved to w and decayed a little by then (peak 0.194 measured).
  const auto profiles = io::read_csv((dir / "profiles.csv").string());
  REQUIRE(profiles.rows.size() == 32);
  const auto uu = profiles.column("uu"), vv = profiles.column("vv"), z = profiles.column("coordinate"),
             u = profiles.column("u");
  Real peak = 0;
  for (const auto& row : profiles.rows) peak = std::max(peak, row[uu]);
  CHECK(peak > 0.15);
  CHECK(peak < 0.25);
  for (std::size_t k = 0; k < profiles.rows.size(); ++k) {
    const auto& row = profiles.rows[k];
    CHECK(std::abs(row[u]) < 1e-9);  // measured 5e-11
    CHECK(std::abs(row[uu] - row[vv]) < 1e-9);
    // the plane at -z: planes are at -pi + k h, so -z is plane (32 - k) mod 32
    const auto& mirror = profiles.rows[(32 - k) % 32];
    CHECK(std::abs(mirror[z] + row[z] - (k == 0 ? -2 * 3.14159265358979 : 0.0)) < 1e-9);
    CHECK(std::abs(row[uu] - mirror[uu]) < 1e-9);
    CHECK(row[profiles.column("nodes")] == 32 * 32);
  }
  CHECK(std::filesystem::exists(dir / "fields.cgns"));  // the folded field expanded to the mesh
}
