#pragma once
// CSV time series (one header row of column names, then one row per sample), written through
// AtomicFile: the file appears under its name only when close() is called.
#include <string>
#include <vector>

#include "vehaero/core/atomic_file.hpp"

namespace vehaero::io {

class CsvWriter {
 public:
  /// `significant_digits` = round_trip: each value with the fewest digits that read back as the same
  /// double (what a restarted run's histories need to be compared with an uninterrupted one).
  static constexpr int round_trip = 0;
  /// `comments` are written first as lines starting with "# " (units, provenance, case file).
  CsvWriter(const std::string& path, std::vector<std::string> columns, std::vector<std::string> comments = {},
            int significant_digits = 10);
  const std::vector<std::string>& columns() const { return columns_; }
  /// Index of column `name`; throws if there is none.
  std::size_t column(const std::string& name) const;
  /// One row; `values.size()` must equal the number of columns.
  void write_row(const std::vector<double>& values);
  /// Pushes buffered rows to the partial file (for a long run that may be stopped).
  void flush() { file_.stream().flush(); }
  /// Finishes the file and gives it its final name.
  void close() { file_.commit(); }
  const std::string& path() const { return file_.path(); }

 private:
  AtomicFile file_;
  std::vector<std::string> columns_;
  int digits_;
};

/// A CSV file read back: column names and rows of numbers (lines starting with '#' skipped).
/// Errors name the file and line.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const;
};
CsvTable read_csv(const std::string& path);

}  // namespace vehaero::io
