// False loop candidates injected on purpose (SlamConfig::inject) on the simulated short vineyard
// route: wrong-row matches (one row spacing, 3 m, along the headland, where the row ends all look
// alike) and random far pairs go through the NDT-ICP verification (drift gate off) and must be
// rejected; forced into the graph past them, the Cauchy kernel on loop edges must keep the
// trajectory where it was. Three pipelines run in lockstep on one simulation (clean, verified
// injections, forced injections): the front end is the same in all three, so are the keyframes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <future>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "arbor/backend/pose_graph_optimizer.hpp"
#include "arbor/eval/ape.hpp"
#include "arbor/pipeline/slam.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"

namespace arbor::pipeline {
namespace {

// The route's first 68 s: the line driven east, the turnaround, and west past the start, where the
// detector closes its loops (59-67 s); the third pass at the end adds nothing here.
constexpr double kDurationS = 68.0;
constexpr double kMinAgeS = 30.0;
constexpr double kRowSpacingM = 3.0;
constexpr std::size_t kForced = 3;

enum class FalseKind { WrongRow, Random };
using Pair = std::pair<std::size_t, std::size_t>;

struct PipelineRun {
  Trajectory trajectory;
  std::vector<LoopRecord> loops;
  backend::PoseGraph graph;
  std::vector<double> keyframe_stamps_s;
  double ape_rmse_m = 0.0;
};

// The false candidates of keyframe `query`, by the ground truth: the old keyframe on the headland
// line nearest to one row spacing from it along the line, and at every fourth keyframe a
// pseudo-random old keyframe more than 10 m away.
std::vector<std::pair<InjectedLoop, FalseKind>> false_pairs(const Slam& slam, std::size_t query,
                                                            const sim::RobotPath& path) {
  const auto& kfs = slam.keyframes();
  const Eigen::Isometry3d T_q = path.pose(kfs[query].stamp_s);
  std::vector<std::pair<InjectedLoop, FalseKind>> out;
  std::size_t row_match = query;
  double row_err = 0.3;  // |along-line offset - 3 m| and the lateral offset must stay below it
  std::vector<std::size_t> far;
  for (std::size_t j = 0; j < query && kfs[j].stamp_s <= kfs[query].stamp_s - kMinAgeS; ++j) {
    const Eigen::Vector3d d = path.pose(kfs[j].stamp_s).translation() - T_q.translation();
    const double err = std::max(std::abs(std::abs(d.x()) - kRowSpacingM), std::abs(d.y()));
    if (err < row_err) {
      row_err = err;
      row_match = j;
    }
    if (d.head<2>().norm() > 10.0) far.push_back(j);
  }
  // Forced, the edge claims what a place match would: the query at the match's place, with the
  // true relative heading.
  const auto pair = [&](std::size_t match) {
    InjectedLoop l;
    l.query = query;
    l.match = match;
    l.T_match_query.linear() = (path.pose(kfs[match].stamp_s).inverse() * T_q).linear();
    return l;
  };
  if (row_match != query) out.emplace_back(pair(row_match), FalseKind::WrongRow);
  if (query % 4 == 0 && !far.empty())
    out.emplace_back(pair(far[(query * 7919) % far.size()]), FalseKind::Random);
  return out;
}

double ape_rmse(const std::vector<double>& stamps_s, const std::vector<Eigen::Isometry3d>& poses,
                const sim::RobotPath& path) {
  std::vector<Eigen::Isometry3d> gt;
  for (double t : stamps_s) gt.push_back(path.pose(t));
  return eval::compute_ape(gt, poses, eval::Alignment::SE3).stats.rmse;
}

class InjectedLoopsOnShortRoute : public ::testing::Test {
 protected:
  /// Clean, verified injections, forced injections.
  static std::vector<SlamConfig> make_configs(const sim::RobotPath* path) {
    const SlamConfig clean = SlamConfig::for_mode("sc-ndt-icp");
    SlamConfig verified = clean, forced = clean;
    // The registration alone has to reject them: with the drift gate on (measured) it stops every
    // random pair before the registration and none of the wrong-row ones, which are within its
    // 5 m bound. The detector's own proposals are not gated on this route either.
    verified.drift_gate.enabled = false;
    verified.inject.generator = [path](const Slam& slam, std::size_t query) {
      std::vector<InjectedLoop> out;
      for (const auto& [l, kind] : false_pairs(slam, query, *path)) {
        out.push_back(l);
        kinds_[{l.query, l.match}] = kind;
      }
      return out;
    };
    // The first two wrong-row pairs and the first random one, forced.
    auto taken = std::make_shared<std::map<FalseKind, std::size_t>>();
    forced.inject.generator = [path, taken](const Slam& slam, std::size_t query) {
      std::vector<InjectedLoop> out;
      for (auto [l, kind] : false_pairs(slam, query, *path)) {
        if ((*taken)[kind] >= (kind == FalseKind::WrongRow ? kForced - 1 : 1)) continue;
        ++(*taken)[kind];
        l.force_accept = true;
        out.push_back(l);
      }
      return out;
    };
    return {clean, verified, forced};
  }

  static void SetUpTestSuite() {
    scene_ = std::make_unique<sim::Scene>(sim::build_scene(sim::scene_preset("vineyard")));
    sim::RouteConfig route;
    route.kind = sim::RouteKind::Short;
    route.max_duration_s = kDurationS;
    path_ = std::make_unique<sim::RobotPath>(sim::route_waypoints(route.kind, scene_->layout), route,
                                             scene_->world.terrain(), 1);
    const sim::ScanSimulator simulator(scene_->world, sim::lidar_preset("os1-64"), {});

    const std::vector<SlamConfig> configs = make_configs(path_.get());
    std::vector<Slam> slams;
    for (const SlamConfig& c : configs) slams.emplace_back(c);
    const double period = configs[0].frontend.sensor.scan_period_s();
    const auto scans = static_cast<std::size_t>(path_->duration_s() / period);
    for (std::size_t k = 0; k < scans; ++k) {
      const PointCloud scan = simulator.simulate(*path_, static_cast<double>(k) * period, k);
      auto a = std::async(std::launch::async, [&] { slams[1].process(scan); });
      auto b = std::async(std::launch::async, [&] { slams[2].process(scan); });
      slams[0].process(scan);
      a.get();
      b.get();
    }
    for (std::size_t i = 0; i < slams.size(); ++i) {
      slams[i].finish();
      PipelineRun& r = runs_[i];
      r.trajectory = slams[i].trajectory();
      r.loops = slams[i].loops();
      r.graph = slams[i].graph();
      for (const Keyframe& kf : slams[i].keyframes()) r.keyframe_stamps_s.push_back(kf.stamp_s);
      r.ape_rmse_m = ape_rmse(r.trajectory.stamps_s, r.trajectory.poses, *path_);
    }
    std::printf("APE RMSE (SE3-aligned), m: clean %.4f, verified injections %.4f, forced %.4f\n",
                runs_[0].ape_rmse_m, runs_[1].ape_rmse_m, runs_[2].ape_rmse_m);
  }
  static void TearDownTestSuite() {
    path_.reset();
    scene_.reset();
  }

  static std::unique_ptr<sim::Scene> scene_;
  static std::unique_ptr<sim::RobotPath> path_;
  static PipelineRun runs_[3];  ///< clean, verified injections, forced injections
  static std::map<Pair, FalseKind> kinds_;
};

std::unique_ptr<sim::Scene> InjectedLoopsOnShortRoute::scene_;
std::unique_ptr<sim::RobotPath> InjectedLoopsOnShortRoute::path_;
PipelineRun InjectedLoopsOnShortRoute::runs_[3];
std::map<Pair, FalseKind> InjectedLoopsOnShortRoute::kinds_;

std::size_t accepted_detected(const std::vector<LoopRecord>& loops) {
  std::size_t n = 0;
  for (const LoopRecord& l : loops) n += !l.injected && l.accepted;
  return n;
}

// One test for both checks: ctest runs every test in its own process, and the suite's set-up
// (simulation and three pipelines, ~1.5 min) would otherwise run once per test.
// The verification may find the true transform of a wrong-row pair (its correlative search spans
// +-4 m along the track, the pair lies 3 m apart): accepted, the edge then says where the query
// really is. What must never be accepted is an edge off by more than the loops table's bound.
bool true_transform(const LoopRecord& l, const sim::RobotPath& path) {
  const Eigen::Isometry3d truth = path.pose(l.match_stamp_s).inverse() * path.pose(l.query_stamp_s);
  const Eigen::Isometry3d e = truth.inverse() * l.T_match_query;
  return e.translation().norm() <= 0.5 && Eigen::AngleAxisd(e.linear()).angle() <= 2.0 * M_PI / 180.0;
}

void expect_rejected(const PipelineRun& clean, const PipelineRun& run, const std::map<Pair, FalseKind>& kinds,
                     const sim::RobotPath& path) {
  // The clean run closes its loops, else there is nothing for a false one to spoil.
  ASSERT_GE(accepted_detected(clean.loops), 2u);
  std::map<FalseKind, std::size_t> injected, rejected, accepted_true;
  for (const LoopRecord& l : run.loops) {
    if (!l.injected) continue;
    EXPECT_FALSE(l.forced);
    const FalseKind kind = kinds.at({l.query, l.match});
    ++injected[kind];
    rejected[kind] += l.registered && !l.accepted;
    EXPECT_TRUE(l.registered && !l.gated) << l.query << "-" << l.match;
    if (l.accepted) {
      ++accepted_true[kind];
      EXPECT_TRUE(true_transform(l, path)) << l.query << "-" << l.match << " fitness " << l.fitness;
    }
  }
  std::printf(
      "rejected by the registration: wrong-row %zu of %zu, random %zu of %zu; accepted with the true "
      "transform: wrong-row %zu, random %zu\n",
      rejected[FalseKind::WrongRow], injected[FalseKind::WrongRow], rejected[FalseKind::Random],
      injected[FalseKind::Random], accepted_true[FalseKind::WrongRow], accepted_true[FalseKind::Random]);
  EXPECT_EQ(accepted_true[FalseKind::Random], 0u);  // a place 10 m away is out of the search
  EXPECT_GE(injected[FalseKind::WrongRow], 8u);
  EXPECT_GE(injected[FalseKind::Random], 3u);
  // The detector's own loops are untouched by the injections.
  EXPECT_EQ(accepted_detected(run.loops), accepted_detected(clean.loops));
  EXPECT_LE(run.ape_rmse_m, 1.1 * clean.ape_rmse_m);
}

void expect_held_by_the_kernel(const PipelineRun& clean, const PipelineRun& run, const sim::RobotPath& path) {
  std::size_t forced = 0, loop_edges = 0, clean_loop_edges = 0;
  for (const LoopRecord& l : run.loops) {
    if (!l.injected) continue;
    EXPECT_TRUE(l.forced && l.accepted && !l.registered);
    ++forced;
  }
  for (const auto& e : run.graph.edges()) loop_edges += e.kind == backend::EdgeKind::Loop;
  for (const auto& e : clean.graph.edges()) clean_loop_edges += e.kind == backend::EdgeKind::Loop;
  EXPECT_EQ(forced, kForced);
  EXPECT_EQ(loop_edges, clean_loop_edges + kForced);
  EXPECT_LE(run.ape_rmse_m, 1.1 * clean.ape_rmse_m);

  // The control: the same graph without the kernel. The false edges now bend the trajectory, so
  // the kernel is what held it (keyframe poses, both from the forced run's final graph).
  std::vector<Eigen::Isometry3d> robust, plain;
  backend::PoseGraph g = run.graph;
  backend::OptimizerConfig no_kernel = SlamConfig{}.optimizer;
  no_kernel.loop_loss = backend::LossKind::None;
  backend::optimize(g, no_kernel);
  for (std::size_t k = 0; k < run.keyframe_stamps_s.size(); ++k) {
    robust.push_back(run.graph.node(k).pose);
    plain.push_back(g.node(k).pose);
  }
  const double robust_m = ape_rmse(run.keyframe_stamps_s, robust, path);
  const double plain_m = ape_rmse(run.keyframe_stamps_s, plain, path);
  std::printf("keyframe APE RMSE with the forced loops, m: Cauchy %.4f, no kernel %.4f\n", robust_m, plain_m);
  EXPECT_GT(plain_m, 2.0 * robust_m);
}

TEST_F(InjectedLoopsOnShortRoute, FalseCandidatesAreRejectedAndForcedOnesHeldByTheCauchyKernel) {
  {
    SCOPED_TRACE("wrong-row and random candidates through verification");
    expect_rejected(runs_[0], runs_[1], kinds_, *path_);
  }
  {
    SCOPED_TRACE("false loops forced into the graph");
    expect_held_by_the_kernel(runs_[0], runs_[2], *path_);
  }
}

TEST(LoopInjection, ConfigAndGenerators) {
  LoopInjectionConfig c;
  EXPECT_TRUE(c.empty());
  c.loops = {{5, 2, false, Eigen::Isometry3d::Identity()}, {7, 1, true, Eigen::Isometry3d::Identity()}};
  EXPECT_NO_THROW(c.validate());
  EXPECT_FALSE(c.empty());
  ASSERT_EQ(fixed_injections(c, 7).size(), 1u);
  EXPECT_TRUE(fixed_injections(c, 7)[0].force_accept);
  EXPECT_TRUE(fixed_injections(c, 6).empty());
  LoopInjectionConfig bad = c;
  bad.loops[0].match = 5;  // not older than the query
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = c;
  bad.loops[1].T_match_query.matrix()(0, 0) = 2.0;  // not a rotation
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = c;
  bad.random_every = -1;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  SlamConfig s;
  s.inject = bad;
  EXPECT_THROW(Slam{s}, std::invalid_argument);

  // Random candidates: every random_every-th keyframe, only eligible matches, the same for the
  // same seed, spread over the eligible ones across keyframes.
  LoopInjectionConfig r;
  r.random_every = 3;
  r.random_seed = 42;
  std::vector<bool> eligible(100, false);
  for (std::size_t i = 10; i < 60; i += 2) eligible[i] = true;
  EXPECT_TRUE(random_injection(r, 100, eligible).empty());  // 100 is not a multiple of 3
  std::map<std::size_t, int> seen;
  for (std::size_t q = 60; q < 100; q += 3) {
    const auto l = random_injection(r, q, eligible);
    ASSERT_EQ(l.size(), 1u);
    EXPECT_EQ(l[0].query, q);
    EXPECT_TRUE(eligible[l[0].match]);
    EXPECT_FALSE(l[0].force_accept);
    EXPECT_EQ(random_injection(r, q, eligible)[0].match, l[0].match);
    ++seen[l[0].match];
  }
  EXPECT_GE(seen.size(), 5u);
  EXPECT_TRUE(random_injection(r, 63, std::vector<bool>(63, false)).empty());
}

}  // namespace
}  // namespace arbor::pipeline
