#include "arbor/io/atomic_file.hpp"

#include <unistd.h>

#include <system_error>

#include "arbor/io/error.hpp"

namespace arbor::io {

AtomicFile::AtomicFile(const std::filesystem::path& file) : file_(file) {
  temporary_ = file;
  temporary_ += ".tmp-" + std::to_string(::getpid());
  out_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!out_) throw FileError(file_, "", "cannot open for writing (as " + temporary_.string() + ")");
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

void AtomicFile::commit() {
  out_.close();
  if (!out_)
    throw FileError(file_, "", "write failed (disk full?); " + file_.filename().string() + " left as it was");
  std::error_code ec;
  std::filesystem::rename(temporary_, file_, ec);
  if (ec) throw FileError(file_, "", "cannot rename " + temporary_.string() + " over it: " + ec.message());
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& file, const std::string& text) {
  AtomicFile out(file);
  out.stream().write(text.data(), static_cast<std::streamsize>(text.size()));
  out.commit();
}

}  // namespace arbor::io
