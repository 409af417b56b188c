// LiDAR beam tables: sizes, order, end points, spacing, and a fingerprint of every bit, so that the
// tables the simulator and the front end share stay exactly as they were measured or computed.
// (That the two presets use these tables is tested in tests/sim/test_beam_presets.cpp: this
// executable links arbor::core only.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "arbor/core/beam_tables.hpp"

namespace arbor {
namespace {

// FNV-1a over the little-endian bits of every angle.
std::uint64_t fingerprint(const std::vector<float>& table) {
  std::uint64_t hash = 0xCBF29CE484222325ull;
  for (float v : table) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 4; ++i) {
      hash ^= (bits >> (8 * i)) & 0xFFu;
      hash *= 0x100000001B3ull;
    }
  }
  return hash;
}

// Beam count, strictly increasing from ring 0, the lowest and highest beam, and every bit.
void expect_table(const std::vector<float>& table, std::size_t beams, float lowest_deg, float highest_deg,
                  std::uint64_t bits) {
  ASSERT_EQ(table.size(), beams);
  for (std::size_t i = 1; i < table.size(); ++i) EXPECT_LT(table[i - 1], table[i]) << "beam " << i;
  EXPECT_EQ(table.front(), lowest_deg);
  EXPECT_EQ(table.back(), highest_deg);
  EXPECT_EQ(fingerprint(table), bits);
}

TEST(BeamTables, Os1_64IsUniformOver45Degrees) {
  const std::vector<float> e = os1_64_elevation_deg();
  ASSERT_NO_FATAL_FAILURE(expect_table(e, 64, -22.5f, 22.5f, 0xD1BD1C29CE4AF47Dull));
  // As config/sensors/os1-64.yaml spells them.
  EXPECT_EQ(e[1], -21.785715f);
  EXPECT_EQ(e[31], -0.35714287f);
  EXPECT_EQ(e[32], 0.35714287f);
  for (std::size_t i = 1; i < e.size(); ++i) EXPECT_NEAR(e[i] - e[i - 1], 45.0 / 63.0, 1e-5) << i;
}

TEST(BeamTables, Hdl64eIsTheUTexasCalibration) {
  const std::vector<float> e = hdl_64e_elevation_deg();
  ASSERT_NO_FATAL_FAILURE(expect_table(e, 64, -24.7110f, 2.0208f, 0xAF9FB92C8768FED7ull));
  EXPECT_EQ(e[31], -8.9497f);
  EXPECT_EQ(e[32], -8.5208f);
  // Upper block of 32 lasers 0.34 deg apart, lower block about 0.51 deg apart on average.
  for (std::size_t i = 33; i < e.size(); ++i) EXPECT_NEAR(e[i] - e[i - 1], 0.34, 0.002) << i;
  EXPECT_NEAR((e[31] - e[0]) / 31.0f, 0.51, 0.005);
}

TEST(BeamTables, Vlp16IsTwoDegreesApart) {
  const std::vector<float> e = vlp_16_elevation_deg();
  ASSERT_NO_FATAL_FAILURE(expect_table(e, 16, -15.0f, 15.0f, 0x2B76DB0774AC3255ull));
  for (std::size_t i = 0; i < e.size(); ++i) EXPECT_EQ(e[i], -15.0f + 2.0f * static_cast<float>(i)) << i;
}

TEST(BeamTables, FingerprintSeesTheLastBit) {
  std::vector<float> e = hdl_64e_elevation_deg();
  const std::uint64_t before = fingerprint(e);
  e[17] = std::nextafter(e[17], 0.0f);
  EXPECT_NE(fingerprint(e), before);
}

}  // namespace
}  // namespace arbor
