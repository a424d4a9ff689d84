// The TOML case-file reader (core/case_file.hpp: parsing, typed and range-checked access, unknown
// keys) through every accessor, and the readers built on it that the mesh and vehicle modules
// provide: the mesh generators' sections ([mesh] of the truck-in-duct, square- and circular-cylinder
// cases) and the vehicle parameter file (vehicle::TruckParameters, with the .tir it names).
// Seeds: the examples' *.toml files.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "vehaero/core/case_file.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/mesh/circular_cylinder.hpp"
#include "vehaero/mesh/square_cylinder.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"
#include "vehaero/vehicle/truck_parameters.hpp"

namespace {

template <class Reader>
void attempt(Reader read) {
  try {
    read();
  } catch (const vehaero::Error&) {
  }
}

// Every key and table of the file through the generic accessors.
void walk(const vehaero::CaseTable& t, int depth) {
  if (depth > 8) return;
  for (const auto& key : t.keys()) {
    (void)t.location(key);
    if (auto sub = t.optional_table(key)) {
      walk(*sub, depth + 1);
      continue;
    }
    attempt([&] {
      for (const auto& s : t.tables(key)) walk(s, depth + 1);
    });
    attempt([&] { (void)t.get_real(key, vehaero::Range::positive()); });
    attempt([&] { (void)t.get_int(key); });
    attempt([&] { (void)t.get_bool(key); });
    attempt([&] { (void)t.get_string(key); });
    attempt([&] { (void)t.get_reals(key); });
    attempt([&] { (void)t.get_strings(key); });
    attempt([&] { (void)t.get_vec3(key); });
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vehaero;
  const auto path = fuzz::write_input(data, size, "case", "case.toml");
  attempt([&] {
    const CaseFile cf = CaseFile::from_file(path);
    walk(cf.root(), 0);
    cf.check_no_unknown_keys();
  });
  attempt([&] {
    const CaseFile cf = CaseFile::from_file(path);
    const auto mesh = cf.root().optional_table("mesh");
    if (!mesh) return;
    attempt([&] { (void)mesh::read_truck_in_duct_options(*mesh); });
    attempt([&] { (void)mesh::read_square_cylinder_options(*mesh); });
    attempt([&] { (void)mesh::read_circular_cylinder_options(*mesh); });
  });
  attempt([&] {
    auto truck = vehicle::TruckParameters::from_file(path);
    truck.validate();
  });
  return 0;
}
