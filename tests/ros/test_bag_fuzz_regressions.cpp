// Replays the bag fuzzer's seed corpus (fuzz/corpus/bag/) and the bags it once broke the reader
// with (tests/data/fuzz_regressions/bag/) through BagScans + read(i) of every scan: each must be read
// or rejected with a typed io error, never anything else.
#include <gtest/gtest.h>

#include <exception>
#include <filesystem>
#include <string>

#include "../../fuzz/fuzz_bag_reader.hpp"
#include "../../fuzz/fuzz_readers.hpp"
#include "arbor/io/error.hpp"
#include "test_support.hpp"

namespace arbor::fuzz {
namespace {

namespace fs = std::filesystem;

fs::path repo_root() { return fs::path(__FILE__).parent_path().parent_path().parent_path(); }

// True when the bag fuzzer found bugs: then their inputs must be kept.
constexpr bool kBagHasFindings = true;

std::string replay(const fs::path& file) {
  return typed_outcome([&] { read_bag(file); });
}

TEST(BagFuzzRegressions, SeedsAndFindingsAreKept) {
  EXPECT_GE(replay_inputs(repo_root(), "bag").size(), 3U) << "fuzz/corpus/bag/ lost its seeds";
  if (kBagHasFindings) {
    const fs::path dir = regression_dir(repo_root(), "bag");
    ASSERT_TRUE(fs::is_directory(dir)) << dir;
    EXPECT_NE(fs::directory_iterator(dir), fs::directory_iterator()) << dir << " is empty";
  }
}

TEST(BagFuzzRegressions, BagsAreReadOrRejectedWithTypedErrors) {
  for (const fs::path& file : replay_inputs(repo_root(), "bag")) {
    EXPECT_EQ(replay(file), "") << file;
  }
}

// Every kept finding is a corrupt bag (a length, position or array size that rosbag or roscpp
// trusted): it must now be
// refused up front as a FormatError naming the file.
TEST(BagFuzzRegressions, FindingsAreFormatErrorsNamingTheFile) {
  const fs::path dir = regression_dir(repo_root(), "bag");
  for (const auto& entry : fs::directory_iterator(dir)) {
    try {
      read_bag(entry.path());
      ADD_FAILURE() << entry.path() << " was read";
    } catch (const io::FormatError& e) {
      EXPECT_EQ(e.file(), entry.path());
      EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace arbor::fuzz
