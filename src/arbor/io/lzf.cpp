// The reference LZF (liblzf-dev, Marc Lehmann's; compiled into arbor_io from Debian's sources)
// compresses and decompresses. What is ours: the error of a stream it refuses names the chunk at
// fault, found by walking the control bytes without writing anything (liblzf says only that the
// stream is corrupt or too long).
#include "arbor/io/lzf.hpp"

extern "C" {
#include <lzf.h>
}

#include <cerrno>
#include <limits>

namespace arbor::io {
namespace {

constexpr std::size_t kMaxLiteral = 32;    // control bytes 0..31
constexpr std::size_t kMaxExpansion = 88;  // a 3-byte back-reference yields at most 264 bytes

// Where and why a stream that should give expected_size bytes fails: the first chunk that runs past
// the input, reaches before the start of the output or past expected_size, else the size produced.
LzfError fault_of(const std::uint8_t* data, std::size_t size, std::size_t expected_size) {
  std::size_t pos = 0, produced = 0;
  while (pos < size) {
    const std::size_t chunk = pos;
    const std::size_t control = data[pos++];
    if (control < kMaxLiteral) {
      const std::size_t run = control + 1;
      if (run > size - pos)
        return {chunk, "literal run of " + std::to_string(run) + " bytes overruns the end of the input"};
      if (run > expected_size - produced)
        return {chunk, "output exceeds the expected " + std::to_string(expected_size) + " bytes"};
      produced += run;
      pos += run;
      continue;
    }
    std::size_t length = control >> 5;
    if (length == 7) {
      if (pos >= size) return {chunk, "back-reference length byte missing at the end of the input"};
      length += data[pos++];
    }
    if (pos >= size) return {chunk, "back-reference offset byte missing at the end of the input"};
    const std::size_t distance = ((control & 0x1fu) << 8) + data[pos++] + 1;
    length += 2;
    if (distance > produced)
      return {chunk, "back-reference reaches " + std::to_string(distance) + " bytes back but only " +
                         std::to_string(produced) + " have been produced"};
    if (length > expected_size - produced)
      return {chunk, "output exceeds the expected " + std::to_string(expected_size) + " bytes"};
    produced += length;
  }
  return {size, "stream produced " + std::to_string(produced) + " bytes, expected " +
                    std::to_string(expected_size)};
}

}  // namespace

LzfError::LzfError(std::size_t offset, const std::string& detail)
    : std::runtime_error("LZF byte " + std::to_string(offset) + ": " + detail),
      offset_(offset),
      detail_(detail) {}

std::vector<std::uint8_t> lzf_compress(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return {};
  if (size > std::numeric_limits<unsigned>::max() / 2)
    throw std::length_error("lzf_compress: more than 2 GB in one block");
  // liblzf hashes the first two bytes before it looks at the length: a 1-byte input is read one
  // byte past its end (ASan in `make test-sanitize-quick` found it). That hash is never used for
  // so short an input, so a padded copy gives the same output.
  const std::uint8_t padded[2] = {data[0], 0};
  if (size == 1) data = padded;
  // liblzf's output stays under 104 % of the input; this room never makes it give up.
  std::vector<std::uint8_t> out(size + size / 16 + 64);
  const unsigned n =
      ::lzf_compress(data, static_cast<unsigned>(size), out.data(), static_cast<unsigned>(out.size()));
  if (n == 0) throw std::logic_error("lzf_compress: the output buffer was too small");
  out.resize(n);
  return out;
}

std::vector<std::uint8_t> lzf_decompress(const std::uint8_t* data, std::size_t size,
                                         std::size_t expected_size) {
  // Checked up front so a corrupt size field cannot make us allocate gigabytes.
  if (expected_size / kMaxExpansion > size)
    throw LzfError(
        size, std::to_string(size) + " compressed bytes cannot expand to " + std::to_string(expected_size));
  if (size > std::numeric_limits<unsigned>::max() || expected_size > std::numeric_limits<unsigned>::max())
    throw LzfError(0, "more than 4 GB in one block");
  std::vector<std::uint8_t> out(expected_size);
  if (size == 0) {
    if (expected_size == 0) return out;
    throw fault_of(data, size, expected_size);
  }
  // One byte of room more than expected: a stream that produces more fails here as too long
  // (E2BIG) rather than being cut to size.
  out.resize(expected_size + 1);
  errno = 0;
  const unsigned n =
      ::lzf_decompress(data, static_cast<unsigned>(size), out.data(), static_cast<unsigned>(out.size()));
  if (n != expected_size) throw fault_of(data, size, expected_size);
  out.resize(expected_size);
  return out;
}

}  // namespace arbor::io
