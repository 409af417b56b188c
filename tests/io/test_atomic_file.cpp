// Output files appear whole or not at all.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "arbor/io/atomic_file.hpp"
#include "arbor/io/error.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

}  // namespace

TEST(AtomicFile, ReplacesOnlyOnCommitAndLeavesNoTemporary) {
  const fs::path dir = arbor::test::scratch_dir("atomic_file");
  const fs::path file = dir / "out.txt";
  arbor::io::write_file_atomically(file, "first\n");
  EXPECT_EQ(slurp(file), "first\n");
  {
    arbor::io::AtomicFile half(file);
    half.stream() << "second, never committed";
    // An exception here (a crash in the writer) unwinds without commit().
  }
  EXPECT_EQ(slurp(file), "first\n");  // the old file is untouched
  EXPECT_EQ(entries(dir), 1u);        // and the temporary is gone
  arbor::io::write_file_atomically(file, "third\n");
  EXPECT_EQ(slurp(file), "third\n");
  EXPECT_EQ(entries(dir), 1u);
}

TEST(AtomicFile, AMissingDirectoryIsAFileErrorNamingTheFile) {
  const fs::path file = arbor::test::scratch_dir("atomic_file_missing") / "no" / "such" / "out.txt";
  try {
    arbor::io::write_file_atomically(file, "x");
    FAIL() << "no error";
  } catch (const arbor::io::FileError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}
