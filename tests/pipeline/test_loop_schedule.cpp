// Loop closure beside the front end (pipeline/loop_worker.hpp, SlamConfig::schedule): a recording
// gives the same outputs whether loop closure runs inline or on its own thread, on every run and
// with any thread count; each keyframe's outcome reaches the online pose exactly
// apply_delay_keyframes keyframes later; live, the scan thread never waits for it.
//
// Loops on demand: 25 s of the short vineyard route with candidates injected at every second
// keyframe against the keyframe three back (overlapping views, so NDT-ICP accepts most of them and
// the graph is solved again and again), as the detector's proposals would be later in a run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <vector>

#include "arbor/pipeline/loop_worker.hpp"
#include "arbor/pipeline/slam.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"

namespace arbor::pipeline {
namespace {

constexpr double kScheduleDurationS = 25.0;

struct ScheduleRecording {
  std::vector<PointCloud> scans;
};

const ScheduleRecording& schedule_recording() {
  static const ScheduleRecording r = [] {
    const sim::Scene scene = sim::build_scene(sim::scene_preset("vineyard"));
    sim::RouteConfig route;
    route.kind = sim::RouteKind::Short;
    route.max_duration_s = kScheduleDurationS;
    const sim::RobotPath path(sim::route_waypoints(route.kind, scene.layout), route, scene.world.terrain(),
                              1);
    const sim::ScanSimulator simulator(scene.world, sim::lidar_preset("os1-64"), {});
    ScheduleRecording out;
    const double period = 0.1;
    for (std::size_t k = 0; static_cast<double>(k) * period < path.duration_s(); ++k)
      out.scans.push_back(simulator.simulate(path, static_cast<double>(k) * period, k));
    return out;
  }();
  return r;
}

SlamConfig injecting_config() {
  // LeGO-LOAM's mode: its guess for an injected pair is the relative pose in the graph, and its ICP
  // accepts overlapping views within a row (NDT-ICP's ambiguity test rightly does not: along a row
  // a solution one vine off fits about as well).
  SlamConfig c = SlamConfig::for_mode("lego");
  c.schedule.apply_delay_keyframes = 10;  // the recording has about 20 keyframes
  c.inject.generator = [](const Slam&, std::size_t query) {
    std::vector<InjectedLoop> out;
    if (query >= 3 && query % 2 == 0) {
      InjectedLoop l;
      l.query = query;
      l.match = query - 3;
      out.push_back(l);
    }
    return out;
  };
  return c;
}

struct ScheduleRun {
  std::vector<Eigen::Isometry3d> online;  ///< T_map_lidar per scan
  std::vector<std::size_t> applied_at;    ///< per keyframe, the scan at which its outcome was applied
  std::vector<std::size_t> keyframe_scan;
  Trajectory trajectory;
  std::vector<LoopRecord> loops;
  std::size_t optimizations = 0, map_points = 0;
  double wait_ms = 0.0;
};

ScheduleRun run_recording(const SlamConfig& config) {
  Slam slam(config);
  ScheduleRun out;
  const auto& scans = schedule_recording().scans;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const SlamFrameResult r = slam.process(scans[i]);
    out.online.push_back(r.T_map_lidar);
    for (std::size_t k = 0; k < r.applied_keyframes; ++k) out.applied_at.push_back(i);
    out.wait_ms += r.loop_wait_ms;
  }
  slam.finish();
  for (const Keyframe& kf : slam.keyframes()) out.keyframe_scan.push_back(kf.frame);
  out.trajectory = slam.trajectory();
  out.loops = slam.loops();
  out.optimizations = slam.optimizations();
  out.map_points = slam.map().size();
  // LeGO-LOAM's loop edge: the registration's fitness as the variance of every axis.
  if (config.loop_variance_from_fitness) {
    for (const backend::PoseEdge& e : slam.graph().edges()) {
      if (e.kind != backend::EdgeKind::Loop) continue;
      const auto l = std::find_if(out.loops.begin(), out.loops.end(),
                                  [&](const LoopRecord& r) { return r.query == e.to && r.match == e.from; });
      EXPECT_TRUE(l != out.loops.end() && l->accepted);
      if (l != out.loops.end()) {
        EXPECT_TRUE(e.information.isApprox(backend::Matrix6d::Identity() / l->fitness, 1e-12));
      }
    }
  }
  return out;
}

void expect_same_final_outputs(const ScheduleRun& a, const ScheduleRun& b) {
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i)
    ASSERT_TRUE(a.trajectory.poses[i].matrix() == b.trajectory.poses[i].matrix()) << "scan " << i;
  ASSERT_EQ(a.loops.size(), b.loops.size());
  for (std::size_t i = 0; i < a.loops.size(); ++i) {
    EXPECT_EQ(a.loops[i].query, b.loops[i].query);
    EXPECT_EQ(a.loops[i].accepted, b.loops[i].accepted);
    EXPECT_EQ(a.loops[i].fitness, b.loops[i].fitness);
    EXPECT_TRUE(a.loops[i].T_match_query.matrix() == b.loops[i].T_match_query.matrix());
  }
  EXPECT_EQ(a.optimizations, b.optimizations);
  EXPECT_EQ(a.map_points, b.map_points);
}

void expect_same_online_poses(const ScheduleRun& a, const ScheduleRun& b) {
  ASSERT_EQ(a.online.size(), b.online.size());
  for (std::size_t i = 0; i < a.online.size(); ++i)
    ASSERT_TRUE(a.online[i].matrix() == b.online[i].matrix()) << "scan " << i;
}

TEST(LoopSchedule, ARecordingGivesTheSameOutputsInlineInTheBackgroundAndWithAnyThreadCount) {
  SlamConfig inline_config = injecting_config();
  inline_config.schedule.background = false;
  const ScheduleRun inline_run = run_recording(inline_config);
  std::size_t accepted = 0;
  for (const LoopRecord& l : inline_run.loops) accepted += l.accepted;
  ASSERT_GE(accepted, 3u) << "too few loops to test anything";
  EXPECT_GE(inline_run.optimizations, accepted);

  const SlamConfig background = injecting_config();
  const ScheduleRun first = run_recording(background), second = run_recording(background);
  SlamConfig one_thread = injecting_config();
  one_thread.frontend.projection.threads = one_thread.frontend.features.threads = 1;
  one_thread.frontend.odometry.threads = one_thread.lego_icp.icp.threads = 1;
  const ScheduleRun serial = run_recording(one_thread);
  for (const ScheduleRun* r : {&first, &second, &serial}) {
    expect_same_final_outputs(inline_run, *r);
    expect_same_online_poses(inline_run, *r);
  }
  // Keyframe k's outcome reached the online pose at the scan of keyframe k + 10, never sooner or
  // later (those of the last 10 keyframes at finish()).
  const auto delay = static_cast<std::size_t>(background.schedule.apply_delay_keyframes);
  const std::size_t keyframes = first.keyframe_scan.size();
  ASSERT_GT(keyframes, delay + 5);
  ASSERT_EQ(first.applied_at.size(), keyframes - delay);
  for (std::size_t k = 0; k + delay < keyframes; ++k)
    EXPECT_EQ(first.applied_at[k], first.keyframe_scan[k + delay]) << "keyframe " << k;
}

TEST(LoopSchedule, LiveTheScanThreadNeverWaitsAndTheFinalOutputsAreTheRecordings) {
  SlamConfig live = injecting_config();
  live.schedule.live = true;
  const ScheduleRun r = run_recording(live);
  SlamConfig inline_config = injecting_config();
  inline_config.schedule.background = false;
  expect_same_final_outputs(run_recording(inline_config), r);
  EXPECT_EQ(r.wait_ms, 0.0);
  // A registered loop takes far longer than a scan of the front end: its outcome came later.
  std::size_t late = 0, registered = 0;
  for (const LoopRecord& l : r.loops) {
    if (!l.registered || l.query >= r.applied_at.size()) continue;
    ++registered;
    late += r.applied_at[l.query] > r.keyframe_scan[l.query];
  }
  ASSERT_GE(registered, 3u);
  EXPECT_EQ(late, registered);
}

TEST(LoopWorker, AFailureOnTheLoopThreadReachesTheCaller) {
  LoopWorker worker(SlamConfig::for_mode("loam"), true);
  LoopJob job;
  job.keyframe = 1;  // out of order: the closer refuses it
  job.scan = std::make_shared<const PointCloud>();
  worker.submit(job);
  EXPECT_THROW(worker.next(), std::invalid_argument);
  LoopWorker idle(SlamConfig::for_mode("loam"), true);
  EXPECT_THROW(idle.next(), std::logic_error);
  EXPECT_FALSE(idle.poll().has_value());
}

}  // namespace
}  // namespace arbor::pipeline
