#include "arbor/io/g2o.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include "arbor/backend/pose_graph.hpp"
#include "arbor/core/se3.hpp"
#include "arbor/io/error.hpp"
#include "test_support.hpp"

namespace arbor::io {
namespace {

using backend::EdgeKind;
using backend::Matrix6d;
using backend::PoseGraph;

const std::string kVertex0 = "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n";
const std::string kVertex1 = "VERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n";
const std::string kIdentityInformation = " 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1";
const std::string kEdge01 = "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1" + kIdentityInformation + "\n";

// The message of the FormatError that reading `text` throws (the test fails when none is thrown).
std::string format_error_of(const std::string& name, const std::string& text) {
  const auto file = test::scratch_dir("g2o_bad") / name;
  test::write_text(file, text);
  try {
    read_g2o(file);
  } catch (const FormatError& e) {
    EXPECT_CONTAINS(e.what(), file.string());
    return e.what();
  }
  ADD_FAILURE() << name << ": no FormatError";
  return "";
}

Eigen::Isometry3d random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, 6, 1> xi;
  for (int i = 0; i < 6; ++i) xi(i) = u(rng) * (i < 3 ? 50.0 : 3.0);
  return se3_exp(xi);
}

Matrix6d random_information(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Matrix6d A;
  for (int i = 0; i < 36; ++i) A(i / 6, i % 6) = u(rng);
  return A.transpose() * A * 1e3 + Matrix6d::Identity();
}

TEST(G2o, ReadsParkingGarage) {
  const PoseGraph graph = read_g2o(test::data_dir() / "posegraph" / "parking-garage.g2o");
  EXPECT_EQ(graph.size(), 1661U);
  EXPECT_EQ(graph.edges().size(), 6275U);
  std::size_t loops = 0;
  for (const backend::PoseEdge& edge : graph.edges()) loops += edge.kind == EdgeKind::Loop ? 1 : 0;
  std::printf("parking-garage: %zu nodes, %zu edges, %zu loop edges\n", graph.size(), graph.edges().size(),
              loops);
  EXPECT_GT(loops, 0U);
  EXPECT_LT(loops, graph.edges().size());
  // Second line of the file: VERTEX_SE3:QUAT 1 4.15448 -0.0665288 0.000389663 -0.0107791 0.00867285 ...
  const Eigen::Isometry3d& T = graph.node(1).pose;
  EXPECT_DOUBLE_EQ(T.translation().x(), 4.15448);
  EXPECT_DOUBLE_EQ(T.translation().y(), -0.0665288);
  const Eigen::Quaterniond q(T.rotation());
  EXPECT_NEAR(std::abs(q.x()), 0.0107791, 1e-6);
  EXPECT_FALSE(graph.node(0).fixed);
}

TEST(G2o, RoundTripIsExact) {
  std::mt19937 rng(7);
  PoseGraph graph;
  const std::size_t ids[] = {3, 4, 5, 17, 18, 1000000000000ULL, 2};
  for (const std::size_t id : ids) graph.add_node(id, random_pose(rng), id == 17);
  graph.set_fixed(2, true);
  const std::size_t pairs[][2] = {{3, 4}, {4, 5}, {17, 18}, {5, 17}, {18, 1000000000000ULL}, {2, 3}, {4, 2}};
  for (const auto& p : pairs) {
    const EdgeKind kind = p[1] == p[0] + 1 ? EdgeKind::Odometry : EdgeKind::Loop;
    graph.add_edge(p[0], p[1], random_pose(rng), random_information(rng), kind);
  }
  const auto dir = test::scratch_dir("g2o_round_trip");
  const auto file = dir / "graph.g2o";
  test::write_text(file, "old content that must be replaced\n");
  write_g2o(file, graph);
  const PoseGraph back = read_g2o(file);

  ASSERT_EQ(back.size(), graph.size());
  for (std::size_t i = 0; i < graph.size(); ++i) {
    const backend::PoseNode& a = graph.nodes()[i];
    const backend::PoseNode& b = back.nodes()[i];
    EXPECT_EQ(b.id, a.id);
    EXPECT_EQ(b.fixed, a.fixed) << "node " << a.id;
    EXPECT_LT((b.pose.matrix() - a.pose.matrix()).cwiseAbs().maxCoeff(), 1e-12) << "node " << a.id;
  }
  ASSERT_EQ(back.edges().size(), graph.edges().size());
  for (std::size_t i = 0; i < graph.edges().size(); ++i) {
    const backend::PoseEdge& a = graph.edges()[i];
    const backend::PoseEdge& b = back.edges()[i];
    EXPECT_EQ(b.from, a.from);
    EXPECT_EQ(b.to, a.to);
    EXPECT_EQ(b.kind, a.kind) << "edge " << i;
    EXPECT_LT((b.T_from_to.matrix() - a.T_from_to.matrix()).cwiseAbs().maxCoeff(), 1e-12) << "edge " << i;
    EXPECT_EQ(b.information, a.information) << "edge " << i;  // shortest round-trip decimals are exact
  }
  std::size_t entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    entries += entry.is_regular_file() ? 1 : 0;
  EXPECT_EQ(entries, 1U);  // no temporary file left behind
}

TEST(G2o, AcceptsCommentsBlankLinesAndAnyOrder) {
  const auto file = test::scratch_dir("g2o_order") / "graph.g2o";
  test::write_text(file, "# a comment\n\n" + kEdge01 + "FIX 1\r\n" + kVertex1 + "   \n" + kVertex0);
  const PoseGraph graph = read_g2o(file);
  EXPECT_EQ(graph.size(), 2U);
  ASSERT_EQ(graph.edges().size(), 1U);
  EXPECT_EQ(graph.edges()[0].kind, EdgeKind::Odometry);
  EXPECT_TRUE(graph.node(1).fixed);
  EXPECT_FALSE(graph.node(0).fixed);
  // A quaternion that is not unit length is normalised.
  test::write_text(file, "VERTEX_SE3:QUAT 5 1 2 3 0 0 2 2\n");
  const Eigen::Quaterniond q(read_g2o(file).node(5).pose.rotation());
  EXPECT_NEAR(q.z(), std::sqrt(0.5), 1e-15);
}

TEST(G2o, MalformedInputsThrowWithFileAndLine) {
  const std::string truncated = format_error_of(
      "truncated.g2o", kVertex0 + kVertex1 + "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 1 0 0 0 0 0 1 0 0\n");
  EXPECT_CONTAINS(truncated, "line 3");
  EXPECT_CONTAINS(truncated, "expects 30 fields");
  EXPECT_CONTAINS(format_error_of("short_vertex.g2o", "VERTEX_SE3:QUAT 0 0 0 0 0 0 0\n"), "line 1");

  const std::string nan = format_error_of("nan.g2o", kVertex0 + "VERTEX_SE3:QUAT 1 nan 0 0 0 0 0 1\n");
  EXPECT_CONTAINS(nan, "line 2");
  EXPECT_CONTAINS(nan, "finite number");
  EXPECT_CONTAINS(
      format_error_of("inf_info.g2o", kVertex0 + kVertex1 + "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 inf" +
                                          kIdentityInformation.substr(2) + "\n"),
      "line 3");

  const std::string tag = format_error_of("tag.g2o", kVertex0 + "# fine\nVERTEX_SE2 1 0 0 0\n");
  EXPECT_CONTAINS(tag, "line 3");
  EXPECT_CONTAINS(tag, "unknown tag 'VERTEX_SE2'");

  const std::string zero_q = format_error_of("zero_q.g2o", kVertex0 + "VERTEX_SE3:QUAT 1 1 2 3 0 0 0 0\n");
  EXPECT_CONTAINS(zero_q, "line 2");
  EXPECT_CONTAINS(zero_q, "zero norm");

  EXPECT_CONTAINS(format_error_of("duplicate.g2o", kVertex0 + kVertex0),
                  "line 2: vertex: node 0 already exists");
  EXPECT_CONTAINS(format_error_of("missing_vertex.g2o", kVertex0 + kEdge01), "line 2");
  EXPECT_CONTAINS(format_error_of("missing_vertex2.g2o", kVertex0 + kEdge01), "unknown node 1");
  EXPECT_CONTAINS(format_error_of("bad_id.g2o", "VERTEX_SE3:QUAT 1.5 0 0 0 0 0 0 1\n"), "integer id");
  EXPECT_CONTAINS(format_error_of("neg_id.g2o", "VERTEX_SE3:QUAT -1 0 0 0 0 0 0 1\n"), "non-negative");
  EXPECT_CONTAINS(format_error_of("fix.g2o", kVertex0 + "FIX 9\n"), "line 2: FIX: unknown node 9");
  EXPECT_CONTAINS(format_error_of("fix_empty.g2o", kVertex0 + "FIX\n"), "line 2");
  const std::string indefinite =
      "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 -1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\n";
  EXPECT_CONTAINS(format_error_of("indefinite.g2o", kVertex0 + kVertex1 + indefinite),
                  "positive semi-definite");
  EXPECT_CONTAINS(format_error_of("empty.g2o", "# nothing\n"), "no vertices");

  const auto missing = test::scratch_dir("g2o_missing") / "absent.g2o";
  try {
    read_g2o(missing);
    ADD_FAILURE() << "no FileError";
  } catch (const FileError& e) {
    EXPECT_CONTAINS(e.what(), missing.string());
  }
}

TEST(G2o, WriteFailureLeavesNoFile) {
  PoseGraph graph;
  graph.add_node(0, Eigen::Isometry3d::Identity());
  const auto dir = test::scratch_dir("g2o_write_fail");
  EXPECT_THROW(write_g2o(dir / "no_such_dir" / "graph.g2o", graph), FileError);
  // The target is a non-empty directory: the rename fails, and neither it nor a temporary file changes.
  const auto target = dir / "occupied";
  test::write_text(target / "keep.txt", "keep");
  try {
    write_g2o(target, graph);
    ADD_FAILURE() << "no FileError";
  } catch (const FileError& e) {
    EXPECT_CONTAINS(e.what(), target.string());
  }
  EXPECT_TRUE(std::filesystem::exists(target / "keep.txt"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1U);
}

}  // namespace
}  // namespace arbor::io
