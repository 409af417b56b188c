// The tests' scratch directories (tests/support/test_support.hpp) are removed when the process that
// made them exits, failed tests or not, and kept with ARBOR_KEEP_TEST_DIRS=1.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

// A child process makes a scratch directory with a file in it, then exits as a failed test run does
// (exit status 1, through exit(), so static objects are destroyed); the directory it made, which it
// writes into a pipe.
fs::path made_by_a_child(bool keep) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    if (keep) setenv("ARBOR_KEEP_TEST_DIRS", "1", 1);
    const fs::path dir = test::scratch_dir("scratch_child");
    std::ofstream(dir / "left.txt") << "x";
    const std::string text = dir.string();
    const ssize_t written = write(fds[1], text.data(), text.size());
    close(fds[1]);
    std::exit(written == static_cast<ssize_t>(text.size()) ? 1 : 3);
  }
  close(fds[1]);
  std::string dir;
  char buf[256];
  for (ssize_t n; (n = read(fds[0], buf, sizeof(buf))) > 0;) dir.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
  return dir;
}

TEST(ScratchDirs, AreRemovedWhenTheProcessExitsEvenAfterAFailure) {
  const fs::path dir = made_by_a_child(false);
  ASSERT_FALSE(dir.empty());
  EXPECT_FALSE(fs::exists(dir)) << dir;
}

TEST(ScratchDirs, AreKeptWithArborKeepTestDirs) {
  const fs::path dir = made_by_a_child(true);
  ASSERT_FALSE(dir.empty());
  EXPECT_TRUE(fs::exists(dir / "left.txt")) << dir;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace arbor
