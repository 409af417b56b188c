#pragma once
// The CLI's bad-input contract, checked the same way everywhere: exit status 2, one line on stderr
// naming what was wrong, and nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace arbor::test {

inline void expect_bad_input(const std::string& command, const std::string& expected,
                             const std::filesystem::path& not_written) {
  const CommandResult r = run_command(command);
  EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.err;
  EXPECT_NE(r.err.find(expected), std::string::npos) << command << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(not_written)) << command;
}

}  // namespace arbor::test
