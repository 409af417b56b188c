// Damaged ROS 2 bags never crash the reader: hundreds of copies of a small bag with random bytes
// changed or cut off (MCAP uncompressed, so that the parser and not a CRC meets the damage; MCAP
// in zstd; SQLite) either read or throw an io error. Under the sanitizers this is a small fuzzer.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "arbor/io/error.hpp"
#include "arbor/ros2/bag2_scans.hpp"
#include "arbor/ros2/bag2_writer.hpp"
#include "test_support.hpp"
#include "walled_scans.hpp"

namespace arbor::ros2 {
namespace {

namespace fs = std::filesystem;

std::vector<char> slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A bag of three small clouds (the first 200 points of simulated sweeps).
fs::path small_bag(const fs::path& dir, Bag2Storage storage, Codec codec) {
  Bag2WriterConfig config;
  config.storage = storage;
  config.chunk_compression = codec;
  Bag2Writer w(dir, config);
  for (PointCloud c : test::simulated_scans(3, 100.0)) {
    c.points.resize(200);
    c.intensity.resize(200);
    c.ring.resize(200);
    c.time_s.resize(200);
    c.width = 200;
    c.height = 1;
    w.write(c);
  }
  w.close();
  return dir / (dir.filename().string() + (storage == Bag2Storage::Mcap ? "_0.mcap" : "_0.db3"));
}

// Opens and reads every scan; true when it all read, false on an io error. Anything else fails.
bool read_all(const fs::path& file) {
  try {
    const Bag2Scans scans(file);
    for (std::size_t i = 0; i < scans.size(); ++i) scans.read(i);
    return true;
  } catch (const io::IoError&) {
    return false;
  }
}

TEST(Bag2Mutations, DamagedBagsReadOrThrowIoErrorsNeverCrash) {
  const fs::path dir = test::scratch_dir("bag2_mutations");
  std::mt19937 rng(20261225);
  struct Kind {
    const char* name;
    Bag2Storage storage;
    Codec codec;
    int copies;
  };
  for (const Kind& k :
       {Kind{"plain", Bag2Storage::Mcap, Codec::None, 300}, Kind{"zstd", Bag2Storage::Mcap, Codec::Zstd, 100},
        Kind{"sqlite", Bag2Storage::Sqlite3, Codec::None, 60}}) {
    const fs::path good = small_bag(dir / k.name, k.storage, k.codec);
    ASSERT_TRUE(read_all(good)) << k.name;
    const std::vector<char> bytes = slurp(good);
    int refused = 0;
    for (int copy = 0; copy < k.copies; ++copy) {
      std::vector<char> bad = bytes;
      if (copy % 5 == 4) {
        bad.resize(std::uniform_int_distribution<std::size_t>(0, bad.size() - 1)(rng));
      } else {
        const int flips = 1 + copy % 4;
        for (int f = 0; f < flips; ++f) {
          const std::size_t at = std::uniform_int_distribution<std::size_t>(0, bad.size() - 1)(rng);
          bad[at] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
        }
      }
      const fs::path file = dir / (std::string("bad_") + k.name + good.extension().string());
      std::ofstream(file, std::ios::binary).write(bad.data(), static_cast<std::streamsize>(bad.size()));
      refused += read_all(file) ? 0 : 1;
    }
    EXPECT_GT(refused, 0) << k.name;  // the damage was seen at least sometimes
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace arbor::ros2
