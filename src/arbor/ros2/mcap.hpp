#pragma once
// MCAP, the container ROS 2 records into by default since Iron (and rosbag2's `-s mcap` before):
// magic, then records (uint8 opcode, uint64 length, content), chunks of records compressed with
// zstd or lz4, a summary section and a footer (https://mcap.dev/spec). McapFile indexes a file in
// one pass over its data section, decompressing each chunk once; McapWriter writes chunked files
// with message indexes and a summary, as the reference writer does.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "arbor/ros2/compression.hpp"

namespace arbor::ros2 {

struct McapSchema {
  std::uint16_t id = 0;
  std::string name;      ///< the message type, e.g. sensor_msgs/msg/PointCloud2
  std::string encoding;  ///< ros2msg, ros2idl, ...
  std::string data;      ///< the definition
};

struct McapChannel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic;
  std::string message_encoding;  ///< cdr for ROS 2
};

/// Where one message's data lies: in a chunk (its record's file offset and the data's offset in the
/// decompressed records) or, unchunked, in the file itself.
struct McapMessageRef {
  static constexpr std::uint64_t kNoChunk = ~std::uint64_t{0};
  std::uint16_t channel = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t chunk_offset = kNoChunk;
  std::uint64_t offset = 0, size = 0;
};

class McapFile {
 public:
  /// Called once a message while indexing, with its bytes (valid during the call only).
  using Visitor = std::function<void(const McapMessageRef&, const std::uint8_t* data, std::size_t size)>;

  /// Opens and indexes `file`. Throws io::FileError when it cannot be read, io::FormatError (file,
  /// byte offset) when it is not an MCAP file, is truncated (no footer), or a record, a chunk's
  /// compression or CRC, or a message's channel is bad. `visit` (may be empty) sees every message.
  explicit McapFile(const std::filesystem::path& file, const Visitor& visit = {});
  ~McapFile();
  McapFile(McapFile&&) noexcept;
  McapFile& operator=(McapFile&&) noexcept;

  const std::filesystem::path& path() const;
  const std::string& profile() const;  ///< the header's profile: "ros2" for rosbag2
  const std::map<std::uint16_t, McapSchema>& schemas() const;
  const std::map<std::uint16_t, McapChannel>& channels() const;
  /// Every message, in file order.
  const std::vector<McapMessageRef>& messages() const;
  /// The codecs of the file's chunks ("zstd", "lz4", "" for none), each once.
  const std::vector<std::string>& chunk_compressions() const;

  /// The bytes of one message (its chunk decompressed again; the last one is kept). Throws
  /// io::FormatError / io::FileError. Serialised internally: safe from several threads.
  std::vector<std::uint8_t> read(const McapMessageRef& message) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct McapWriterConfig {
  Codec compression = Codec::Zstd;                 ///< of the chunks
  std::size_t chunk_bytes = std::size_t{4} << 20;  ///< a chunk is closed once its records reach this
  std::string profile = "ros2";
  std::string library = "arbor";
};

/// Writes an MCAP file: into a temporary file beside it, renamed over it by close().
class McapWriter {
 public:
  /// Throws io::FileError when the temporary file cannot be created.
  explicit McapWriter(const std::filesystem::path& file, McapWriterConfig config = {});
  /// Removes the temporary file unless closed.
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding);
  /// Appends a message; log times must not go backwards within a channel (std::invalid_argument).
  void write(std::uint16_t channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             const std::vector<std::uint8_t>& data);
  /// Writes the last chunk, the summary and the footer, and renames the file into place. Throws
  /// io::FileError.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arbor::ros2
