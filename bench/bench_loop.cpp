// Speed of Scan Context loop detection: building a descriptor from a real KITTI scan and from a
// simulated OS1-64 vineyard scan, and the two-stage query (ring-key KD-tree, then the column
// distance around the sector-key shift for the 10 candidates) against a database of 1,000 and
// 5,000 keyframes (the target: at most 2 ms per query at 5,000). The database descriptors
// are random (the search cost depends on their count and size, not on what they show); every query
// is a real search over all of them, the most recent 50 excluded.
// Run: build/bench/bench_loop
#include <benchmark/benchmark.h>

#include <random>
#include <string>

#include "arbor/io/kitti_bin.hpp"
#include "arbor/loop/scan_context.hpp"
#include "arbor/loop/scan_context_database.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"

namespace {

namespace al = arbor::loop;

void BM_DescriptorKitti(benchmark::State& state) {
  const auto cloud =
      arbor::io::read_kitti_bin(std::string(ARBOR_DATA_DIR) + "/kitti/sequences/05/velodyne/000000.bin");
  al::ScanContextConfig c;
  c.max_range_m = 80.0;  // Scan Context's road setting
  c.sensor_height_m = 1.73;
  for (auto _ : state) benchmark::DoNotOptimize(al::make_scan_context(cloud.points, c));
  state.counters["points"] = static_cast<double>(cloud.size());
}

void BM_DescriptorVineyard(benchmark::State& state) {
  const arbor::sim::Scene scene = arbor::sim::build_scene(arbor::sim::scene_preset("vineyard"));
  arbor::sim::RouteConfig route;
  const arbor::sim::RobotPath path(arbor::sim::route_waypoints(route.kind, scene.layout), route,
                                   scene.world.terrain(), 1);
  const arbor::sim::ScanSimulator simulator(scene.world, arbor::sim::lidar_preset("os1-64"), {});
  const auto cloud = simulator.simulate(path, 60.0, 600);
  const al::ScanContextConfig c;
  for (auto _ : state) benchmark::DoNotOptimize(al::make_scan_context(cloud.points, c));
  state.counters["points"] = static_cast<double>(cloud.size());
}

void BM_Query(benchmark::State& state) {
  const auto keyframes = static_cast<std::size_t>(state.range(0));
  al::ScanContextDatabase db;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 3.0f);
  for (std::size_t i = 0; i < keyframes; ++i) {
    al::ScanContext sc;
    sc.descriptor = Eigen::MatrixXf::NullaryExpr(20, 60, [&] { return u(rng); });
    sc.ring_key = sc.descriptor.rowwise().mean();
    sc.sector_key = sc.descriptor.colwise().mean().transpose();
    db.add(std::move(sc), static_cast<double>(i));  // one keyframe per second
  }
  std::size_t id = keyframes - 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(db.best_match(id));
    id = id == keyframes / 2 ? keyframes - 1 : id - 1;  // queries over the newer half
  }
  state.SetLabel(std::to_string(keyframes) + " keyframes");
}

}  // namespace

BENCHMARK(BM_DescriptorKitti)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DescriptorVineyard)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Query)->Arg(1000)->Arg(5000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
