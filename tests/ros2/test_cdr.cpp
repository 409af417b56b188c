// CDR: primitives and strings round-trip in both byte orders with their alignment; the big-endian
// encoding is the little-endian one with each value's bytes reversed; lengths running past the end
// are refused.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "arbor/io/error.hpp"
#include "arbor/ros2/cdr.hpp"

namespace arbor::ros2 {
namespace {

std::vector<std::uint8_t> sample(bool little) {
  CdrWriter w(little);
  w.write<std::uint8_t>(7);
  w.write<double>(-2.5);  // aligned to 8: seven bytes of padding before it
  w.write<std::int16_t>(-300);
  w.write_string("frame");
  w.write<std::uint32_t>(0xDEADBEEF);
  w.write_bool(true);
  w.write<std::int64_t>(std::numeric_limits<std::int64_t>::min());
  return w.take();
}

TEST(Cdr, PrimitivesAndStringsRoundTripInBothByteOrders) {
  for (const bool little : {true, false}) {
    const auto bytes = sample(little);
    EXPECT_EQ(bytes[1], little ? 1 : 0);
    // u8 @0, double @8, int16 @16, string @20 (length, 6 bytes), u32 @32, bool @36, int64 @40: 48 bytes.
    EXPECT_EQ(bytes.size(), 4u + 48);
    CdrReader r(bytes.data(), bytes.size(), "sample", "");
    EXPECT_EQ(r.little_endian(), little);
    EXPECT_EQ(r.read<std::uint8_t>(), 7);
    EXPECT_EQ(r.read<double>(), -2.5);
    EXPECT_EQ(r.position(), 16u);
    EXPECT_EQ(r.read<std::int16_t>(), -300);
    EXPECT_EQ(r.read_string(), "frame");
    EXPECT_EQ(r.read<std::uint32_t>(), 0xDEADBEEF);
    EXPECT_TRUE(r.read_bool());
    EXPECT_EQ(r.read<std::int64_t>(), std::numeric_limits<std::int64_t>::min());
    EXPECT_EQ(r.remaining(), 0u);
  }
}

TEST(Cdr, BigEndianIsEachValueReversed) {
  const auto le = sample(true), be = sample(false);
  ASSERT_EQ(le.size(), be.size());
  // The double at body offset 8 (bytes 12..19 with the header).
  for (int k = 0; k < 8; ++k) EXPECT_EQ(le[12 + k], be[19 - k]);
  // The string's bytes are the same in both.
  EXPECT_EQ(std::memcmp(le.data() + 28, be.data() + 28, 6), 0);
}

TEST(Cdr, CutOrOverlongMessagesAreFormatErrors) {
  const auto bytes = sample(true);
  EXPECT_THROW(CdrReader(bytes.data(), 3, "m", ""), io::FormatError);
  const std::vector<std::uint8_t> not_cdr = {7, 7, 0, 0, 1, 2, 3, 4};
  EXPECT_THROW(CdrReader(not_cdr.data(), not_cdr.size(), "m", ""), io::FormatError);
  CdrReader cut(bytes.data(), 15, "m", "");
  cut.read<std::uint8_t>();
  EXPECT_THROW(cut.read<double>(), io::FormatError);  // 8 bytes needed after the padding, 3 left
  CdrWriter w;
  w.write<std::uint32_t>(1000000);  // a string claiming a megabyte
  w.write<std::uint32_t>(0);
  const auto lie = w.take();
  CdrReader r(lie.data(), lie.size(), "m", "");
  try {
    r.read_string();
    FAIL() << "an overlong string was read";
  } catch (const io::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("runs past the message's end"), std::string::npos) << e.what();
  }
  CdrReader seq(lie.data(), lie.size(), "m", "");
  EXPECT_THROW(seq.read_length(4), io::FormatError);
  const std::vector<std::uint8_t> bad_bool = {0, 1, 0, 0, 2};
  CdrReader b(bad_bool.data(), bad_bool.size(), "m", "");
  EXPECT_THROW(b.read_bool(), io::FormatError);
}

}  // namespace
}  // namespace arbor::ros2
