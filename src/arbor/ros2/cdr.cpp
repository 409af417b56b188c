#include "arbor/ros2/cdr.hpp"

#include <algorithm>
#include <limits>
#include <utility>

#include "arbor/io/error.hpp"

namespace arbor::ros2 {
namespace {

constexpr std::size_t kHeaderBytes = 4;

bool host_little_endian() {
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

}  // namespace

CdrReader::CdrReader(const std::uint8_t* data, std::size_t size, std::filesystem::path file,
                     std::string where)
    : file_(std::move(file)), where_(std::move(where)) {
  if (size < kHeaderBytes) {
    throw io::FormatError(file_, where_,
                          "a CDR message of " + std::to_string(size) + " bytes (the header alone is 4)");
  }
  // 0x0000 CDR_BE, 0x0001 CDR_LE, 0x0002 PL_CDR_BE, 0x0003 PL_CDR_LE.
  if (data[0] != 0 || data[1] > 3) {
    throw io::FormatError(file_, where_,
                          "not a CDR message (encapsulation " + std::to_string(data[0]) + "," +
                              std::to_string(data[1]) + "; ROS 2's cdr is 0,1 or 0,0)");
  }
  little_ = (data[1] & 1) != 0;
  swap_ = little_ != host_little_endian();
  body_ = data + kHeaderBytes;
  size_ = size - kHeaderBytes;
}

void CdrReader::fail(const std::string& message) const {
  throw io::FormatError(file_, where_, "CDR byte " + std::to_string(pos_ + kHeaderBytes) + ": " + message);
}

void CdrReader::need(std::size_t n, const char* what) const {
  if (n > size_ - pos_) {
    fail(std::string(what) + " of " + std::to_string(n) + " bytes runs past the message's end (" +
         std::to_string(size_ - pos_) + " left)");
  }
}

void CdrReader::reverse(unsigned char* bytes, std::size_t n) { std::reverse(bytes, bytes + n); }

void CdrReader::align(std::size_t n) {
  const std::size_t pad = (n - pos_ % n) % n;
  // Trailing padding may be cut at the end of a message; a read after it is checked itself.
  pos_ = std::min(size_, pos_ + pad);
}

bool CdrReader::read_bool() {
  const auto b = read<std::uint8_t>();
  if (b > 1) fail("a bool of value " + std::to_string(b));
  return b == 1;
}

std::string CdrReader::read_string() {
  const auto n = read<std::uint32_t>();
  if (n == 0) return {};  // some writers give an empty string no NUL
  need(n, "a string");
  const char* p = reinterpret_cast<const char*>(body_ + pos_);
  if (p[n - 1] != '\0') fail("a string of " + std::to_string(n) + " bytes without its closing NUL");
  pos_ += n;
  return std::string(p, n - 1);
}

std::uint32_t CdrReader::read_length(std::size_t min_element_bytes) {
  const auto n = read<std::uint32_t>();
  if (min_element_bytes > 0 && n > (size_ - pos_) / min_element_bytes) {
    fail("a sequence of " + std::to_string(n) + " elements runs past the message's end (" +
         std::to_string(size_ - pos_) + " bytes left)");
  }
  return n;
}

const std::uint8_t* CdrReader::read_bytes(std::size_t n) {
  need(n, "a byte array");
  const std::uint8_t* p = body_ + pos_;
  pos_ += n;
  return p;
}

CdrWriter::CdrWriter(bool little_endian) : swap_(little_endian != host_little_endian()) {
  buffer_ = {0, static_cast<std::uint8_t>(little_endian ? 1 : 0), 0, 0};
}

void CdrWriter::align(std::size_t n) {
  const std::size_t pos = buffer_.size() - kHeaderBytes;
  buffer_.resize(buffer_.size() + (n - pos % n) % n, 0);
}

void CdrWriter::write_string(const std::string& s) {
  write_length(s.size() + 1);
  buffer_.insert(buffer_.end(), s.begin(), s.end());
  buffer_.push_back(0);
}

void CdrWriter::write_length(std::size_t n) {
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("CDR: a sequence beyond 2^32 elements");
  write<std::uint32_t>(static_cast<std::uint32_t>(n));
}

void CdrWriter::write_bytes(const std::uint8_t* data, std::size_t n) {
  buffer_.insert(buffer_.end(), data, data + n);
}

}  // namespace arbor::ros2
