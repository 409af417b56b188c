#pragma once
// Helpers shared by every test suite: where the shared data is, scratch directories, running the CLI.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace arbor::test {

/// Root of ../shared/data (or $ARBOR_DATA_DIR when set).
inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("ARBOR_DATA_DIR")) return env;
  return ARBOR_DATA_DIR;
}

/// The scratch directories this process made, removed when it exits, whether its tests passed or
/// failed (a test that fails an ASSERT never reaches its own clean-up), unless ARBOR_KEEP_TEST_DIRS=1
/// (to look at what a failing test left). A crash skips it: the next run of the same test, which
/// gets the same name only with the same process id, starts from an empty directory anyway.
class ScratchDirs {
 public:
  static ScratchDirs& instance() {
    static ScratchDirs dirs;
    return dirs;
  }
  static bool keep() {
    const char* env = std::getenv("ARBOR_KEEP_TEST_DIRS");
    return env != nullptr && std::string(env) == "1";
  }
  void add(const std::filesystem::path& dir) { dirs_.push_back(dir); }
  ScratchDirs(const ScratchDirs&) = delete;
  ScratchDirs& operator=(const ScratchDirs&) = delete;
  ~ScratchDirs() {
    if (keep()) return;
    for (const std::filesystem::path& dir : dirs_) {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  }

 private:
  ScratchDirs() = default;
  std::vector<std::filesystem::path> dirs_;
};

/// A fresh, empty directory under the system temp dir, unique per test name and process; removed at
/// the process's exit (ScratchDirs).
inline std::filesystem::path scratch_dir(const std::string& name) {
  // The process id keeps tests that ctest runs in parallel (one process each) out of each other's way.
  auto dir = std::filesystem::temp_directory_path() / ("arbor_test_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  ScratchDirs::instance().add(dir);
  return dir;
}

/// Number of '\n' in `s`.
inline std::size_t count_lines(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

/// The strings, each followed by a space (for messages listing keys).
inline std::string join(const std::vector<std::string>& keys) {
  std::string s;
  for (const std::string& k : keys) s += k + " ";
  return s;
}

/// Path of the built `arbor` executable.
#ifdef ARBOR_BINARY
inline std::string arbor_binary() { return ARBOR_BINARY; }
#endif

}  // namespace arbor::test

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace arbor::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;  ///< standard output
  std::string err;  ///< standard error
};

/// Runs a shell command, capturing stdout and stderr separately (stderr via a temp file).
inline CommandResult run_command(const std::string& command) {
  // The process id too: the same stack address in two test processes would share one file.
  const auto err_file =
      std::filesystem::temp_directory_path() / ("arbor_test_stderr_" + std::to_string(getpid()) + "_" +
                                                std::to_string(reinterpret_cast<std::uintptr_t>(&command)));
  CommandResult r;
  FILE* pipe = popen((command + " 2>" + err_file.string()).c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  std::filesystem::remove(err_file);
  return r;
}

/// Writes `text` to `file` (creating directories), for hand-made test inputs.
inline void write_text(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
}

/// `content` written to dir / name (write_text); its path.
inline std::filesystem::path write_file(const std::filesystem::path& dir, const std::string& name,
                                        const std::string& content) {
  write_text(dir / name, content);
  return dir / name;
}

}  // namespace arbor::test

#include <functional>
#include <stdexcept>

namespace arbor::test {

/// The message of the std::invalid_argument that `fn` throws, or "<no invalid_argument>".
inline std::string invalid_argument_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no invalid_argument>";
}

}  // namespace arbor::test

/// Expects `text` (a std::string) to contain `fragment`, printing the text when it does not.
#define EXPECT_CONTAINS(text, fragment) \
  EXPECT_NE(std::string(text).find(fragment), std::string::npos) << (text)
