#pragma once
// CDR, the encoding ROS 2 serialises messages in (OMG XCDR version 1, as Fast DDS and Cyclone DDS
// write it for the default rmw): a 4-byte encapsulation header (0x00 0x00 big-endian, 0x00 0x01
// little-endian, then two option bytes), then each primitive aligned to its own size counted from
// the byte after the header; strings are a uint32 length that counts the closing NUL, then the
// bytes and the NUL; sequences a uint32 element count, then the elements; fixed arrays only the
// elements. Every read is bounds-checked: a length that runs past the buffer is an io::FormatError.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace arbor::ros2 {

class CdrReader {
 public:
  /// Reads the encapsulation header; throws io::FormatError(file, where) when it is neither CDR_BE
  /// nor CDR_LE (nor their parameter-list variants, which plain messages never use) or is cut.
  CdrReader(const std::uint8_t* data, std::size_t size, std::filesystem::path file, std::string where);

  bool little_endian() const { return little_; }
  /// Bytes read since the header.
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return size_ - pos_; }

  /// A primitive (integers, float, double), aligned to its size and in the buffer's byte order.
  template <class T>
  T read() {
    static_assert(std::is_arithmetic_v<T>, "CDR primitives only");
    align(sizeof(T));
    need(sizeof(T), "a value");
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, body_ + pos_, sizeof(T));
    if (swap_) reverse(bytes, sizeof(T));
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  /// A bool byte; anything but 0 or 1 is an error.
  bool read_bool();
  /// A string: its length (with the NUL) then the bytes; refuses a missing NUL.
  std::string read_string();
  /// A sequence's element count, checked against what is left for elements of at least
  /// `min_element_bytes` each.
  std::uint32_t read_length(std::size_t min_element_bytes);
  /// `n` raw bytes (uint8[] data); returns where they start in the buffer.
  const std::uint8_t* read_bytes(std::size_t n);
  /// Skips to the next multiple of `n` bytes since the header.
  void align(std::size_t n);

  /// Throws io::FormatError(file, where, "<what> at byte N: <message>").
  [[noreturn]] void fail(const std::string& message) const;

 private:
  void need(std::size_t n, const char* what) const;
  static void reverse(unsigned char* bytes, std::size_t n);

  const std::uint8_t* body_ = nullptr;
  std::size_t size_ = 0, pos_ = 0;
  bool little_ = true, swap_ = false;
  std::filesystem::path file_;
  std::string where_;
};

class CdrWriter {
 public:
  /// Starts a message with the encapsulation header for `little_endian` (CDR_LE or CDR_BE).
  explicit CdrWriter(bool little_endian = true);

  template <class T>
  void write(T value) {
    static_assert(std::is_arithmetic_v<T>, "CDR primitives only");
    align(sizeof(T));
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if (swap_) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    }
    buffer_.insert(buffer_.end(), bytes, bytes + sizeof(T));
  }
  void write_bool(bool value) { buffer_.push_back(value ? 1 : 0); }
  void write_string(const std::string& s);
  void write_length(std::size_t n);
  void write_bytes(const std::uint8_t* data, std::size_t n);
  void align(std::size_t n);

  const std::vector<std::uint8_t>& buffer() const { return buffer_; }
  std::vector<std::uint8_t> take() { return std::move(buffer_); }

 private:
  std::vector<std::uint8_t> buffer_;
  bool swap_ = false;
};

}  // namespace arbor::ros2
