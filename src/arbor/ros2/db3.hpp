#pragma once
// rosbag2's SQLite 3 storage (`.db3`, the default before Iron): a `topics` table (id, name, type,
// serialization_format, ...) and a `messages` table (id, topic_id, timestamp ns, data), read with
// Debian's libsqlite3; every schema version rosbag2 has written (Foxy's, and the later ones with
// `schema`, `metadata` and `message_definitions` tables) has these columns.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace arbor::ros2 {

struct Db3Topic {
  std::int64_t id = 0;
  std::string name, type, serialization_format;
  std::uint64_t messages = 0;
  std::int64_t first_ns = 0, last_ns = 0;  ///< of its messages' timestamps
};

struct Db3MessageRef {
  std::int64_t row = 0;  ///< messages.id
  std::int64_t topic_id = 0;
  std::int64_t log_time_ns = 0;  ///< messages.timestamp
};

class Db3File {
 public:
  /// Opens `file` read-only (immutable: a bag on a read-only disk opens too). Throws io::FileError
  /// when it is missing, io::FormatError when it is not an SQLite database or has no rosbag2 tables.
  explicit Db3File(const std::filesystem::path& file);
  ~Db3File();
  Db3File(Db3File&&) noexcept;
  Db3File& operator=(Db3File&&) noexcept;

  const std::filesystem::path& path() const;
  /// Every topic with its message count, by id.
  const std::vector<Db3Topic>& topics() const;
  /// The messages of a topic in timestamp order (then by row).
  std::vector<Db3MessageRef> messages(std::int64_t topic_id) const;
  /// The first `max_bytes` bytes of a message's data (all of it with max_bytes = 0). Throws
  /// io::FormatError when the row is gone. Serialised internally: safe from several threads.
  std::vector<std::uint8_t> read(std::int64_t row, std::size_t max_bytes = 0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes a new `.db3` (the schema of rosbag2's version 3, as Humble writes it) beside its name
/// and renames it into place on close().
class Db3Writer {
 public:
  explicit Db3Writer(const std::filesystem::path& file);
  ~Db3Writer();
  Db3Writer(const Db3Writer&) = delete;
  Db3Writer& operator=(const Db3Writer&) = delete;

  /// Returns the topic's id.
  std::int64_t add_topic(const std::string& name, const std::string& type, const std::string& qos_profiles);
  void write(std::int64_t topic_id, std::int64_t log_time_ns, const std::vector<std::uint8_t>& data);
  /// Commits and renames the file into place. Throws io::FileError.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arbor::ros2
