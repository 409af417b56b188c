// The ROS1 node end to end: a private roscore on a free port, arbor_node listening, `rosbag play` of
// a bag written from simulator scans at 1x (10 Hz); the odometry topic and the saved map and
// trajectory are checked against the simulator's ground truth, and SIGINT still saves. Loops close
// while the bag plays (LeGO-LOAM's search with a 5 s minimum age finds old-enough keyframes behind
// the robot on the 20 s route): every scan still gets its pose, and no callback waited for loop
// closure (node_stats.json). Then a second node localises in the map bundle the first one saved.
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <netinet/in.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "arbor/eval/map_error.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "child_process.hpp"
#include "json_support.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

int free_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof(a);
  int port = 0;
  if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0 &&
      getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  close(s);
  return port;
}

struct Received {
  std::mutex m;
  std::vector<double> stamps;
  std::vector<Eigen::Vector3d> positions;
  std::size_t size() {
    std::lock_guard<std::mutex> lock(m);
    return stamps.size();
  }
};

// Ground truth relative to the first scan (the estimate's frame), looked up by stamp.
struct GroundTruth {
  arbor::Trajectory poses;
  Eigen::Isometry3d T0_inv;
  std::optional<Eigen::Vector3d> at(double stamp_s) const {
    for (std::size_t i = 0; i < poses.stamps_s.size(); ++i)
      if (std::abs(poses.stamps_s[i] - stamp_s) < 1e-3) return (T0_inv * poses.poses[i]).translation();
    return std::nullopt;
  }
};

// RMSE of `positions` against the ground truth at `stamps`; counts the pairs found.
double rmse_against(const GroundTruth& gt, const std::vector<double>& stamps,
                    const std::vector<Eigen::Vector3d>& positions, std::size_t& paired) {
  double sum = 0.0;
  paired = 0;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    const auto g = gt.at(stamps[i]);
    if (!g) continue;
    sum += (*g - positions[i]).squaredNorm();
    ++paired;
  }
  return paired ? std::sqrt(sum / static_cast<double>(paired)) : 1e9;
}

bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(100ms);
  }
  return true;
}

// Each odometry message's stamp and position into `received`.
ros::Subscriber subscribe_odometry(ros::NodeHandle& nh, const std::string& topic, Received& received) {
  return nh.subscribe<nav_msgs::Odometry>(topic, 2000, [&received](const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(received.m);
    received.stamps.push_back(m->header.stamp.toSec());
    received.positions.emplace_back(m->pose.pose.position.x, m->pose.pose.position.y,
                                    m->pose.pose.position.z);
  });
}

// Lets the node drain its queue: the count stops growing (or every scan is in).
void wait_until_drained(Received& received, std::size_t all) {
  std::size_t last = 0;
  wait_until(
      [&] {
        const std::size_t n = received.size();
        const bool settled = n == all || (n == last && n > 0);
        last = n;
        return settled;
      },
      30s);
}

}  // namespace

TEST(RosNode, FollowsABagPlayedOnATopicAndSavesOnRequestAndOnSigint) {
  const fs::path dir = arbor::test::scratch_dir("ros_node");
  const fs::path seq = dir / "seq", out = dir / "out", log = dir / "ros.log";
  const auto sim =
      arbor::test::run_command(arbor::test::arbor_binary() +
                               " simulate --route short --duration 20 --format bag --out " + seq.string());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const fs::path bag = seq / "scans.bag";
  ASSERT_TRUE(fs::exists(bag));
  GroundTruth gt{arbor::io::read_kitti_trajectory(seq / "poses.txt", seq / "times.txt"), {}};
  gt.T0_inv = gt.poses.poses.front().inverse();
  const std::size_t scans = gt.poses.poses.size();

  const int port = free_port();
  ASSERT_GT(port, 0);
  const std::string master = "http://127.0.0.1:" + std::to_string(port);
  setenv("ROS_MASTER_URI", master.c_str(), 1);
  setenv("ROS_HOME", (dir / "ros_home").c_str(), 1);
  setenv("ROS_LOG_DIR", (dir / "ros_log").c_str(), 1);
  arbor::test::ChildProcess core({"roscore", "-p", std::to_string(port)}, log.string());
  int argc = 0;
  ros::init(argc, nullptr, "arbor_node_test", ros::init_options::NoSigintHandler);
  ASSERT_TRUE(wait_until([] { return ros::master::check(); }, 60s)) << "roscore did not start, see " << log;

  {  // A bad parameter is one fatal line and exit code 2.
    arbor::test::ChildProcess bad({ARBOR_NODE_BINARY, "__name:=arbor_bad", "_mode:=nope"}, log.string());
    ASSERT_TRUE(bad.wait_for(30s));
    EXPECT_EQ(bad.exit_code(), 2);
    arbor::test::ChildProcess no_map({ARBOR_NODE_BINARY, "__name:=arbor_bad2", "_mode:=localize"},
                                     log.string());
    ASSERT_TRUE(no_map.wait_for(30s));
    EXPECT_EQ(no_map.exit_code(), 2) << "~mode localize without ~map_dir";
  }
  arbor::test::ChildProcess node(
      {ARBOR_NODE_BINARY, "__name:=arbor", "points:=/points", "_mode:=lego", "_min_loop_age_s:=5.0",
       "_output_dir:=" + out.string(), "_map_publish_period_s:=2.0"},
      log.string());
  Received odom;
  ros::NodeHandle nh;
  ros::Subscriber sub = subscribe_odometry(nh, "/arbor/odometry", odom);
  std::atomic<std::size_t> map_messages{0}, map_points{0}, path_poses{0};
  ros::Subscriber map_sub = nh.subscribe<sensor_msgs::PointCloud2>(
      "/arbor/map", 10, [&](const sensor_msgs::PointCloud2::ConstPtr& m) {
        ++map_messages;
        map_points = static_cast<std::size_t>(m->width) * m->height;
      });
  ros::Subscriber path_sub = nh.subscribe<nav_msgs::Path>(
      "/arbor/path", 10, [&](const nav_msgs::Path::ConstPtr& m) { path_poses = m->poses.size(); });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ASSERT_TRUE(ros::service::waitForService("/arbor/save", 30000)) << "the node did not come up, see " << log;
  ASSERT_TRUE(wait_until([&sub] { return sub.getNumPublishers() > 0; }, 10s));

  // --wait-for-subscribers: on a busy machine the node's connection can take longer than rosbag's
  // 0.2 s advertise delay, and the first scan would be published to nobody.
  arbor::test::ChildProcess play({"rosbag", "play", "-q", "--wait-for-subscribers", bag.string()},
                                 log.string());
  ASSERT_TRUE(play.wait_for(120s)) << "rosbag play did not finish";
  EXPECT_EQ(play.exit_code(), 0);
  wait_until_drained(odom, scans);

  std_srvs::Trigger save;
  ASSERT_TRUE(ros::service::call("/arbor/save", save));
  EXPECT_TRUE(save.response.success) << save.response.message;

  // Every scan became one odometry message, on the ground truth.
  std::size_t paired = 0;
  const double odom_rmse = rmse_against(gt, odom.stamps, odom.positions, paired);
  EXPECT_EQ(odom.size(), scans);
  EXPECT_EQ(paired, odom.size());
  EXPECT_LT(odom_rmse, 0.10) << "odometry topic RMSE against the ground truth";

  // The throttled map and the path were published along the way (the last path after ~save).
  EXPECT_GE(map_messages.load(), 2u);
  EXPECT_GT(map_points.load(), 10000u);
  EXPECT_TRUE(wait_until([&] { return path_poses.load() == scans; }, 5s)) << path_poses.load();

  // The saved trajectory and map.
  const arbor::Trajectory saved = arbor::io::read_tum_trajectory(out / "trajectory_tum.txt");
  EXPECT_EQ(saved.poses.size(), scans);
  std::vector<Eigen::Vector3d> saved_positions;
  for (const auto& T : saved.poses) saved_positions.push_back(T.translation());
  const double saved_rmse = rmse_against(gt, saved.stamps_s, saved_positions, paired);
  EXPECT_LT(saved_rmse, 0.10);
  arbor::PointCloud map = arbor::io::read_pcd(out / "map.pcd");
  ASSERT_GT(map.size(), 10000u);
  const Eigen::Isometry3f T0 = gt.poses.poses.front().cast<float>();
  for (auto& p : map.points) p = T0 * p;
  const auto world = arbor::io::read_ply(seq / "world.ply").points;
  const auto err = arbor::eval::map_to_surface_error(map.points, world);
  EXPECT_LT(err.mean_m, 0.35) << "map points to the true surfaces, mean";
  std::printf(
      "node: %zu of %zu scans, odometry topic RMSE %.3f m, saved trajectory RMSE %.3f m, map error %.3f m\n",
      odom.size(), scans, odom_rmse, saved_rmse, err.mean_m);

  // Loop closure ran beside the callbacks: loops were registered and accepted while the bag played,
  // and none of their outcomes came back within the callback of its own scan (a callback that
  // waited for its loop closure would have applied it there).
  const nlohmann::json stats = arbor::test::read_json(out / "node_stats.json");
  std::printf("node stats: %s\n", stats.dump().c_str());
  EXPECT_EQ(stats["scans"].get<std::size_t>(), scans);
  EXPECT_GE(stats["loops_registered"].get<std::size_t>(), 3u);
  EXPECT_GE(stats["loops_accepted"].get<std::size_t>(), 1u);
  EXPECT_EQ(stats["loops_applied_with_their_scan"].get<std::size_t>(), 0u);
  EXPECT_EQ(stats["loop_wait_ms"].get<double>(), 0.0);

  // SIGINT: the node saves once more and exits cleanly.
  fs::remove(out / "map.pcd");
  fs::remove(out / "trajectory_tum.txt");
  node.stop(SIGINT, 30s);
  EXPECT_EQ(node.exit_code(), 0);
  EXPECT_TRUE(fs::exists(out / "map.pcd"));
  EXPECT_TRUE(fs::exists(out / "trajectory_tum.txt"));

  // ~save also wrote a map bundle: a second node localises in it (~mode localize, no initial pose)
  // while the bag plays again, and publishes odometry in the map frame only while tracking.
  ASSERT_TRUE(fs::exists(out / "map" / "manifest.json"));
  const fs::path out_loc = dir / "out_localize";
  arbor::test::ChildProcess loc({ARBOR_NODE_BINARY, "__name:=arbor_loc", "points:=/points", "_mode:=localize",
                                 "_map_dir:=" + (out / "map").string(), "_output_dir:=" + out_loc.string()},
                                log.string());
  Received loc_odom;
  ros::Subscriber loc_sub = subscribe_odometry(nh, "/arbor_loc/odometry", loc_odom);
  ASSERT_TRUE(ros::service::waitForService("/arbor_loc/save", 60000))
      << "the localiser did not come up, see " << log;
  ASSERT_TRUE(wait_until([&loc_sub] { return loc_sub.getNumPublishers() > 0; }, 10s));
  arbor::test::ChildProcess replay({"rosbag", "play", "-q", "--wait-for-subscribers", bag.string()},
                                   log.string());
  ASSERT_TRUE(replay.wait_for(120s)) << "rosbag play did not finish";
  wait_until_drained(loc_odom, scans);
  std_srvs::Trigger save_loc;
  ASSERT_TRUE(ros::service::call("/arbor_loc/save", save_loc));
  EXPECT_TRUE(save_loc.response.success) << save_loc.response.message;
  const double loc_rmse = rmse_against(gt, loc_odom.stamps, loc_odom.positions, paired);
  EXPECT_EQ(paired, loc_odom.size());
  EXPECT_GE(loc_odom.size(), scans * 8 / 10) << "tracked scans";
  EXPECT_LT(loc_rmse, 0.10) << "localised odometry RMSE in the map frame";
  const nlohmann::json loc_stats = arbor::test::read_json(out_loc / "node_stats.json");
  EXPECT_EQ(loc_stats["tracking"].get<std::size_t>(), loc_odom.size());
  EXPECT_GE(loc_stats["fixes"].get<std::size_t>(), 1u);
  std::printf("localiser node: %zu of %zu scans tracked, RMSE %.3f m in the map frame\n", loc_odom.size(),
              scans, loc_rmse);
  loc.stop(SIGINT, 30s);
  EXPECT_EQ(loc.exit_code(), 0);
  spinner.stop();
  ros::shutdown();
  core.stop(SIGINT, 10s);
  fs::remove_all(dir);
}
