#pragma once
// What every harness shares: the input written to a file of this process (the readers take paths),
// in a work directory where relative paths of the example case files resolve as in examples/.
#include <cstddef>
#include <cstdint>
#include <string>

namespace vehaero::fuzz {

/// Writes `data` to <work>/<pid>/<subdir>/<file_name> and returns that path. The work directory of
/// the process links examples/vehicles and examples/tyres beside <subdir>, so that a case file's
/// "../vehicles/truck_9t.toml" is found as it is from examples/<case>/.
std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& subdir,
                        const std::string& file_name);

}  // namespace vehaero::fuzz
