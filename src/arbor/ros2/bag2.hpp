#pragma once
// A ROS 2 bag as `ros2 bag record` leaves it, read with no ROS 2 installed: a directory holding
// metadata.yaml and its storage files (MCAP or SQLite 3, one or several after a split), or one
// such file alone. Compression: MCAP's own chunk compression (zstd, lz4), and rosbag2's (zstd) of
// whole files (`compression_mode: FILE`, files named *.zstd) or of each message (`MESSAGE`).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace arbor::ros2 {

struct Bag2Topic {
  std::string name, type, serialization_format;
  std::uint64_t messages = 0;
};

/// One message: its storage file, its key there (an MCAP message's index, an SQLite row) and its
/// log time (receive time, as rosbag2 records it).
struct Bag2MessageRef {
  std::uint32_t file = 0;
  std::int64_t key = 0;
  std::int64_t log_time_ns = 0;
};

class Bag2 {
 public:
  /// Opens a bag directory (metadata.yaml), or an .mcap or .db3 file. Throws io::FileError for a
  /// missing path or file, io::FormatError naming the file for a bad metadata.yaml, a storage file
  /// that is not MCAP / SQLite or is truncated or corrupt, io::ConfigError for a storage or
  /// compression arbor does not read.
  explicit Bag2(const std::filesystem::path& path);
  ~Bag2();
  Bag2(Bag2&&) noexcept;
  Bag2& operator=(Bag2&&) noexcept;

  const std::filesystem::path& path() const;
  /// "mcap" or "sqlite3".
  const std::string& storage() const;
  /// How it is compressed, in words: "none", "zstd chunks", "zstd messages", "zstd files", ...
  const std::string& compression() const;
  const std::vector<std::filesystem::path>& files() const;
  /// Every topic of every file (counts summed), by name.
  std::vector<Bag2Topic> topics() const;
  /// The messages of `topic` over every file, in log-time order.
  std::vector<Bag2MessageRef> messages(const std::string& topic) const;
  /// A message's serialised bytes (decompressed). Safe from several threads.
  std::vector<std::uint8_t> read(const Bag2MessageRef& m) const;
  /// The first `n` bytes of a message (all of it when shorter): what an index needs of each.
  std::vector<std::uint8_t> read_head(const Bag2MessageRef& m, std::size_t n) const;
  /// The file a message lies in, for errors.
  const std::filesystem::path& file_of(const Bag2MessageRef& m) const;
  /// The first and last log time over every message, in seconds (0, 0 for an empty bag).
  double start_s() const;
  double end_s() const;
  std::uint64_t message_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// True when `path` names a ROS 2 bag: a directory with a metadata.yaml, or a file ending in .mcap,
/// .db3 (either with .zstd after it).
bool is_bag2(const std::filesystem::path& path);

}  // namespace arbor::ros2
