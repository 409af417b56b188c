// Multi-session mapping: `arbor run SESSION2 --map MAP --extend` adds a second drive over the same
// vineyard alley to the first one's bundle (localised in it as it is mapped, tied to it, the joint
// graph optimised); a third session then localises in the two-session map. A drive through another
// scene does not overlap the map: refused in one line, the bundle left as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "arbor/io/map_bundle.hpp"
#include "json_support.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

std::string arbor_cmd(const std::string& args) { return test::arbor_binary() + " " + args; }

std::string file_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CliExtend, ASecondSessionJoinsTheMapAndAThirdLocalisesInBoth) {
  const fs::path dir = test::scratch_dir("cli_extend");
  const auto ok = [](const test::CommandResult& r) { ASSERT_EQ(r.exit_code, 0) << r.out << r.err; };
  const std::string sim = "simulate --scene vineyard --route short --no-world ";
  ok(test::run_command(arbor_cmd(sim + "--every 2 --out " + (dir / "s1").string())));
  ok(test::run_command(arbor_cmd("run " + (dir / "s1").string() + " --mode sc-ndt-icp --save-map " +
                                 (dir / "map").string() + " --out " + (dir / "r1").string())));
  ok(test::run_command(arbor_cmd(sim + "--session 2 --every 2 --out " + (dir / "s2").string())));
  const std::string before = file_text(dir / "map" / "manifest.json");
  const auto ext = test::run_command(arbor_cmd("run " + (dir / "s2").string() + " --mode sc-ndt-icp --map " +
                                               (dir / "map").string() + " --extend --save-map " +
                                               (dir / "map2").string() + " --out " + (dir / "r2").string()));
  ok(ext);
  std::cout << ext.out;
  EXPECT_EQ(file_text(dir / "map" / "manifest.json"), before)
      << "--save-map elsewhere leaves --map as it was";
  const io::MapBundle one = io::read_map_bundle(dir / "map");
  const io::MapBundle two = io::read_map_bundle(dir / "map2");
  EXPECT_EQ(two.sessions, 2);
  ASSERT_GT(two.keyframes.size(), one.keyframes.size());
  std::size_t second = 0;
  for (const io::BundleKeyframe& k : two.keyframes) second += k.session == 2;
  EXPECT_EQ(second, two.keyframes.size() - one.keyframes.size());
  const auto summary = test::read_json(dir / "r2" / "summary.json");
  EXPECT_GE(summary["extended_map"]["links"].get<int>(), 20);
  // The map's first session barely moves: its first keyframe is held, the rest follow the links.
  EXPECT_TRUE(two.keyframes[0].T_map_lidar.isApprox(one.keyframes[0].T_map_lidar, 1e-9));
  const auto info = test::run_command(arbor_cmd("info " + (dir / "map2").string()));
  EXPECT_NE(info.out.find("2 session(s)"), std::string::npos) << info.out;

  ok(test::run_command(
      arbor_cmd(sim + "--session 3 --every 2 --duration 40 --out " + (dir / "s3").string())));
  ok(test::run_command(arbor_cmd("localize --map " + (dir / "map2").string() + " " + (dir / "s3").string() +
                                 " --out " + (dir / "l3").string())));
  const auto loc = test::read_json(dir / "l3" / "summary.json");
  EXPECT_GE(loc["fraction_tracked"].get<double>(), 0.9);

  // An orchard drive shares nothing with the vineyard's map.
  ok(test::run_command(
      arbor_cmd("simulate --scene orchard --route short --duration 20 --every 2 --no-world --out " +
                (dir / "o").string())));
  const std::string manifest = file_text(dir / "map2" / "manifest.json");
  const auto bad =
      test::run_command(arbor_cmd("run " + (dir / "o").string() + " --map " + (dir / "map2").string() +
                                  " --extend --out " + (dir / "ro").string()));
  EXPECT_EQ(bad.exit_code, 2) << bad.out << bad.err;
  EXPECT_EQ(test::count_lines(bad.err), 1u) << bad.err;
  EXPECT_NE(bad.err.find("does not overlap the map"), std::string::npos) << bad.err;
  EXPECT_EQ(file_text(dir / "map2" / "manifest.json"), manifest);
  EXPECT_EQ(io::read_map_bundle(dir / "map2").keyframes.size(), two.keyframes.size());
  const auto no_extend =
      test::run_command(arbor_cmd("run " + (dir / "o").string() + " --map " + (dir / "map2").string() +
                                  " --out " + (dir / "ro2").string()));
  EXPECT_EQ(no_extend.exit_code, 2);
  EXPECT_NE(no_extend.err.find("needs --extend"), std::string::npos) << no_extend.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace arbor
