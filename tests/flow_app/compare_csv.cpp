// compare_csv A.csv B.csv RTOL: exit 0 when both files have the same columns and rows and every
// value agrees to RTOL relative to the largest magnitude of its column in A (the column's scale:
// a profile passes through zero at the walls, where a pointwise relative error means nothing).
// A NaN or Inf anywhere fails. Prints the worst column and its difference. Used by the vehaero-flow app
// tests.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "error_norms.hpp"
#include "vehaero/io/csv_writer.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: compare_csv A.csv B.csv RTOL\n");
    return 2;
  }
  try {
    const auto a = vehaero::io::read_csv(argv[1]);
    const auto b = vehaero::io::read_csv(argv[2]);
    const double rtol = std::stod(argv[3]);
    if (a.columns != b.columns || a.rows.size() != b.rows.size() || a.rows.empty()) {
      std::fprintf(stderr, "compare_csv: %s and %s differ in columns or row count (%zu, %zu rows)\n", argv[1],
                   argv[2], a.rows.size(), b.rows.size());
      return 1;
    }
    double worst = 0;
    std::string worst_column;
    for (std::size_t c = 0; c < a.columns.size(); ++c) {
      double scale = 0, diff = 0;
      for (std::size_t r = 0; r < a.rows.size(); ++r) {
        scale = vehaero::test::max_finite(scale, std::abs(a.rows[r][c]));
        diff = vehaero::test::max_finite(diff, std::abs(a.rows[r][c] - b.rows[r][c]));
      }
      // A NaN or Inf in either file makes the column's difference infinite (inf/inf would be NaN,
      // which no comparison catches).
      const double rel = std::isfinite(diff) ? (scale > 0 ? diff / scale : diff) : HUGE_VAL;
      if (rel >= worst) worst = rel, worst_column = a.columns[c];
    }
    std::printf("compare_csv: largest relative difference %.3e (column %s), tolerance %.1e\n", worst,
                worst_column.c_str(), rtol);
    return worst <= rtol ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "compare_csv: %s\n", e.what());
    return 2;
  }
}
