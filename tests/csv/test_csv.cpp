#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/io/csv_writer.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::ContainsSubstring;

TEST_CASE("CSV time series round trip, file appears only when closed", "[io][csv]") {
  auto dir = vehaero::test::scratch_dir("csv");
  const std::string path = (dir / "series.csv").string();
  {
    vehaero::io::CsvWriter w(path, {"t", "Y", "psi_deg"}, {"crosswind run", "units: s, m, deg"});
    w.write_row({0.0, 0.0, 0.0});
    w.write_row({0.5, 1.0 / 3.0, -2.5e-7});
    w.flush();
    CHECK_FALSE(fs::exists(path));  // not complete yet
    CHECK(fs::exists(path + ".partial"));
    CHECK_THROWS_AS(w.write_row({1.0}), vehaero::Error);
    CHECK(w.column("Y") == 1);
    w.close();
  }
  CHECK(fs::exists(path));
  CHECK_FALSE(fs::exists(path + ".partial"));
  auto table = vehaero::io::read_csv(path);
  REQUIRE(table.columns.size() == 3);
  REQUIRE(table.rows.size() == 2);
  CHECK(table.column("Y") == 1);
  CHECK(std::abs(table.rows[1][1] - 1.0 / 3.0) < 1e-10);  // 10 significant digits kept
  CHECK(table.rows[1][2] == -2.5e-7);
}

TEST_CASE("CSV written round-trip exact reads back the same doubles", "[io][csv]") {
  // The value that made a restarted run's probe history differ from the uninterrupted one in its
  // 10th printed digit: -0.025255127275000... sits on a rounding boundary of 10 digits.
  const std::vector<double> values = {
      -0.02525512727500051,    1.0 / 3.0, 5.2287581699346255, 160.0, -2.5e-7, 6.02214076e23,
      std::nextafter(1.0, 2.0)};
  auto dir = vehaero::test::scratch_dir("csv_round_trip");
  const std::string exact = (dir / "exact.csv").string(), rounded = (dir / "rounded.csv").string();
  std::vector<std::string> columns;
  for (std::size_t k = 0; k < values.size(); ++k) columns.push_back("c" + std::to_string(k));
  {
    vehaero::io::CsvWriter w(exact, columns, {}, vehaero::io::CsvWriter::round_trip);
    w.write_row(values);
    w.close();
    vehaero::io::CsvWriter r(rounded, columns);
    r.write_row(values);
    r.close();
  }
  const auto e = vehaero::io::read_csv(exact), r = vehaero::io::read_csv(rounded);
  for (std::size_t k = 0; k < values.size(); ++k) {
    CAPTURE(k, values[k]);
    CHECK(e.rows[0][k] == values[k]);
  }
  CHECK(r.rows[0][0] != values[0]);  // 10 digits do lose it (the check above can fail)
  CHECK(r.rows[0][6] == 1.0);
}

TEST_CASE("reading a malformed CSV names file and line", "[io][csv]") {
  auto dir = vehaero::test::scratch_dir("csv_bad");
  const std::string path = (dir / "bad.csv").string();
  std::ofstream(path) << "# c\na,b\n1,2\n3,x\n";
  try {
    vehaero::io::read_csv(path);
    FAIL("no error");
  } catch (const vehaero::Error& e) {
    CHECK_THAT(e.what(), ContainsSubstring("bad.csv:4") && ContainsSubstring("'x' is not a number"));
  }
  std::ofstream(path) << "a,b\n1,2,3\n";
  CHECK_THROWS_WITH(vehaero::io::read_csv(path), ContainsSubstring("bad.csv:2"));
}
