// Replays the fuzzers' seed corpus (fuzz/corpus/<reader>/) and every input a fuzzer once broke a
// reader with (tests/data/fuzz_regressions/<reader>/) through the same reader call the fuzzer
// makes: each must be read or rejected with a typed io error, never anything else.
#include <gtest/gtest.h>

#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "../../fuzz/fuzz_readers.hpp"
#include "arbor/io/error.hpp"
#include "test_support.hpp"

namespace arbor::fuzz {
namespace {

namespace fs = std::filesystem;

fs::path repo_root() { return fs::path(__FILE__).parent_path().parent_path().parent_path(); }

// Readers a fuzzer found a bug in: their regression directory must hold the inputs.
const std::vector<std::string> kReadersWithFindings = {};

// "" when `file` (copied under the fuzzer's file name, since a YAML file may name others beside it)
// is read or rejected with an io error; otherwise what went wrong.
std::string replay(const std::string& reader, const fs::path& file, const fs::path& scratch) {
  const fs::path input = scratch / input_file_name(reader);
  fs::copy_file(file, input, fs::copy_options::overwrite_existing);
  return typed_outcome([&] { read_with(reader, input); });
}

TEST(FuzzRegressions, EveryReaderHasSeeds) {
  for (const std::string& reader : file_reader_names()) {
    EXPECT_FALSE(replay_inputs(repo_root(), reader).empty()) << reader << ": no seeds under fuzz/corpus/";
  }
}

TEST(FuzzRegressions, FindingsAreKept) {
  for (const std::string& reader : kReadersWithFindings) {
    const fs::path dir = regression_dir(repo_root(), reader);
    ASSERT_TRUE(fs::is_directory(dir)) << dir;
    EXPECT_NE(fs::directory_iterator(dir), fs::directory_iterator()) << dir << " is empty";
  }
}

TEST(FuzzRegressions, InputsAreReadOrRejectedWithTypedErrors) {
  const fs::path scratch = test::scratch_dir("fuzz_regressions");
  std::size_t replayed = 0;
  for (const std::string& reader : file_reader_names()) {
    for (const fs::path& file : replay_inputs(repo_root(), reader)) {
      EXPECT_EQ(replay(reader, file, scratch), "") << reader << ": " << file;
      ++replayed;
    }
  }
  EXPECT_GT(replayed, file_reader_names().size());
  fs::remove_all(scratch);
}

}  // namespace
}  // namespace arbor::fuzz
