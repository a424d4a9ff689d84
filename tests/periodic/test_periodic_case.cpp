// Periodic pairs from a case file's [flow] table, and a periodic run set up the way an app does it:
// case file -> box mesh -> fold -> geometry -> settings for the folded (non-periodic) patches.
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>

#include "error_norms.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/flow/case_settings.hpp"
#include "vehaero/mesh/box.hpp"

using namespace vehaero;
using Catch::Matchers::ContainsSubstring;

namespace {
const std::vector<std::string> kBoxPatches{"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};

std::string message_of(const std::string& text) {
  try {
    auto file = CaseFile::from_string(text, "case.toml");
    flow::read_periodic_pairs(file.root().table("flow"), kBoxPatches);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("periodic pairs from a case file", "[periodic][case]") {
  auto file = CaseFile::from_string(R"(
[flow]
kinematic_viscosity = 0.01
[[flow.periodic]]
patches = ["xmin", "xmax"]
translation = [2.0, 0, 0]
[[flow.periodic]]
patches = ["ymin", "ymax"]
translation = [0, 1.0, 0]
[[flow.boundary]]
patch = "zmin"
type = "free_slip"
[[flow.boundary]]
patch = "zmax"
type = "moving_wall"
velocity = [1, 0, 0]
)",
                                    "case.toml");
  const auto flow_table = file.root().table("flow");
  const auto pairs = flow::read_periodic_pairs(flow_table, kBoxPatches);
  REQUIRE(pairs.size() == 2);
  CHECK(pairs[0].patch_a == "xmin");
  CHECK(pairs[0].patch_b == "xmax");
  CHECK(pairs[0].translation == Vec3(2, 0, 0));
  CHECK(pairs[1].translation == Vec3(0, 1, 0));

  // Couette flow between a free-slip floor and a moving lid on an x- and y-periodic box: the
  // settings need conditions for the folded mesh's patches only (zmin, zmax).
  mesh::BoxSpec spec;
  spec.cells = {4, 3, 6};
  spec.lengths = Vec3(2.0, 1.0, 1.0);
  const auto m = mesh::make_box(spec);
  const auto folded = mesh::fold_periodic(m, mesh::build_dual_geometry(m), pairs);
  const auto geom = fv::make_geometry(folded);
  const auto settings = flow::read_flow_settings(flow_table, geom.patch_names);
  file.check_no_unknown_keys();
  flow::IncompressibleFlow solver(geom, settings);
  auto state = solver.make_state([](const Vec3&) { return Vec3::Zero(); });
  Real worst_divergence = 0;  // |div| / V after the correction, per dual cell
  for (int k = 0; k < 20; ++k)
    worst_divergence = vehaero::test::max_finite(worst_divergence, solver.advance(state).max_divergence);
  // The flow stays one-dimensional, u(z), so the predicted fluxes carry no divergence and only
  // round-off is left (measured 2.9e-16 1/s); a periodic pair that leaks shows far above 3e-15.
  CAPTURE(worst_divergence);
  CHECK(worst_divergence < 3e-15);
  // The periodic directions admit no variation: every node of a z level has the same velocity
  // (the lid drags the fluid along x; nothing varies along x or y on a periodic box).
  const auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.velocity);
  Real spread = 0, lid_drag = 0;
  for (Index n = 0; n < geom.num_nodes; ++n)
    for (Index k = 0; k < geom.num_nodes; ++k)
      if (folded.points[static_cast<std::size_t>(n)][2] == folded.points[static_cast<std::size_t>(k)][2])
        for (int c = 0; c < 3; ++c) spread = vehaero::test::max_finite(spread, std::abs(hu(n, c) - hu(k, c)));
  for (Index n = 0; n < geom.num_nodes; ++n)
    if (folded.points[static_cast<std::size_t>(n)][2] > 0.99 &&
        folded.points[static_cast<std::size_t>(n)][2] < 1.01)
      lid_drag = vehaero::test::max_finite(lid_drag, hu(n, 0));
  CHECK(spread < 1e-10);
  CHECK(lid_drag == 1.0);
}

TEST_CASE("periodic pairs: located errors", "[periodic][case][errors]") {
  CHECK(message_of("[flow]\n[[flow.periodic]]\npatches = [\"xmin\"]\ntranslation = [1, 0, 0]\n")
            .find("case.toml:3") != std::string::npos);
  CHECK_THAT(message_of("[flow]\n[[flow.periodic]]\npatches = [\"xmin\"]\ntranslation = [1, 0, 0]\n"),
             ContainsSubstring("two patches"));
  CHECK_THAT(
      message_of("[flow]\n[[flow.periodic]]\npatches = [\"xmin\", \"front\"]\ntranslation = [1, 0, 0]\n"),
      ContainsSubstring("no patch 'front'") && ContainsSubstring("case.toml:3"));
  CHECK_THAT(
      message_of("[flow]\n[[flow.periodic]]\npatches = [\"xmin\", \"xmin\"]\ntranslation = [1, 0, 0]\n"),
      ContainsSubstring("paired with itself"));
  CHECK_THAT(
      message_of("[flow]\n[[flow.periodic]]\npatches = [\"xmin\", \"xmax\"]\ntranslation = [0, 0, 0]\n"),
      ContainsSubstring("must not be zero") && ContainsSubstring("case.toml:4"));
  CHECK_THAT(message_of("[flow]\n[[flow.periodic]]\npatches = [\"xmin\", \"xmax\"]\ntranslation = [1, 0, 0]\n"
                        "[[flow.periodic]]\npatches = [\"ymin\", \"xmax\"]\ntranslation = [0, 1, 0]\n"),
             ContainsSubstring("'xmax' is in two periodic pairs"));
  CHECK_THAT(message_of("[flow]\n[[flow.periodic]]\npatches = [\"xmin\", \"xmax\"]\n"),
             ContainsSubstring("translation"));
}
