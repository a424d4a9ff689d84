#include "fuzz_support.hpp"

#include "vehaero/core/log.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

// The readers' warnings (ignored entries, ...) would be most of the run's time and output.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vehaero::log::set_level(vehaero::log::Level::quiet);
  return 0;
}

namespace vehaero::fuzz {

std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& subdir,
                        const std::string& file_name) {
  namespace fs = std::filesystem;
  static const fs::path work = [] {
    const fs::path w = fs::path(VEHAERO_FUZZ_WORK) / std::to_string(::getpid());
    fs::create_directories(w);
    for (const char* linked : {"vehicles", "tyres"}) {
      std::error_code ec;
      fs::create_directory_symlink(fs::path(VEHAERO_SOURCE_DIR) / "examples" / linked, w / linked, ec);
    }
    return w;
  }();
  const fs::path dir = work / subdir;
  fs::create_directories(dir);
  const fs::path path = dir / file_name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path.string();
}

}  // namespace vehaero::fuzz
