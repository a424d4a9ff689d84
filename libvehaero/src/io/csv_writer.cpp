#include "vehaero/io/csv_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>

#include "vehaero/core/error.hpp"

namespace vehaero::io {

CsvWriter::CsvWriter(const std::string& path, std::vector<std::string> columns,
                     std::vector<std::string> comments, int significant_digits)
    : file_(path), columns_(std::move(columns)), digits_(significant_digits) {
  require(!columns_.empty(), "CSV file '{}' needs at least one column", path);
  auto& out = file_.stream();
  for (const auto& c : comments) out << "# " << c << '\n';
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    require(columns_[i].find_first_of(",\n") == std::string::npos,
            "CSV column name '{}' contains a comma or newline", columns_[i]);
    out << (i ? "," : "") << columns_[i];
  }
  out << '\n';
}

std::size_t CsvWriter::column(const std::string& name) const {
  auto it = std::find(columns_.begin(), columns_.end(), name);
  require(it != columns_.end(), "CSV file '{}' has no column '{}'", path(), name);
  return static_cast<std::size_t>(it - columns_.begin());
}

void CsvWriter::write_row(const std::vector<double>& values) {
  require(values.size() == columns_.size(), "CSV file '{}': row has {} values for {} columns", path(),
          values.size(), columns_.size());
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    line += digits_ == round_trip ? fmt::format("{}", values[i]) : fmt::format("{:.{}g}", values[i], digits_);
  }
  line += '\n';
  file_.stream() << line;
}

std::size_t CsvTable::column(const std::string& name) const {
  auto it = std::find(columns.begin(), columns.end(), name);
  require(it != columns.end(), "CSV table has no column '{}'", name);
  return static_cast<std::size_t>(it - columns.begin());
}

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    std::size_t comma = line.find(',', start);
    std::string cell = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    cell.erase(0, cell.find_first_not_of(" \t\r"));
    cell.erase(cell.find_last_not_of(" \t\r") + 1);
    out.push_back(cell);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}
}  // namespace

CsvTable read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(Location{path, 0, ""}, "cannot open the CSV file");
  CsvTable table;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto cells = split(line);
    if (table.columns.empty()) {
      table.columns = cells;
      continue;
    }
    if (cells.size() != table.columns.size())
      throw Error(Location{path, line_no, ""}, fmt::format("{} values where the header has {} columns",
                                                           cells.size(), table.columns.size()));
    std::vector<double> row;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      errno = 0;
      char* end = nullptr;
      double v = std::strtod(cells[i].c_str(), &end);
      if (cells[i].empty() || *end != '\0' || errno == ERANGE)
        throw Error(Location{path, line_no, table.columns[i]}, fmt::format("'{}' is not a number", cells[i]));
      row.push_back(v);
    }
    table.rows.push_back(std::move(row));
  }
  if (table.columns.empty()) throw Error(Location{path, line_no, ""}, "the CSV file has no header row");
  return table;
}

}  // namespace vehaero::io
