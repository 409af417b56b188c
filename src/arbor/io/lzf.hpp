#pragma once
// LZF, the byte-oriented LZ77 variant PCD's binary_compressed encoding uses, through the reference
// implementation (liblzf-dev, compiled in; see lzf.cpp). The stream is a
// sequence of chunks, each opened by a control byte c:
//   c < 32   : a literal run; the next c + 1 bytes are copied to the output.
//   c >= 32  : a back-reference; length L = (c >> 5), and when L == 7 the next byte is added to it;
//              then one byte o; the output copies L + 2 bytes starting ((c & 31) << 8) + o + 1 bytes
//              back from its end (the copy may overlap what it is producing, which repeats a run).
// So a back-reference spans 3..264 bytes and reaches back at most 8192 bytes.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace arbor::io {

/// Corrupt or inconsistent LZF input. `offset()` is the byte of the compressed stream at fault.
class LzfError : public std::runtime_error {
 public:
  LzfError(std::size_t offset, const std::string& detail);
  std::size_t offset() const { return offset_; }
  const std::string& detail() const { return detail_; }

 private:
  std::size_t offset_;
  std::string detail_;
};

/// Compresses `size` bytes. Never fails; incompressible input grows by at most 1 byte in 32 (+1).
std::vector<std::uint8_t> lzf_compress(const std::uint8_t* data, std::size_t size);

/// Decompresses a whole stream that must produce exactly `expected_size` bytes. Throws LzfError
/// (a std::runtime_error) when a chunk overruns the input, reaches before the start of the output,
/// or the output size differs from `expected_size`.
std::vector<std::uint8_t> lzf_decompress(const std::uint8_t* data, std::size_t size,
                                         std::size_t expected_size);

}  // namespace arbor::io
