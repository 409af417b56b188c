#pragma once
// An output file that appears under its name only once it is whole: written to a temporary file in
// the same directory (so the final rename is atomic; the process id keeps concurrent writers
// apart), then renamed over the target. A failure or an exception before commit() removes the
// temporary and leaves whatever was there before untouched.
#include <filesystem>
#include <fstream>
#include <string>

namespace arbor::io {

class AtomicFile {
 public:
  /// Opens the temporary file; throws FileError naming `file` when it cannot.
  explicit AtomicFile(const std::filesystem::path& file);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  /// Closes, checks every write succeeded (a full disk shows here), renames; throws FileError.
  void commit();

 private:
  std::filesystem::path file_, temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

/// The whole of `text` into `file` through an AtomicFile.
void write_file_atomically(const std::filesystem::path& file, const std::string& text);

}  // namespace arbor::io
