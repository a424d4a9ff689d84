// MagicFormulaTyre (PAC2002) against pac2002_reference.py, an implementation of the same equations
// written apart from the library (Python, numpy): pure-slip Fx0, Fy0 and combined-slip Fx, Fy agree
// to round-off; combined-slip Mz agrees with the arctan form of the equivalent slip angles and not
// with the book's square-root form (see magic_formula.hpp).
#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "tir_text.hpp"
#include "vehaero/tyre/magic_formula.hpp"

namespace fs = std::filesystem;
using vehaero::tyre::MagicFormulaTyre;
namespace t = vehaero::test;

namespace {

const char* python = "/usr/bin/python3";  // Debian's, with numpy (scripts/setup.sh)

struct Row {
  double Fz, alpha, kappa, gamma, Fx0, Fy0, Fx, Fy, Mz_atan, Mz_sqrt;
};

/// The reference values of pac2002_reference.py for the .tir file `tir`.
std::vector<Row> reference(const fs::path& tir, const fs::path& dir) {
  const fs::path csv = dir / (tir.stem().string() + "_reference.csv");
  const std::string cmd = std::string(python) + " '" + VEHAERO_PAC2002_REFERENCE + "' '" + tir.string() +
                          "' '" + csv.string() + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream in(csv);
  std::string line;
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'F') continue;  // comment, header
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    Row r{};
    s >> r.Fz >> r.alpha >> r.kappa >> r.gamma >> r.Fx0 >> r.Fy0 >> r.Fx >> r.Fy >> r.Mz_atan >> r.Mz_sqrt;
    REQUIRE(!s.fail());
    rows.push_back(r);
  }
  return rows;
}

/// Largest |library - reference| over the rows, relative to Fz (forces) or Fz R0 (torque); NaN in
/// either propagates (max with a NaN is NaN under this fold, and NaN <= bound is false).
struct Differences {
  double Fx0 = 0, Fy0 = 0, Fx = 0, Fy = 0, Mz_atan = 0, Mz_sqrt = 0;
  long pure_x = 0, pure_y = 0, combined = 0;
};

double fold(double worst, double d) {
  return (std::isnan(d) || std::isnan(worst)) ? std::nan("") : std::max(worst, d);
}

Differences compare(const MagicFormulaTyre& tyre, const std::vector<Row>& rows) {
  Differences d;
  const double R0 = tyre.unloaded_radius();
  for (const Row& r : rows) {
    const auto f = tyre.evaluate_file_convention(r.Fz, r.alpha, r.kappa, r.gamma);
    if (r.alpha == 0.0) {  // pure longitudinal slip
      d.Fx0 = fold(d.Fx0, std::abs(f.Fx - r.Fx0) / r.Fz);
      ++d.pure_x;
    }
    if (r.kappa == 0.0) {  // pure lateral slip
      d.Fy0 = fold(d.Fy0, std::abs(f.Fy - r.Fy0) / r.Fz);
      ++d.pure_y;
    }
    if (r.alpha != 0.0 && r.kappa != 0.0) ++d.combined;
    d.Fx = fold(d.Fx, std::abs(f.Fx - r.Fx) / r.Fz);
    d.Fy = fold(d.Fy, std::abs(f.Fy - r.Fy) / r.Fz);
    d.Mz_atan = fold(d.Mz_atan, std::abs(f.Mz - r.Mz_atan) / (r.Fz * R0));
    d.Mz_sqrt = fold(d.Mz_sqrt, std::abs(f.Mz - r.Mz_sqrt) / (r.Fz * R0));
  }
  return d;
}

void check(const MagicFormulaTyre& tyre, const fs::path& tir, const fs::path& dir) {
  const std::vector<Row> rows = reference(tir, dir);
  REQUIRE(rows.size() == 4 * 26 * 20 * 3);  // the script's grid
  const Differences d = compare(tyre, rows);
  INFO("max |difference| / Fz: Fx0 " << d.Fx0 << ", Fy0 " << d.Fy0 << ", Fx " << d.Fx << ", Fy " << d.Fy
                                     << "; / (Fz R0): Mz (atan) " << d.Mz_atan << ", Mz (sqrt) "
                                     << d.Mz_sqrt);
  CHECK(d.pure_x == 4 * 20 * 3);
  CHECK(d.pure_y == 4 * 26 * 3);
  CHECK(d.combined == 4 * 25 * 19 * 3);
  // Forces are O(mu Fz); the two implementations differ only in the order of operations, which
  // leaves a few ulp of Fz (measured: at most 6.6e-16 of Fz, 4.4e-17 of Fz R0 for Mz; see
  // docs/validation.md, "Magic Formula against an independent PAC2002").
  CHECK(d.Fx0 <= 1e-14);
  CHECK(d.Fy0 <= 1e-14);
  CHECK(d.Fx <= 1e-14);
  CHECK(d.Fy <= 1e-14);
  // Mz adds trail x force products and the equivalent slip angles: round-off of the same order.
  CHECK(d.Mz_atan <= 1e-14);
  // The book's square-root equivalent slip angles give a different torque at large combined slip:
  // the check above tells the two forms apart.
  CHECK(d.Mz_sqrt > 1e-3);
}

}  // namespace

TEST_CASE("PAC2002 reference: the truck tyre, pure and combined slip", "[tyre][mf]") {
  if (std::system((std::string(python) + " -c 'import numpy' > /dev/null 2>&1").c_str()) != 0)
    SKIP("no /usr/bin/python3 with numpy");
  const fs::path dir = t::scratch_dir("tyre_reference");
  const fs::path tir = fs::path(VEHAERO_SOURCE_DIR) / "examples/tyres/truck_315_80R22.5_pac2002.tir";
  check(MagicFormulaTyre::from_tir(tir.string()), tir, dir);
}

TEST_CASE("PAC2002 reference: every scaling factor and the inflation pressure in play", "[tyre][mf]") {
  if (std::system((std::string(python) + " -c 'import numpy' > /dev/null 2>&1").c_str()) != 0)
    SKIP("no /usr/bin/python3 with numpy");
  const fs::path dir = t::scratch_dir("tyre_reference_scaled");
  std::string text =
      t::read_text(fs::path(VEHAERO_SOURCE_DIR) / "examples/tyres/truck_315_80R22.5_pac2002.tir");
  // Distinct values, so that a factor applied in the wrong place or twice shows.
  const std::vector<std::pair<const char*, const char*>> scaled = {
      {"LFZO", "1.07"},  {"LCX", "0.97"}, {"LMUX", "0.91"}, {"LEX", "1.05"},  {"LKX", "1.13"},
      {"LHX", "0.8"},    {"LVX", "1.3"},  {"LGAX", "1.2"},  {"LCY", "1.03"},  {"LMUY", "0.88"},
      {"LEY", "0.95"},   {"LKY", "1.11"}, {"LHY", "0.7"},   {"LVY", "1.4"},   {"LGAY", "0.9"},
      {"LTR", "1.09"},   {"LRES", "1.6"}, {"LGAZ", "1.15"}, {"LXAL", "0.93"}, {"LYKA", "1.08"},
      {"LVYKA", "1.25"}, {"LS", "0.85"},  {"IP", "880000"}};
  for (const auto& [key, value] : scaled) text = t::set_entry(text, key, value);
  const fs::path tir = dir / "scaled_truck.tir";
  std::ofstream(tir) << text;
  check(MagicFormulaTyre::from_tir(tir.string()), tir, dir);
}
