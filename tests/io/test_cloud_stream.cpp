// CloudStreamWriter: a cloud written in parts gives the very files the whole-cloud writers give,
// bad parts are refused without losing what came before, and nothing is left behind.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "arbor/io/cloud_stream.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/lzf.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/ply.hpp"
#include "test_pcd_support.hpp"
#include "test_support.hpp"

namespace arbor::io::pcd_test {
namespace {

using W = CloudStreamWriter;

PointCloud concatenation(const std::vector<PointCloud>& parts) {
  PointCloud all;
  for (const PointCloud& p : parts) {
    all.points.insert(all.points.end(), p.points.begin(), p.points.end());
    all.intensity.insert(all.intensity.end(), p.intensity.begin(), p.intensity.end());
  }
  all.width = static_cast<std::uint32_t>(all.size());
  all.height = 1;
  return all;
}

std::size_t regular_files(const fs::path& dir) {
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  return files;
}

std::vector<PointCloud> parts_of(bool intensity) {
  // Uneven parts, an empty one among them, and more points in all than one compressed chunk holds.
  std::vector<PointCloud> parts;
  const std::size_t sizes[] = {5, 0, 1000, 170000, 1, 130000};
  unsigned seed = 1;
  for (const std::size_t n : sizes) parts.push_back(random_cloud(n, intensity, false, false, seed++));
  return parts;
}

TEST(CloudStream, PartsGiveTheFilesOfTheWholeCloud) {
  const fs::path dir = test::scratch_dir("cloud_stream_same");
  for (const bool intensity : {false, true}) {
    SCOPED_TRACE(intensity ? "with intensity" : "xyz only");
    const std::vector<PointCloud> parts = parts_of(intensity);
    W writer({{dir / "s.pcd", W::Format::PcdCompressed}, {dir / "s.ply", W::Format::PlyBinary}}, intensity);
    for (const PointCloud& p : parts) writer.append(p);
    EXPECT_EQ(writer.size(), 301006u);
    writer.commit();
    const PointCloud whole = concatenation(parts);
    write_pcd(dir / "w.pcd", whole, PcdEncoding::BinaryCompressed);
    write_ply(dir / "w.ply", whole);
    EXPECT_EQ(file_bytes(dir / "s.pcd"), file_bytes(dir / "w.pcd"));
    EXPECT_EQ(file_bytes(dir / "s.ply"), file_bytes(dir / "w.ply"));
    expect_identical(read_pcd(dir / "s.pcd"), whole);
    expect_identical(read_ply(dir / "s.ply"), whole);
  }
  // Only the outputs remain: the staged points are gone.
  EXPECT_EQ(regular_files(dir), 4u);
}

TEST(CloudStream, CompressedBodyIsOneLzfStreamOfTheFieldArrays) {
  // Written a chunk at a time, the body still decodes as one stream into x..., y..., z....
  const fs::path dir = test::scratch_dir("cloud_stream_lzf");
  const PointCloud cloud = random_cloud(600000, false, false, false, 4);
  write_pcd(dir / "c.pcd", cloud, PcdEncoding::BinaryCompressed);
  const Bytes bytes = file_bytes(dir / "c.pcd");
  const std::size_t start = data_offset(bytes);
  std::uint32_t compressed = 0, raw = 0;
  std::memcpy(&compressed, &bytes[start], 4);
  std::memcpy(&raw, &bytes[start + 4], 4);
  ASSERT_EQ(start + 8 + compressed, bytes.size());
  ASSERT_EQ(raw, 600000u * 12u);
  const Bytes arrays = lzf_decompress(&bytes[start + 8], compressed, raw);
  float y_last = 0.0f;
  std::memcpy(&y_last, &arrays[4 * (2 * 600000 - 1)], 4);
  EXPECT_EQ(y_last, cloud.points.back().y());
}

TEST(CloudStream, ABadPartIsRefusedAndTheRestIsKept) {
  const fs::path dir = test::scratch_dir("cloud_stream_bad");
  W writer({{dir / "m.pcd", W::Format::PcdCompressed}}, true);
  const PointCloud good = random_cloud(10, true, false, false, 2);
  writer.append(good);
  PointCloud nan = random_cloud(10, true, false, false, 3);
  nan.points[4].x() = std::numeric_limits<float>::quiet_NaN();
  const std::string what = thrown<FormatError>([&] { writer.append(nan); });
  EXPECT_CONTAINS(what, "m.pcd");
  EXPECT_CONTAINS(what, "point 14");
  EXPECT_CONTAINS(thrown<FormatError>([&] { writer.append(random_cloud(3, false, false, false, 5)); }),
                  "without intensities");
  EXPECT_EQ(writer.size(), 10u);
  writer.commit();
  expect_identical(read_pcd(dir / "m.pcd"), good);
}

TEST(CloudStream, NothingIsWrittenWithoutCommit) {
  const fs::path dir = test::scratch_dir("cloud_stream_abandoned");
  write_ply(dir / "m.ply", random_cloud(7, false, false, false, 6));  // from an earlier run
  const Bytes before = file_bytes(dir / "m.ply");
  {
    W writer({{dir / "m.ply", W::Format::PlyBinary}}, false);
    writer.append(random_cloud(100, false, false, false, 7));
  }  // dropped, as when the run fails before its map is written
  EXPECT_EQ(file_bytes(dir / "m.ply"), before);
  EXPECT_EQ(regular_files(dir), 1u);
}

TEST(CloudStream, AnEmptyCloudIsAValidEmptyFile) {
  const fs::path dir = test::scratch_dir("cloud_stream_empty");
  W writer({{dir / "e.pcd", W::Format::PcdCompressed}, {dir / "e.ply", W::Format::PlyBinary}}, false);
  writer.commit();
  EXPECT_TRUE(read_pcd(dir / "e.pcd").empty());
  EXPECT_TRUE(read_ply(dir / "e.ply").empty());
}

}  // namespace
}  // namespace arbor::io::pcd_test
