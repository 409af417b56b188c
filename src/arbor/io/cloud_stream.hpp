#pragma once
// A cloud too large to hold whole, written as it is produced (the global map of a long run, tile by
// tile). The parts go to a scratch file beside the first output as they come; commit() writes every
// output from it (PCD binary_compressed, PLY binary little endian), each atomically, then removes
// the scratch file. What is held in memory is a few MiB, whatever the cloud's size.
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <vector>

#include "arbor/core/point_cloud.hpp"

namespace arbor::io {

class CloudStreamWriter {
 public:
  enum class Format { PcdCompressed, PlyBinary };
  struct Output {
    std::filesystem::path file;
    Format format = Format::PcdCompressed;
  };

  /// `intensity`: every part carries intensities and they are written; otherwise none are. Throws
  /// FileError when the scratch file cannot be created, std::invalid_argument without an output.
  CloudStreamWriter(std::vector<Output> outputs, bool intensity);
  /// Removes the scratch file; outputs not committed are left as they were.
  ~CloudStreamWriter();
  CloudStreamWriter(const CloudStreamWriter&) = delete;
  CloudStreamWriter& operator=(const CloudStreamWriter&) = delete;

  /// Adds the points of `part`. FormatError (naming the first output) for a non-finite value or an
  /// intensity channel that does not match the writer's; nothing of that part is added then.
  void append(const PointCloud& part);
  std::size_t size() const { return points_; }
  /// Writes every output (FileError when one cannot be written: the ones before it are written, it
  /// and the ones after it are left as they were). Once only.
  void commit();

 private:
  std::vector<Output> outputs_;
  bool intensity_;
  std::filesystem::path scratch_;
  std::ofstream spill_;
  std::size_t points_ = 0;
  bool committed_ = false;
};

}  // namespace arbor::io
