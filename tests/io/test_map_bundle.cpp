// Map bundles: a written bundle reads back equal; a newer format version, a foreign manifest and a
// damaged or inconsistent file are refused with an error naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "arbor/io/error.hpp"
#include "arbor/io/map_bundle.hpp"
#include "arbor/io/pcd.hpp"
#include "test_support.hpp"

namespace arbor::io {
namespace {

namespace fs = std::filesystem;

MapBundle sample_bundle() {
  MapBundle b;
  b.written_by = "arbor test";
  b.sessions = 2;
  b.scan_context.rings = 4;
  b.scan_context.sectors = 6;
  b.frontend_yaml = "kind: dense\n";
  for (int k = 0; k < 3; ++k) {
    BundleKeyframe f;
    f.session = k < 2 ? 1 : 2;
    f.stamp_s = 0.1 * k + 1e-7;
    f.T_map_lidar.translation() = Eigen::Vector3d(1.5 * k, -0.25 * k, 0.01);
    f.T_map_lidar.linear() =
        Eigen::AngleAxisd(0.3 * k + 0.1, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix();
    for (int i = 0; i < 5 + k; ++i) f.cloud.points.emplace_back(0.5f * i, 1.0f - i, 0.125f * k);
    f.cloud.width = static_cast<std::uint32_t>(f.cloud.points.size());
    f.cloud.height = 1;
    f.context.descriptor = Eigen::MatrixXf::Random(4, 6).cwiseAbs();
    f.context.ring_key = f.context.descriptor.rowwise().mean();
    f.context.sector_key = f.context.descriptor.colwise().mean().transpose();
    b.graph.add_node(static_cast<std::size_t>(k), f.T_map_lidar, k == 0);
    if (k > 0)
      b.graph.add_edge(static_cast<std::size_t>(k - 1), static_cast<std::size_t>(k),
                       b.keyframes.back().T_map_lidar.inverse() * f.T_map_lidar,
                       backend::Matrix6d::Identity(), backend::EdgeKind::Odometry);
    b.keyframes.push_back(f);
  }
  return b;
}

void write_sample(const fs::path& dir, const MapBundle& b) {
  write_map_bundle(dir, b, [](const fs::path& map_pcd) {
    PointCloud map;
    map.points = {{0, 0, 0}, {1, 1, 1}};
    map.width = 2;
    map.height = 1;
    write_pcd(map_pcd, map);
  });
}

TEST(MapBundle, ReadsBackWhatWasWritten) {
  const fs::path dir = test::scratch_dir("map_bundle_round_trip");
  const MapBundle b = sample_bundle();
  write_sample(dir, b);
  ASSERT_TRUE(is_map_bundle(dir));
  const MapBundle r = read_map_bundle(dir);
  EXPECT_EQ(r.version, kMapBundleVersion);
  EXPECT_EQ(r.written_by, "arbor test");
  EXPECT_EQ(r.sessions, 2);
  EXPECT_EQ(r.scan_context.rings, 4);
  EXPECT_EQ(r.scan_context.sectors, 6);
  EXPECT_EQ(r.frontend_yaml, b.frontend_yaml);
  ASSERT_EQ(r.keyframes.size(), b.keyframes.size());
  for (std::size_t k = 0; k < b.keyframes.size(); ++k) {
    EXPECT_EQ(r.keyframes[k].session, b.keyframes[k].session);
    EXPECT_EQ(r.keyframes[k].stamp_s, b.keyframes[k].stamp_s);
    EXPECT_TRUE(r.keyframes[k].T_map_lidar.isApprox(b.keyframes[k].T_map_lidar, 1e-12));
    ASSERT_EQ(r.keyframes[k].cloud.points.size(), b.keyframes[k].cloud.points.size());
    for (std::size_t i = 0; i < b.keyframes[k].cloud.points.size(); ++i)
      EXPECT_EQ(r.keyframes[k].cloud.points[i], b.keyframes[k].cloud.points[i]);
    EXPECT_EQ(r.keyframes[k].context.descriptor, b.keyframes[k].context.descriptor);
    EXPECT_EQ(r.keyframes[k].context.ring_key, b.keyframes[k].context.ring_key);
    EXPECT_EQ(r.keyframes[k].context.sector_key, b.keyframes[k].context.sector_key);
  }
  EXPECT_EQ(r.graph.nodes().size(), 3u);
  EXPECT_EQ(r.graph.edges().size(), 2u);
  const MapManifest m = read_map_manifest(dir);
  EXPECT_EQ(m.keyframes, 3u);
  EXPECT_EQ(m.map_points, 2u);
  EXPECT_NEAR(m.extent_m[0], 3.0, 1e-9);
  // The path counts within a session only (keyframes 0 -> 1).
  EXPECT_NEAR(m.path_m, std::hypot(1.5, 0.25), 1e-9);
  fs::remove_all(dir);
}

TEST(MapBundle, ASmallerBundleWrittenOverALargerOneLeavesNoStrayKeyframes) {
  const fs::path dir = test::scratch_dir("map_bundle_over");
  write_sample(dir, sample_bundle());
  MapBundle fewer = sample_bundle();
  fewer.keyframes.pop_back();
  backend::PoseGraph g;
  g.add_node(0, fewer.keyframes[0].T_map_lidar, true);
  g.add_node(1, fewer.keyframes[1].T_map_lidar);
  fewer.graph = g;
  write_sample(dir, fewer);
  EXPECT_FALSE(fs::exists(dir / "keyframes" / "000002.pcd"));
  EXPECT_EQ(read_map_bundle(dir).keyframes.size(), 2u);
  fs::remove_all(dir);
}

std::string error_of(const fs::path& dir) {
  try {
    read_map_bundle(dir);
  } catch (const IoError& e) {
    return e.what();
  }
  return "";
}

TEST(MapBundle, RefusesANewerVersionAForeignManifestAndAMissingOne) {
  const fs::path dir = test::scratch_dir("map_bundle_versions");
  write_sample(dir, sample_bundle());
  std::ofstream(dir / "manifest.json")
      << R"({"format": "arbor-map", "version": 7, "written_by": "arbor 3.0"})";
  std::string e = error_of(dir);
  EXPECT_NE(e.find("manifest.json"), std::string::npos) << e;
  EXPECT_NE(e.find("format version 7"), std::string::npos) << e;
  EXPECT_NE(e.find("use a newer arbor"), std::string::npos) << e;
  std::ofstream(dir / "manifest.json") << R"({"format": "something-else", "version": 1})";
  EXPECT_NE(error_of(dir).find("not an arbor map bundle"), std::string::npos);
  std::ofstream(dir / "manifest.json") << "{ not json";
  EXPECT_NE(error_of(dir).find("not valid JSON"), std::string::npos);
  fs::remove(dir / "manifest.json");
  EXPECT_FALSE(is_map_bundle(dir));
  EXPECT_NE(error_of(dir).find("no manifest.json"), std::string::npos);
  fs::remove_all(dir);
}

TEST(MapBundle, RefusesDamagedOrInconsistentFilesNamingThem) {
  const fs::path dir = test::scratch_dir("map_bundle_damaged");
  const auto fresh = [&] { write_sample(dir, sample_bundle()); };
  fresh();
  fs::resize_file(dir / "scan_context.bin", fs::file_size(dir / "scan_context.bin") - 3);
  EXPECT_NE(error_of(dir).find("scan_context.bin"), std::string::npos);
  fresh();
  fs::remove(dir / "keyframes" / "000001.pcd");
  EXPECT_NE(error_of(dir).find("000001.pcd"), std::string::npos);
  fresh();
  {  // a keyframe line dropped: the count no longer matches the manifest
    std::ifstream in(dir / "keyframes.txt");
    std::string text, line;
    for (int i = 0; std::getline(in, line); ++i)
      if (i != 2) text += line + "\n";
    in.close();
    std::ofstream(dir / "keyframes.txt") << text;
  }
  EXPECT_NE(error_of(dir).find("keyframes.txt"), std::string::npos);
  fresh();
  std::ofstream(dir / "keyframes.txt", std::ios::app) << "3 9 0.5 1 0 0 0 0 1 0 0 0 0 1 0\n";
  EXPECT_NE(error_of(dir).find("session 9"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace arbor::io
