#include "vehaero/core/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "vehaero/core/error.hpp"

namespace vehaero {

AtomicFile::AtomicFile(std::string path, std::ios::openmode mode) : path_(std::move(path)) {
  out_.open(partial_path(), mode);
  if (!out_) throw Error(Location{path_, 0, ""}, fmt::format("cannot open '{}' for writing", partial_path()));
}

AtomicFile::~AtomicFile() {
  if (out_.is_open()) out_.close();
}

void AtomicFile::commit() {
  if (committed_) return;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok)
    throw Error(Location{path_, 0, ""}, "writing failed (disk full?); the data stays in the .partial file");
  rename_file(partial_path(), path_);
  committed_ = true;
}

void prepare_output_directory(const std::string& directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec)
    throw Error(Location{directory, 0, ""},
                fmt::format("cannot create the output directory: {}", ec.message()));
  if (!fs::is_directory(directory, ec))
    throw Error(Location{directory, 0, ""}, "the output directory is not a directory");
  // A probe file, written and removed: permissions alone miss read-only mounts and full disks.
  const fs::path probe = fs::path(directory) / ".vehaero_write_test";
  std::FILE* f = std::fopen(probe.c_str(), "w");
  const bool written = f && std::fputs("x", f) >= 0 && std::fflush(f) == 0;
  const int error = errno;
  if (f) std::fclose(f);
  fs::remove(probe, ec);
  if (!written)
    throw Error(Location{directory, 0, ""},
                fmt::format("cannot write in the output directory: {}", std::strerror(error)));
}

void rename_file(const std::string& from, const std::string& to) {
  if (std::rename(from.c_str(), to.c_str()) != 0)
    throw Error(Location{to, 0, ""}, fmt::format("cannot rename '{}' to it: {}", from, std::strerror(errno)));
}

}  // namespace vehaero
