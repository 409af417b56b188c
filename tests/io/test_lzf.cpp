// LZF (the reference codec, liblzf): round trips, repeatable compression, a stream written by hand
// from the format description, and corrupt streams (their errors naming the chunk at fault).
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "arbor/io/lzf.hpp"

namespace arbor::io {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes round_trip(const Bytes& input) {
  const Bytes packed = lzf_compress(input.data(), input.size());
  return lzf_decompress(packed.data(), packed.size(), input.size());
}

Bytes random_bytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  Bytes out(n);
  for (auto& b : out) b = static_cast<std::uint8_t>(byte(rng));
  return out;
}

/// Offset of the LzfError thrown by decompressing `stream`, or a test failure.
std::size_t error_offset(const Bytes& stream, std::size_t expected_size) {
  try {
    lzf_decompress(stream.data(), stream.size(), expected_size);
  } catch (const LzfError& e) {
    return e.offset();
  }
  ADD_FAILURE() << "no LzfError";
  return ~std::size_t{0};
}

TEST(Lzf, RoundTripRandomDataOfManySizes) {
  for (std::size_t n : {0, 1, 2, 3, 4, 31, 32, 33, 64, 1000, 65536, 300001}) {
    const Bytes input = random_bytes(n, static_cast<unsigned>(n) + 1);
    const Bytes packed = lzf_compress(input.data(), input.size());
    EXPECT_LE(packed.size(), n + n / 32 + 1) << n;  // incompressible data only pays literal headers
    EXPECT_EQ(lzf_decompress(packed.data(), packed.size(), n), input) << n;
  }
}

TEST(Lzf, RoundTripRepetitiveDataCompresses) {
  Bytes input;
  for (int i = 0; i < 50000; ++i) input.push_back(static_cast<std::uint8_t>("orchard row "[i % 12]));
  const Bytes packed = lzf_compress(input.data(), input.size());
  EXPECT_LT(packed.size(), input.size() / 20);
  EXPECT_EQ(lzf_decompress(packed.data(), packed.size(), input.size()), input);

  const Bytes zeros(100000, 0);
  const Bytes packed_zeros = lzf_compress(zeros.data(), zeros.size());
  EXPECT_LT(packed_zeros.size(), 1500u);
  EXPECT_EQ(round_trip(zeros), zeros);
}

TEST(Lzf, RoundTripMixedRunsAndNoise) {
  Bytes input = random_bytes(20000, 7);
  // Copies from 1 to 9000 bytes back: inside and just outside the 8192-byte window.
  for (std::size_t distance : {1, 2, 3, 100, 8191, 8192, 8193, 9000}) {
    const std::size_t start = input.size() - distance;
    for (std::size_t k = 0; k < 300; ++k) input.push_back(input[start + k % distance]);
  }
  EXPECT_EQ(round_trip(input), input);
}

// The same bytes compress to the same stream whatever was compressed before: outputs are
// reproducible. The codec is built with its hash table cleared on every call (INIT_HTAB=1) so that
// this holds by construction; Debian's shared liblzf (table left uninitialised, its header warning
// that output may differ between runs) also passed this check when tried by hand.
TEST(Lzf, CompressionIsRepeatable) {
  Bytes input = random_bytes(5000, 3);
  for (int i = 0; i < 20000; ++i) input.push_back(static_cast<std::uint8_t>("vine "[i % 5]));
  const Bytes first = lzf_compress(input.data(), input.size());
  for (unsigned seed = 10; seed < 14; ++seed) {
    const Bytes other = random_bytes(40000, seed);
    lzf_compress(other.data(), other.size());
    EXPECT_EQ(lzf_compress(input.data(), input.size()), first) << seed;
  }
}

TEST(Lzf, DecompressesHandMadeStream) {
  // literal "abc" | copy 6 from 3 back | literal "d" | copy 100 from 1 back (long form: 7 + 91 + 2).
  const Bytes stream = {0x02, 'a', 'b', 'c', (4 << 5) | 0, 2, 0x00, 'd', 0xE0, 91, 0};
  const Bytes out = lzf_decompress(stream.data(), stream.size(), 9 + 1 + 100);
  const std::string text(out.begin(), out.end());
  EXPECT_EQ(text, "abcabcabcd" + std::string(100, 'd'));
}

TEST(Lzf, DecompressesFarBackReference) {
  // 8192 is the farthest reach: offset bits all ones (0x1f high, 0xff low).
  Bytes stream;
  Bytes expected;
  for (int run = 0; run < 256; ++run) {
    stream.push_back(31);
    for (int k = 0; k < 32; ++k) {
      const auto b = static_cast<std::uint8_t>(run * 7 + k);
      stream.push_back(b);
      expected.push_back(b);
    }
  }
  stream.insert(stream.end(), {(1 << 5) | 0x1f, 0xff});
  expected.insert(expected.end(), expected.begin(), expected.begin() + 3);
  EXPECT_EQ(lzf_decompress(stream.data(), stream.size(), expected.size()), expected);
}

TEST(Lzf, CorruptStreamsThrowWithOffset) {
  EXPECT_EQ(error_offset({0x05, 'a', 'b'}, 6), 0u);                  // literal runs past the input
  EXPECT_EQ(error_offset({0x00, 'a', 0x20, 0x01}, 4), 2u);           // reaches 2 back, only 1 produced
  EXPECT_EQ(error_offset({0x40, 0x00}, 4), 0u);                      // back-reference before any output
  EXPECT_EQ(error_offset({0x00, 'a', 0xE0}, 20), 2u);                // long form without its length byte
  EXPECT_EQ(error_offset({0x00, 'a', 0x20}, 4), 2u);                 // missing offset byte
  EXPECT_EQ(error_offset({0x01, 'a', 'b', 0x01, 'c', 'd'}, 3), 3u);  // output larger than expected
  EXPECT_EQ(error_offset({0x01, 'a', 'b'}, 3), 3u);                  // output smaller than expected
  EXPECT_EQ(error_offset({0x01, 'a', 'b'}, 1000000), 3u);            // cannot expand that far at all
}

TEST(Lzf, ErrorIsARuntimeErrorNamingTheOffset) {
  const Bytes stream = {0x00, 'a', 0x20, 0x05};
  try {
    lzf_decompress(stream.data(), stream.size(), 4);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("byte 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace arbor::io
