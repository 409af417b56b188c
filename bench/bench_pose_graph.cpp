// What one accepted loop costs the pose graph online, on graphs of 1,000 to 5,000 keyframes.
//
// The graph: keyframes 1 m apart on laps of a 500 m circle (a route that keeps revisiting), with
// odometry edges measured from a drifting trajectory (0.5 % scale, 0.01 deg/m of yaw, seeded noise)
// and a loop edge to the previous lap every 10th keyframe of each lap after the first (measured
// from the truth). The graph is built up to N keyframes with the loops so far solved, then, for each
// of the next loops as they come, the loop is added and the graph solved warm (from the previous
// solution), as loop closure does: the table gives the median and the worst over those loops, for
// the online solve (SlamConfig::online_optimizer on the newest online_window_keyframes) and for the
// full solve of the same graph, and at the end whether online solves + one full solve reach what
// full solves at every loop reach.
//
// Run: build/bench/bench_pose_graph   (prints one table; about a minute)
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "arbor/backend/pose_graph.hpp"
#include "arbor/backend/pose_graph_optimizer.hpp"
#include "arbor/pipeline/slam_config.hpp"

namespace {

using arbor::backend::EdgeKind;
using arbor::backend::Matrix6d;
using arbor::backend::PoseGraph;

constexpr double kLapM = 500.0;
constexpr int kLoopEvery = 10;

Eigen::Isometry3d truth(int k) {
  const double a = 2.0 * M_PI * static_cast<double>(k) / kLapM;
  const double r = kLapM / (2.0 * M_PI);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(r * std::sin(a), r * (1.0 - std::cos(a)), 0.0);
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

Matrix6d information(double sigma_m, double sigma_rad) {
  Matrix6d info = Matrix6d::Zero();
  info.diagonal() << Eigen::Vector3d::Constant(1.0 / (sigma_m * sigma_m)),
      Eigen::Vector3d::Constant(1.0 / (sigma_rad * sigma_rad));
  return info;
}

struct Graph {
  PoseGraph graph;
  Eigen::Isometry3d odom = Eigen::Isometry3d::Identity();
  std::mt19937 rng{7};
  int size = 0;

  void add_keyframe(const arbor::pipeline::SlamConfig& c) {
    const int k = size++;
    if (k == 0) {
      graph.add_node(0, Eigen::Isometry3d::Identity(), true);
      return;
    }
    std::normal_distribution<double> noise(0.0, 1.0);
    Eigen::Isometry3d step = truth(k - 1).inverse() * truth(k);
    step.translation() *= 0.995;
    step.translation() += 0.005 * Eigen::Vector3d(noise(rng), noise(rng), 0.2 * noise(rng));
    step.rotate(Eigen::AngleAxisd((0.01 + 0.002 * noise(rng)) * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
    const Eigen::Isometry3d prev_odom = odom;
    odom = odom * step;
    // The new node starts where the last solution's correction carries the odometry.
    const Eigen::Isometry3d correction = graph.node(k - 1).pose * prev_odom.inverse();
    graph.add_node(k, correction * odom);
    graph.add_edge(k - 1, k, step, information(c.odometry_sigma_m, c.odometry_sigma_rad), EdgeKind::Odometry);
  }
  bool has_loop(int k) const { return k >= kLapM && k % kLoopEvery == 0; }
  void add_loop(const arbor::pipeline::SlamConfig& c) {
    const int q = size - 1, m = q - static_cast<int>(kLapM);
    graph.add_edge(m, q, truth(m).inverse() * truth(q), information(c.loop_sigma_m, c.loop_sigma_rad),
                   EdgeKind::Loop);
  }
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// RMSE of the keyframe positions against the truth.
double rmse_m(const PoseGraph& g) {
  double sum = 0.0;
  for (const arbor::backend::PoseNode& n : g.nodes())
    sum += (n.pose.translation() - truth(static_cast<int>(n.id)).translation()).squaredNorm();
  return std::sqrt(sum / static_cast<double>(g.size()));
}

}  // namespace

int main() {
  const arbor::pipeline::SlamConfig c = arbor::pipeline::SlamConfig::for_mode("sc-ndt-icp");
  arbor::backend::OptimizerConfig full = c.optimizer, online = c.online_optimizer();
  full.threads = online.threads = 1;  // as loop closure runs them
  const auto window = static_cast<std::size_t>(c.online_window_keyframes);
  const auto solve_online = [&](PoseGraph& g) {
    const std::size_t first = g.size() > window ? g.size() - window : 0;
    return arbor::backend::optimize_recent(g, first, online);
  };
  std::printf("Pose graph: the solve after one accepted loop, warm-started, 1 thread (ms)\n");
  std::printf(
      "online: the newest %zu keyframes, tolerance %g, <= %d iterations; full: the whole graph, "
      "tolerance %g\n\n",
      window, online.function_tolerance, online.max_iterations, full.function_tolerance);
  std::printf(
      "| keyframes | loops | online median | online max | full median | full max | full / online |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  Graph g, reference;  // online solves with the full solve at the end; full solves throughout
  for (const int n : {1000, 2000, 3000, 5000}) {
    const auto grow = [&](Graph& x, bool use_online, std::vector<double>* ms) {
      x.add_keyframe(c);
      if (!x.has_loop(x.size - 1)) return false;
      x.add_loop(c);
      const double t =
          1e3 * (use_online ? solve_online(x.graph) : arbor::backend::optimize(x.graph, full)).time_s;
      if (ms) ms->push_back(t);
      return true;
    };
    while (g.size < n) grow(g, true, nullptr);
    while (reference.size < n) grow(reference, false, nullptr);
    std::vector<double> online_ms, full_ms;
    int loops = 0;
    for (const arbor::backend::PoseEdge& e : g.graph.edges()) loops += e.kind == EdgeKind::Loop;
    for (int added = 0; added < 5;) {
      grow(reference, false, nullptr);
      // The same loop solved both ways, each from the online state.
      g.add_keyframe(c);
      if (!g.has_loop(g.size - 1)) continue;
      g.add_loop(c);
      PoseGraph copy = g.graph;
      full_ms.push_back(1e3 * arbor::backend::optimize(copy, full).time_s);
      online_ms.push_back(1e3 * solve_online(g.graph).time_s);
      ++added;
    }
    const double om = median(online_ms), fm = median(full_ms);
    std::printf("| %d | %d | %.1f | %.1f | %.1f | %.1f | %.1fx |\n", g.size, loops + 1, om,
                *std::max_element(online_ms.begin(), online_ms.end()), fm,
                *std::max_element(full_ms.begin(), full_ms.end()), fm / om);
  }
  // The end of the run: the online graph solved whole once, against full solves all along.
  while (reference.size < g.size) {
    reference.add_keyframe(c);
    if (reference.has_loop(reference.size - 1)) reference.add_loop(c);
  }
  arbor::backend::optimize(reference.graph, full);
  const double before = rmse_m(g.graph);
  const double final_ms = 1e3 * arbor::backend::optimize(g.graph, full).time_s;
  double apart = 0.0;
  for (std::size_t i = 0; i < g.graph.size(); ++i)
    apart = std::max(
        apart,
        (g.graph.nodes()[i].pose.translation() - reference.graph.nodes()[i].pose.translation()).norm());
  std::printf(
      "\nfinal: online solves then one full solve (%.0f ms): RMSE %.4f m (%.4f m before it); full solves "
      "at every loop: RMSE %.4f m; largest keyframe difference %.2e m\n",
      final_ms, rmse_m(g.graph), before, rmse_m(reference.graph), apart);
  return 0;
}
