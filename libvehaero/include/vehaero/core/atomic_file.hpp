#pragma once
// Output files that never look complete before they are: data goes to "<path>.partial" and is
// renamed to <path> by commit(). An AtomicFile destroyed without commit() keeps the ".partial"
// file (useful after a crash, and clearly marked) and leaves any older <path> untouched.
#include <fstream>
#include <string>

namespace vehaero {

class AtomicFile {
 public:
  /// Opens "<path>.partial" for writing; throws vehaero::Error naming the path if it cannot.
  explicit AtomicFile(std::string path, std::ios::openmode mode = std::ios::out | std::ios::trunc);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  const std::string& path() const { return path_; }
  std::string partial_path() const { return path_ + ".partial"; }
  /// Flushes, closes and renames the partial file to its final name.
  void commit();
  bool committed() const { return committed_; }

 private:
  std::string path_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Creates `directory` (and its parents) if needed and checks that a file can be created in it;
/// throws vehaero::Error naming the directory and the system's reason (not a directory, read-only
/// file system, no permission, disk full) otherwise. Call it before a run's first output.
void prepare_output_directory(const std::string& directory);

/// Renames `from` to `to` atomically (same file system); throws vehaero::Error on failure.
void rename_file(const std::string& from, const std::string& to);

}  // namespace vehaero
