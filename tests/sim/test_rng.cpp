// Counter-based random numbers: pure functions of (seed, ids, counter) with sound statistics.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "arbor/sim/rng.hpp"
#include "test_support.hpp"

namespace arbor::sim {
namespace {

TEST(Rng, KeysDependOnEveryIdAndTheirOrder) {
  std::set<std::uint64_t> keys;
  for (std::uint64_t a = 0; a < 20; ++a) {
    for (std::uint64_t b = 0; b < 20; ++b) keys.insert(hash_key(1, a, b));
  }
  EXPECT_EQ(keys.size(), 400u);
  EXPECT_NE(hash_key(1, 2, 3), hash_key(1, 3, 2));
  EXPECT_NE(hash_key(1, 2), hash_key(1, 2, 0));
  EXPECT_NE(hash_key(1, 2), hash_key(2, 2));
  EXPECT_EQ(hash_key(9, 4, 5), hash_key(9, 4, 5));
}

TEST(Rng, StreamIsAPureFunctionOfKeyAndCounter) {
  CounterRng a(hash_key(3, 1));
  CounterRng b(hash_key(3, 1));
  for (std::uint64_t i = 0; i < 100; ++i) {
    const std::uint64_t v = a.next_u64();
    EXPECT_EQ(v, b.next_u64());
    EXPECT_EQ(v, stream_value(hash_key(3, 1), i));
  }
  CounterRng c(hash_key(3, 2));
  EXPECT_NE(CounterRng(hash_key(3, 1)).next_u64(), c.next_u64());
}

TEST(Rng, DistributionsHaveTheirMoments) {
  CounterRng rng(hash_key(11));
  const int n = 200000;
  double sum_u = 0.0, sum_n = 0.0, sum_n2 = 0.0, sum_round = 0.0;
  std::vector<int> ints(5, 0);
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum_u += u;
    const double g = rng.normal();
    sum_n += g;
    sum_n2 += g * g;
    const int k = rng.uniform_int(-2, 2);
    ASSERT_GE(k, -2);
    ASSERT_LE(k, 2);
    ++ints[static_cast<std::size_t>(k + 2)];
    sum_round += static_cast<double>(rng.stochastic_round(2.3));
    const float f = rng.uniform(1.5f, 2.5f);
    ASSERT_GE(f, 1.5f);
    ASSERT_LE(f, 2.5f);
  }
  EXPECT_NEAR(sum_u / n, 0.5, 0.005);
  EXPECT_NEAR(sum_n / n, 0.0, 0.01);
  EXPECT_NEAR(sum_n2 / n, 1.0, 0.02);
  EXPECT_NEAR(sum_round / n, 2.3, 0.01);
  for (int count : ints) EXPECT_NEAR(count, n / 5, n / 50);
  EXPECT_EQ(rng.uniform_int(4, 4), 4);
}

/// How many draws `statement` makes: calls of a CounterRng method by `.` or `->`. (Scanned by hand:
/// GCC 12 warns inside std::regex at -O1, which `make test-sanitize-quick` builds with -Werror.)
int draws_in(const std::string& statement) {
  static const std::set<std::string> methods{"uniform",   "uniform_int", "normal",
                                             "bernoulli", "next_u64",    "stochastic_round"};
  const auto is_name = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  int n = 0;
  for (std::size_t i = 0; i < statement.size(); ++i) {
    std::size_t j = i;
    if (statement[i] == '.') {
      j = i + 1;
    } else if (statement.compare(i, 2, "->") == 0) {
      j = i + 2;
    } else {
      continue;
    }
    while (j < statement.size() && std::isspace(static_cast<unsigned char>(statement[j]))) ++j;
    std::size_t k = j;
    while (k < statement.size() && is_name(statement[k])) ++k;
    std::size_t paren = k;
    while (paren < statement.size() && std::isspace(static_cast<unsigned char>(statement[paren]))) ++paren;
    if (paren < statement.size() && statement[paren] == '(' && methods.count(statement.substr(j, k - j)) > 0)
      ++n;
  }
  return n;
}

/// The statements of the sources in `dir` (split at ';', '{' and '}') that make two or more draws.
std::vector<std::string> statements_drawing_twice(const std::filesystem::path& dir) {
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".cpp" && ext != ".hpp") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    std::string statement;
    for (char c : text.str()) {
      if (c != ';' && c != '{' && c != '}') {
        statement += c;
        continue;
      }
      if (draws_in(statement) >= 2) found.push_back(entry.path().filename().string() + ": " + statement);
      statement.clear();
    }
  }
  return found;
}

// C++ leaves the order of a call's argument evaluations (and of an operator's operands) to the
// compiler: GCC takes them last-first on x86-64 and first-last on aarch64. Two draws in one
// statement would give another world from the same seed on the robot's ARM computer.
TEST(Rng, NoSimulatorStatementMakesTwoDraws) {
  const auto found = statements_drawing_twice(std::filesystem::path(ARBOR_SOURCE_DIR) / "src/arbor/sim");
  for (const std::string& s : found) ADD_FAILURE() << "two draws in one statement in " << s;
  // The scan itself finds what it is meant to.
  const auto dir = test::scratch_dir("rng_scan");
  std::ofstream(dir / "bad.cpp")
      << "void f(CounterRng& rng) {\n  const V p(rng.uniform(0.0f, 1.0f),\n"
         "            rng.uniform(0.0f, 2.0f));\n  const float z = rng.uniform();\n}\n";
  EXPECT_EQ(statements_drawing_twice(dir).size(), 1u);
}

}  // namespace
}  // namespace arbor::sim
