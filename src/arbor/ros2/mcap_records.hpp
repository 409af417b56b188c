#pragma once
// MCAP's record layout (internal to ros2/): opcodes, little-endian fields read with bounds checks,
// and written into a byte buffer.
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "arbor/io/error.hpp"

namespace arbor::ros2::mcap_detail {

inline constexpr unsigned char kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// channel u16, sequence u32, log_time u64, publish_time u64: what precedes a message's data.
inline constexpr std::uint64_t kMessageFieldBytes = 22;
/// Larger chunks are taken for corruption (a reference writer's are a few MB, or one message).
inline constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;

inline std::uint32_t crc32_of(const std::uint8_t* data, std::size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (n > 0) {  // zlib takes 32-bit lengths
    const auto part = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = crc32(crc, data, part);
    data += part;
    n -= part;
  }
  return static_cast<std::uint32_t>(crc);
}

/// Reads one record's content; errors name the file and the record's byte offset.
class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::uint64_t size, const std::filesystem::path& file,
         std::uint64_t offset)
      : p_(data), n_(size), file_(file), offset_(offset) {}

  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::string str() {
    const std::uint32_t len = u32();
    const std::uint8_t* s = take(len, "a string");
    return std::string(reinterpret_cast<const char*>(s), len);
  }
  const std::uint8_t* take(std::uint64_t len, const char* what) {
    if (len > n_ - pos_)
      fail(std::string(what) + " of " + std::to_string(len) + " bytes runs past its record's end");
    const std::uint8_t* s = p_ + pos_;
    pos_ += len;
    return s;
  }
  std::uint64_t left() const { return n_ - pos_; }
  std::string where() const { return io::at_byte(offset_); }
  [[noreturn]] void fail(const std::string& message) const { throw io::FormatError(file_, where(), message); }

 private:
  std::uint64_t le(int bytes) {
    const std::uint8_t* b = take(static_cast<std::uint64_t>(bytes), "a field");
    std::uint64_t v = 0;
    for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | b[i];
    return v;
  }

  const std::uint8_t* p_;
  std::uint64_t n_, pos_ = 0;
  const std::filesystem::path& file_;
  std::uint64_t offset_;
};

/// Little-endian fields appended to a buffer.
struct Bytes {
  std::vector<std::uint8_t> b;

  void le(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u8(std::uint8_t v) { b.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  void raw(const std::uint8_t* data, std::size_t n) { b.insert(b.end(), data, data + n); }
  /// A record: opcode, content length, content.
  void record(std::uint8_t op, const Bytes& content) {
    u8(op);
    u64(content.b.size());
    raw(content.b.data(), content.b.size());
  }
};

}  // namespace arbor::ros2::mcap_detail
