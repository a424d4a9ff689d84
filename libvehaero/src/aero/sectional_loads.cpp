#include "vehaero/aero/sectional_loads.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "vehaero/core/error.hpp"
#include "vehaero/io/csv_writer.hpp"

namespace vehaero::aero {
namespace {
constexpr double deg = 3.14159265358979323846 / 180.0;
const char* const kLoadNames[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};

std::vector<std::string> table_columns() {
  std::vector<std::string> c = {"yaw_deg", "slice", "x_front", "x_rear"};
  for (int k = 0; k < num_coefficients; ++k) c.emplace_back(coefficient_name(static_cast<Coefficient>(k)));
  for (int k = 0; k < num_coefficients; ++k)
    c.push_back(std::string("se_") + coefficient_name(static_cast<Coefficient>(k)));
  for (const char* n : kLoadNames) c.emplace_back(n);
  c.emplace_back("S");
  c.emplace_back("l");
  return c;
}
}  // namespace

VehicleSlices VehicleSlices::uniform(double front, double rear, int count) {
  require(count >= 1, "vehicle slices: need at least one slice (got {})", count);
  require(front > rear, "vehicle slices: the front x {} must be ahead of the rear x {}", front, rear);
  VehicleSlices s;
  for (int k = 0; k <= count; ++k) s.edges.push_back(front + (rear - front) * k / count);
  s.edges.back() = rear;
  return s;
}

int VehicleSlices::slice_of(double x) const {
  // edges decrease: the first edge below x ends the slice.
  for (int k = 1; k < count(); ++k)
    if (x > edges[static_cast<std::size_t>(k)]) return k - 1;
  return count() - 1;
}

void VehicleSlices::validate(const std::string& what) const {
  require(edges.size() >= 2, Location{what, 0, ""}, "vehicle slices: need at least two edges (got {})",
          edges.size());
  for (std::size_t k = 1; k < edges.size(); ++k)
    require(edges[k] < edges[k - 1], Location{what, 0, ""},
            "vehicle slices: edges must decrease from the front (edge {} is {} after {})", k, edges[k],
            edges[k - 1]);
}

std::vector<std::string> sectional_history_columns(int slices) {
  std::vector<std::string> c = {"time"};
  for (int k = 0; k < slices; ++k)
    for (const char* n : kLoadNames) c.push_back(fmt::format("{}_{}", n, k));
  return c;
}

void write_sectional_table(const std::string& path, const VehicleSlices& slices,
                           const std::vector<std::vector<SweepPoint>>& sections, const ReferenceGeometry& ref,
                           const std::vector<std::string>& comments) {
  slices.validate(path);
  std::vector<std::vector<SweepPoint>> sorted = sections;
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.at(0).beta < b.at(0).beta; });
  io::CsvWriter w(path, table_columns(), comments, io::CsvWriter::round_trip);
  for (const auto& angle : sorted) {
    require(static_cast<int>(angle.size()) == slices.count(), Location{path, 0, ""},
            "sectional table: {} slices at one angle, {} expected", angle.size(), slices.count());
    for (int k = 0; k < slices.count(); ++k) {
      const SweepPoint& p = angle[static_cast<std::size_t>(k)];
      std::vector<double> r = {std::round(p.beta / deg * 1e9) / 1e9, static_cast<double>(k),
                               slices.edges[static_cast<std::size_t>(k)],
                               slices.edges[static_cast<std::size_t>(k) + 1]};
      r.insert(r.end(), p.value.value.begin(), p.value.value.end());
      r.insert(r.end(), p.standard_error.value.begin(), p.standard_error.value.end());
      for (int c = 0; c < 3; ++c) r.push_back(p.mean_loads.force[c]);
      for (int c = 0; c < 3; ++c) r.push_back(p.mean_loads.moment[c]);
      r.push_back(ref.area);
      r.push_back(ref.length);
      w.write_row(r);
    }
  }
  w.close();
}

SectionalTable read_sectional_table(const std::string& path) {
  const io::CsvTable t = io::read_csv(path);
  std::map<std::string, std::size_t> col;
  for (const auto& name : table_columns()) {
    const auto it = std::find(t.columns.begin(), t.columns.end(), name);
    require(it != t.columns.end(), Location{path, 0, name}, "sectional table without the column '{}'", name);
    col[name] = static_cast<std::size_t>(it - t.columns.begin());
  }
  require(!t.rows.empty(), Location{path, 0, ""}, "sectional table without rows");
  int count = 0;
  for (const auto& r : t.rows) count = std::max(count, static_cast<int>(r[col["slice"]]) + 1);
  SectionalTable s;
  s.source = path;
  s.slices.edges.assign(static_cast<std::size_t>(count) + 1, std::nan(""));
  s.points.resize(static_cast<std::size_t>(count));
  for (auto& p : s.points) p.source = path;
  s.reference = {t.rows[0][col["S"]], t.rows[0][col["l"]]};
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const auto& r = t.rows[i];
    const double k_value = r[col["slice"]];
    const int k = static_cast<int>(k_value);
    const Location where{path, 0, fmt::format("row {}", i + 1)};
    require(k >= 0 && k == k_value, where, "slice {} is not a slice number", k_value);
    const auto uk = static_cast<std::size_t>(k);
    for (std::size_t e : {uk, uk + 1}) {
      const double x = r[col[e == uk ? "x_front" : "x_rear"]];
      if (std::isnan(s.slices.edges[e])) s.slices.edges[e] = x;
      require(s.slices.edges[e] == x, where, "slice {} has the edge {} where another row has {}", k, x,
              s.slices.edges[e]);
    }
    require(r[col["S"]] == s.reference.area && r[col["l"]] == s.reference.length, where,
            "the reference S, l differ between rows");
    YawSweepPoints& p = s.points[uk];
    p.beta.push_back(r[col["yaw_deg"]] * deg);
    p.line.push_back(0);
    SweepPoint q;
    q.beta = p.beta.back();
    for (int c = 0; c < num_coefficients; ++c) {
      const std::string name = coefficient_name(static_cast<Coefficient>(c));
      p.coefficient[static_cast<std::size_t>(c)].push_back(r[col[name]]);
      q.value.value[static_cast<std::size_t>(c)] = r[col[name]];
      q.standard_error.value[static_cast<std::size_t>(c)] = r[col["se_" + name]];
    }
    for (int c = 0; c < 3; ++c) {
      q.mean_loads.force[c] = r[col[kLoadNames[c]]];
      q.mean_loads.moment[c] = r[col[kLoadNames[c + 3]]];
    }
    if (s.sections.empty() || s.sections.back().front().beta != q.beta) s.sections.emplace_back();
    s.sections.back().push_back(q);
  }
  for (int k = 0; k < count; ++k)
    require(s.points[static_cast<std::size_t>(k)].beta.size() == s.points[0].beta.size(),
            Location{path, 0, ""}, "slice {} has {} angles, slice 0 {}", k,
            s.points[static_cast<std::size_t>(k)].beta.size(), s.points[0].beta.size());
  for (double e : s.slices.edges) require(!std::isnan(e), Location{path, 0, ""}, "a slice number is missing");
  s.slices.validate(path);
  return s;
}

}  // namespace vehaero::aero
