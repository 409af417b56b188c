#include "arbor/backend/pose_graph_optimizer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "arbor/backend/pose_graph.hpp"
#include "arbor/io/g2o.hpp"
#include "test_support.hpp"

namespace arbor::backend {
namespace {

Eigen::Isometry3d make_pose(double x, double y, double z, double yaw, double pitch = 0.0, double roll = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

Matrix6d diagonal_information(double translation, double rotation) {
  Matrix6d information = Matrix6d::Zero();
  information.diagonal() << translation, translation, translation, rotation, rotation, rotation;
  return information;
}

// 100 poses around a rounded square: four identical sides of 20 straight 1 m steps and 5 steps turning
// 18 degrees each, so after 100 steps the path is exactly back at the start. z follows a gentle wave
// to make the problem 3D.
std::vector<Eigen::Isometry3d> square_ground_truth() {
  constexpr int kSteps = 100;
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kSteps; ++i) {
    T.translation().z() = 0.5 * std::sin(2.0 * M_PI * i / kSteps);
    poses.push_back(T);
    const bool turning = i % 25 >= 20;
    T = T * make_pose(1.0, 0.0, 0.0, turning ? M_PI / 10.0 : 0.0);
  }
  return poses;
}

const Matrix6d kOdometryInformation = diagonal_information(10000.0, 1000.0);  // 0.1 m, 0.03 rad
const Matrix6d kLoopInformation = diagonal_information(1e4, 1e4);             // 0.01 m, 0.01 rad
// With a pure-yaw bias on a trajectory that only turns in yaw, the bias commutes with the motion: at
// the ground truth every odometry edge carries the same rotation residual and the pulls on each node
// cancel, so the optimum stays within millimetres of the truth (measured: 6.8 mm max over 100 poses,
// against 6.5 m of drift). 2 cm leaves a 3x margin and is still 0.3 % of the drift.
constexpr double kCleanMaxErrorBound = 0.02;

// Odometry from the ground truth with a constant rotation bias on every step (a miscalibrated gyro),
// initial poses by dead reckoning, and the one true loop from the last pose back to the first.
PoseGraph drifted_square_graph(const std::vector<Eigen::Isometry3d>& truth,
                               const Eigen::Isometry3d& bias = make_pose(0.0, 0.0, 0.0, 0.004)) {
  PoseGraph graph;
  Eigen::Isometry3d dead_reckoning = truth[0];
  graph.add_node(0, dead_reckoning);
  for (std::size_t i = 0; i + 1 < truth.size(); ++i) {
    const Eigen::Isometry3d measured = truth[i].inverse() * truth[i + 1] * bias;
    dead_reckoning = dead_reckoning * measured;
    graph.add_node(i + 1, dead_reckoning);
    graph.add_edge(i, i + 1, measured, kOdometryInformation, EdgeKind::Odometry);
  }
  const std::size_t last = truth.size() - 1;
  graph.add_edge(last, 0, truth[last].inverse() * truth[0], kLoopInformation, EdgeKind::Loop);
  return graph;
}

struct PositionError {
  double max_m = 0.0;
  double rmse_m = 0.0;
};

// The first node stays at its ground truth pose (it is fixed), so no alignment is needed.
PositionError position_error(const PoseGraph& graph, const std::vector<Eigen::Isometry3d>& truth) {
  PositionError error;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double e = (graph.node(i).pose.translation() - truth[i].translation()).norm();
    error.max_m = std::max(error.max_m, e);
    sum_sq += e * e;
  }
  error.rmse_m = std::sqrt(sum_sq / static_cast<double>(truth.size()));
  return error;
}

TEST(PoseGraphOptimizer, ParkingGarageConverges) {
  PoseGraph graph = io::read_g2o(test::data_dir() / "posegraph" / "parking-garage.g2o");
  ASSERT_EQ(graph.size(), 1661U);
  ASSERT_EQ(graph.edges().size(), 6275U);
  const OptimizationSummary summary = optimize(graph);
  std::printf("parking-garage: initial cost %.6g, final cost %.6g, ratio %.3g, %d iterations, %.3f s\n  %s\n",
              summary.initial_cost, summary.final_cost, summary.initial_cost / summary.final_cost,
              summary.iterations, summary.time_s, summary.message.c_str());
  EXPECT_TRUE(summary.converged);
  EXPECT_GT(summary.initial_cost, 0.0);
  EXPECT_LT(summary.final_cost * 100.0, summary.initial_cost);
  EXPECT_NEAR(pose_graph_cost(graph), summary.final_cost, 1e-6 * summary.final_cost);
}

TEST(PoseGraphOptimizer, LoopClosureRemovesDrift) {
  const std::vector<Eigen::Isometry3d> truth = square_ground_truth();
  PoseGraph graph = drifted_square_graph(truth);
  const PositionError drifted = position_error(graph, truth);
  const OptimizationSummary summary = optimize(graph);
  const PositionError corrected = position_error(graph, truth);
  std::printf(
      "square loop: drifted max %.4f m rmse %.4f m; optimised max %.4f m rmse %.4f m (%d it, %.3f s)\n",
      drifted.max_m, drifted.rmse_m, corrected.max_m, corrected.rmse_m, summary.iterations, summary.time_s);
  EXPECT_TRUE(summary.converged) << summary.message;
  EXPECT_GT(drifted.max_m, 5.0);  // the bias must really have built up drift for the test to mean anything
  EXPECT_LT(corrected.max_m, 0.1 * drifted.max_m);
  EXPECT_LT(corrected.max_m, kCleanMaxErrorBound);
}

// The online solve of loop closure: only the newest nodes move. The held ones keep their pose to the
// bit, the free part lands where the loop pulls it, and a full solve afterwards reaches the optimum of
// a full solve from the start.
TEST(PoseGraphOptimizer, RecentSolveMovesOnlyTheNewestNodesAndAFullSolveFinishesIt) {
  const std::vector<Eigen::Isometry3d> truth = square_ground_truth();
  PoseGraph full = drifted_square_graph(truth);
  PoseGraph recent = full;
  const std::size_t first_free = 70;
  const OptimizationSummary local = optimize_recent(recent, first_free);
  EXPECT_TRUE(local.converged) << local.message;
  for (std::size_t i = 0; i < first_free; ++i)
    ASSERT_TRUE(recent.node(i).pose.matrix() == full.node(i).pose.matrix()) << i;
  // It is the solve of the same graph with the older nodes fixed, and it lowered the cost.
  PoseGraph held = full;
  for (std::size_t i = 0; i < first_free; ++i) held.set_fixed(i, true);
  optimize(held);
  for (std::size_t i = first_free; i < truth.size(); ++i)
    EXPECT_LT((recent.node(i).pose.translation() - held.node(i).pose.translation()).norm(), 1e-6) << i;
  EXPECT_LT(pose_graph_cost(recent), pose_graph_cost(full));
  const OptimizationSummary whole = optimize(full);
  optimize(recent);
  EXPECT_TRUE(whole.converged);
  for (std::size_t i = 0; i < truth.size(); ++i)
    EXPECT_LT((recent.node(i).pose.translation() - full.node(i).pose.translation()).norm(), 1e-4) << i;
  // Nothing free: nothing to do.
  PoseGraph none = drifted_square_graph(truth);
  const OptimizationSummary idle = optimize_recent(none, none.size());
  EXPECT_TRUE(idle.converged);
  EXPECT_EQ(idle.iterations, 0);
}

// A bias in roll and pitch too no longer commutes with the turns, so the truth is not the least-squares
// optimum of these biased measurements (the optimum is 0.5 m off). What the optimiser must still do is
// find a solution at least as cheap as the truth and remove most of the drift.
TEST(PoseGraphOptimizer, ReachesOptimumBelowGroundTruthCost) {
  const std::vector<Eigen::Isometry3d> truth = square_ground_truth();
  PoseGraph graph = drifted_square_graph(truth, make_pose(0.0, 0.0, 0.0, 0.004, 0.001, -0.001));
  PoseGraph at_truth = graph;
  for (std::size_t i = 0; i < truth.size(); ++i) at_truth.set_pose(i, truth[i]);
  const PositionError drifted = position_error(graph, truth);
  const OptimizationSummary summary = optimize(graph);
  const PositionError corrected = position_error(graph, truth);
  const double truth_cost = pose_graph_cost(at_truth);
  std::printf(
      "3D bias: cost initial %.6g final %.6g at truth %.6g; drifted max %.4f m, optimised max %.4f m\n",
      summary.initial_cost, summary.final_cost, truth_cost, drifted.max_m, corrected.max_m);
  EXPECT_TRUE(summary.converged) << summary.message;
  EXPECT_LE(summary.final_cost, truth_cost);
  EXPECT_LT(corrected.max_m, 0.2 * drifted.max_m);
}

// The cost written out by hand from the documented convention (pose_graph.hpp), with Ceres' Cauchy
// rho(s) = a^2 log(1 + s / a^2), must equal pose_graph_cost() and the initial cost Ceres reports.
TEST(PoseGraphOptimizer, CostMatchesDocumentedConvention) {
  const std::vector<Eigen::Isometry3d> truth = square_ground_truth();
  PoseGraph graph = drifted_square_graph(truth);
  graph.add_edge(50, 10, Eigen::Isometry3d::Identity(), kLoopInformation, EdgeKind::Loop);
  OptimizerConfig config;
  config.loop_loss_scale = 2.0;
  double expected = 0.0;
  for (const PoseEdge& edge : graph.edges()) {
    const Eigen::Isometry3d E =
        edge.T_from_to.inverse() * graph.node(edge.from).pose.inverse() * graph.node(edge.to).pose;
    Eigen::Quaterniond q(E.rotation());
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    Eigen::Matrix<double, 6, 1> r;
    r << E.translation(), 2.0 * q.vec();
    const Matrix6d L = edge.information.llt().matrixL();
    const double s = (L.transpose() * r).squaredNorm();
    const double b = config.loop_loss_scale * config.loop_loss_scale;
    expected += 0.5 * (edge.kind == EdgeKind::Loop ? b * std::log1p(s / b) : s);
  }
  const double cost = pose_graph_cost(graph, config);
  const OptimizationSummary summary = optimize(graph, config);
  std::printf("cost: by hand %.12g, pose_graph_cost %.12g, Ceres initial %.12g\n", expected, cost,
              summary.initial_cost);
  EXPECT_NEAR(cost, expected, 1e-9 * expected);
  EXPECT_NEAR(summary.initial_cost, expected, 1e-9 * expected);
  config.loop_loss = LossKind::Huber;
  EXPECT_GT(pose_graph_cost(graph, config), pose_graph_cost(graph, OptimizerConfig{}));
}

// Bit-for-bit with one thread. With several, Ceres 2.1 adds up per-thread partial costs in an order
// that depends on scheduling, so runs may differ in the last bits: they must still agree closely with
// the serial result.
TEST(PoseGraphOptimizer, DeterministicSerialAndParallelAgree) {
  const PoseGraph input = io::read_g2o(test::data_dir() / "posegraph" / "parking-garage.g2o");
  OptimizerConfig config;
  config.threads = 1;
  PoseGraph first = input;
  PoseGraph second = input;
  const OptimizationSummary a = optimize(first, config);
  const OptimizationSummary b = optimize(second, config);
  EXPECT_EQ(a.final_cost, b.final_cost);
  EXPECT_EQ(a.iterations, b.iterations);
  for (std::size_t i = 0; i < first.size(); ++i) {
    ASSERT_TRUE(first.nodes()[i].pose.isApprox(second.nodes()[i].pose, 0.0)) << "node " << i;
  }
  config.threads = 2;
  PoseGraph parallel = input;
  const OptimizationSummary c = optimize(parallel, config);
  double max_difference_m = 0.0;
  for (std::size_t i = 0; i < first.size(); ++i) {
    max_difference_m =
        std::max(max_difference_m,
                 (first.nodes()[i].pose.translation() - parallel.nodes()[i].pose.translation()).norm());
  }
  std::printf("serial vs 2 threads: final cost %.17g vs %.17g, max position difference %.3g m\n",
              a.final_cost, c.final_cost, max_difference_m);
  EXPECT_NEAR(c.final_cost, a.final_cost, 1e-9 * a.final_cost);
  EXPECT_LT(max_difference_m, 1e-6);
}

TEST(PoseGraphOptimizer, FixedNodesStayAndFreeGraphGetsAnchored) {
  const std::vector<Eigen::Isometry3d> truth = square_ground_truth();
  PoseGraph graph = drifted_square_graph(truth);
  graph.set_fixed(30, true);
  const Eigen::Isometry3d before_0 = graph.node(0).pose;
  const Eigen::Isometry3d before_30 = graph.node(30).pose;
  optimize(graph);
  EXPECT_TRUE(graph.node(30).pose.isApprox(before_30, 0.0));
  EXPECT_FALSE(graph.node(0).pose.isApprox(before_0, 1e-6));  // a fixed node exists, so node 0 is free

  PoseGraph anchored = drifted_square_graph(truth);
  optimize(anchored);
  EXPECT_TRUE(anchored.node(0).pose.isApprox(truth[0], 0.0));
}

TEST(PoseGraphOptimizer, GraphsWithoutEdgesAreConvergedNoOps) {
  PoseGraph empty;
  const OptimizationSummary none = optimize(empty);
  EXPECT_TRUE(none.converged);
  EXPECT_EQ(none.final_cost, 0.0);

  PoseGraph lonely;
  const Eigen::Isometry3d pose = make_pose(1.0, 2.0, 3.0, 0.3, 0.2, 0.1);
  lonely.add_node(7, pose);
  lonely.add_node(3, pose.inverse());
  const OptimizationSummary summary = optimize(lonely);
  EXPECT_TRUE(summary.converged);
  EXPECT_EQ(summary.initial_cost, 0.0);
  EXPECT_EQ(summary.iterations, 0);
  EXPECT_TRUE(lonely.node(7).pose.isApprox(pose, 0.0));
  EXPECT_EQ(pose_graph_cost(lonely), 0.0);
}

TEST(PoseGraphOptimizer, ConfigValidation) {
  const auto invalid = [](auto mutate) {
    OptimizerConfig config;
    mutate(config);
    return test::invalid_argument_of([&] { config.validate(); });
  };
  EXPECT_CONTAINS(invalid([](OptimizerConfig& c) { c.max_iterations = 0; }), "max_iterations");
  EXPECT_CONTAINS(invalid([](OptimizerConfig& c) { c.loop_loss_scale = 0.0; }), "loop_loss_scale");
  EXPECT_CONTAINS(invalid([](OptimizerConfig& c) { c.loop_loss_scale = std::nan(""); }), "loop_loss_scale");
  EXPECT_CONTAINS(invalid([](OptimizerConfig& c) { c.threads = -1; }), "threads");
  EXPECT_CONTAINS(invalid([](OptimizerConfig& c) { c.function_tolerance = -1.0; }), "function_tolerance");
  PoseGraph graph;
  OptimizerConfig bad;
  bad.threads = -2;
  EXPECT_THROW(optimize(graph, bad), std::invalid_argument);
}

TEST(PoseGraphOptimizer, CauchyLossRejectsFalseLoop) {
  const std::vector<Eigen::Isometry3d> truth = square_ground_truth();
  PoseGraph clean = drifted_square_graph(truth);
  optimize(clean);
  const PositionError clean_error = position_error(clean, truth);

  // Poses 50 and 10 lie on opposite sides of the square, about 20 m apart; this edge claims they coincide.
  PoseGraph corrupted = drifted_square_graph(truth);
  corrupted.add_edge(50, 10, Eigen::Isometry3d::Identity(), kLoopInformation, EdgeKind::Loop);
  PoseGraph unprotected = corrupted;

  const OptimizationSummary robust = optimize(corrupted);
  const PositionError robust_error = position_error(corrupted, truth);
  OptimizerConfig no_loss;
  no_loss.loop_loss = LossKind::None;
  no_loss.max_iterations = 1000;
  const OptimizationSummary plain = optimize(unprotected, no_loss);
  const PositionError plain_error = position_error(unprotected, truth);
  std::printf("false loop: no-loss solve took %d iterations\n", plain.iterations);
  std::printf(
      "false loop: clean rmse %.4f m max %.4f m; Cauchy rmse %.4f m max %.4f m; no loss rmse %.4f m max %.4f "
      "m\n",
      clean_error.rmse_m, clean_error.max_m, robust_error.rmse_m, robust_error.max_m, plain_error.rmse_m,
      plain_error.max_m);
  EXPECT_TRUE(robust.converged) << robust.message;
  EXPECT_TRUE(plain.converged) << plain.message;
  // Cauchy's influence decays as 1/r but never reaches zero, so the false edge still shifts the
  // solution slightly (measured 1.3 cm RMSE against 0.45 cm clean); 1 cm absolute slack covers that.
  EXPECT_LT(robust_error.rmse_m, 2.0 * clean_error.rmse_m + 0.01);
  EXPECT_GT(plain_error.rmse_m, 10.0 * robust_error.rmse_m);
}

TEST(PoseGraph, RejectsInvalidNodesAndEdges) {
  PoseGraph graph;
  graph.add_node(10, Eigen::Isometry3d::Identity());
  graph.add_node(4, make_pose(1.0, 0.0, 0.0, 0.1));
  EXPECT_EQ(graph.size(), 2U);
  EXPECT_EQ(graph.index_of(4), 1U);
  EXPECT_CONTAINS(test::invalid_argument_of([&] { graph.add_node(10, Eigen::Isometry3d::Identity()); }),
                  "already exists");
  Eigen::Isometry3d nan_pose = Eigen::Isometry3d::Identity();
  nan_pose.translation().x() = std::nan("");
  EXPECT_CONTAINS(test::invalid_argument_of([&] { graph.add_node(11, nan_pose); }), "not finite");
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 2.0;
  EXPECT_CONTAINS(test::invalid_argument_of([&] { graph.add_node(12, scaled); }), "not a rotation");
  EXPECT_EQ(graph.size(), 2U);

  const Eigen::Isometry3d T = make_pose(1.0, 0.0, 0.0, 0.1);
  const Matrix6d I = Matrix6d::Identity();
  const auto edge_error = [&](std::size_t from, std::size_t to, const Eigen::Isometry3d& m,
                              const Matrix6d& info) {
    return test::invalid_argument_of([&] { graph.add_edge(from, to, m, info, EdgeKind::Loop); });
  };
  EXPECT_CONTAINS(edge_error(10, 99, T, I), "unknown node 99");
  EXPECT_CONTAINS(edge_error(10, 10, T, I), "two different nodes");
  EXPECT_CONTAINS(edge_error(10, 4, nan_pose, I), "measurement is not finite");
  Matrix6d nan_information = I;
  nan_information(3, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_CONTAINS(edge_error(10, 4, T, nan_information), "information is not finite");
  Matrix6d asymmetric = I;
  asymmetric(0, 1) = 0.5;
  EXPECT_CONTAINS(edge_error(10, 4, T, asymmetric), "not symmetric");
  Matrix6d indefinite = I;
  indefinite(2, 2) = -1.0;
  EXPECT_CONTAINS(edge_error(10, 4, T, indefinite), "not positive semi-definite");
  EXPECT_CONTAINS(edge_error(10, 4, T, Matrix6d::Zero()), "all zero");
  EXPECT_TRUE(graph.edges().empty());

  graph.add_edge(10, 4, T, I, EdgeKind::Odometry);
  EXPECT_EQ(graph.edges().size(), 1U);
  EXPECT_CONTAINS(test::invalid_argument_of([&] { graph.set_pose(5, T); }), "unknown node 5");
  EXPECT_CONTAINS(test::invalid_argument_of([&] { graph.node(5); }), "unknown node 5");
}

// A registration along a featureless corridor has no information along it: the edge is accepted and
// its square root leaves that direction unconstrained.
TEST(PoseGraph, SingularInformationHasExactSquareRoot) {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Random();
  A.row(0).setZero();
  const Matrix6d singular = A.transpose() * A;  // rank 5
  const Matrix6d S = information_sqrt(singular);
  EXPECT_LT((S.transpose() * S - singular).norm(), 1e-12 * singular.norm());
  Matrix6d corridor = diagonal_information(100.0, 1000.0);
  corridor(0, 0) = 0.0;
  const Matrix6d C = information_sqrt(corridor);  // exactly zero pivot: LLT fails, eigen path
  EXPECT_LT((C.transpose() * C - corridor).norm(), 1e-12 * corridor.norm());
  EXPECT_LT(C.col(0).norm(), 1e-12);
  const Matrix6d positive = singular + Matrix6d::Identity();
  const Matrix6d R = information_sqrt(positive);
  EXPECT_LT((R.transpose() * R - positive).norm(), 1e-12 * positive.norm());

  PoseGraph graph;
  graph.add_node(0, Eigen::Isometry3d::Identity());
  graph.add_node(1, make_pose(1.0, 0.2, 0.0, 0.05));
  graph.add_edge(0, 1, make_pose(1.0, 0.0, 0.0, 0.0), positive, EdgeKind::Odometry);
  graph.add_edge(0, 1, make_pose(1.1, 0.0, 0.0, 0.0), singular, EdgeKind::Odometry);
  const OptimizationSummary summary = optimize(graph);
  EXPECT_TRUE(summary.converged) << summary.message;
  EXPECT_LT(summary.final_cost, summary.initial_cost);
}

}  // namespace
}  // namespace arbor::backend
