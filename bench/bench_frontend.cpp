// The whole LiDAR front end (LidarFrontend::process: deskew, projection, ground, segmentation,
// features, odometry, mapping), ms per frame, broken down per stage from FrontendResult::timings.
//
// BM_Frontend runs a fresh front end over whole sequences in every iteration, on 1 thread (a TBB
// global_control cap plus serial stage configs) and on all threads (the default configs):
//  - kitti hdl-64e: the first 10 scans of KITTI sequences 00, 05 and 07, read once, run in turn;
//  - vineyard os1-64: 100 consecutive OS1-64 scans of the default vineyard on the default
//    (serpentine) route from t = 60 s, simulated once (the scans `arbor simulate` writes there).
// The first frame of every sequence is left out of the figures (it has no odometry and nothing to
// map against). Counters, ms per frame over all frames of all iterations: <stage>_avg (mean) and
// <stage>_med (median) for deskew, proj, ground, seg, feat, odom, map and total; frames is the
// number of frames behind them, warn the front end's warnings per iteration.
//
// BM_FrontendMemory: the front end on a longer run, 1,500 vineyard scans (150 s of the same route
// from t = 0; ARBOR_BENCH_MEMORY_SCANS overrides the count), each simulated, processed and dropped,
// so that only the front end's own state accumulates. Every 100 scans it samples the process RSS
// and the local map (keyframes, edge and surf points of its trees); the table goes to stderr and
// rss_first_mib, rss_last_mib, map_points_max, keyframes_max summarise it: a bounded front end keeps
// the last two flat once the map window is full, however long the route.
//
// Run: build/bench/bench_frontend --benchmark_counters_tabular=true
// Quick memory check: ARBOR_BENCH_MEMORY_SCANS=300 build/bench/bench_frontend --benchmark_filter=Memory
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "arbor/frontend/lidar_frontend.hpp"
#include "arbor/io/scan_sequence.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"

namespace {

namespace af = arbor::frontend;
namespace as = arbor::sim;

using Sequence = std::vector<arbor::PointCloud>;

struct Input {
  std::string name;    ///< the row label's first half
  std::string sensor;  ///< af::sensor_preset name
  std::vector<Sequence> sequences;
};

// The default vineyard, route and sensor with `arbor simulate`'s default seed, so scan i here is
// the scan i that `arbor simulate --scene vineyard` writes. Never moved: the path and the simulator
// refer to the scene.
struct Vineyard {
  static constexpr std::uint64_t kSeed = 1;
  as::Scene scene = as::build_scene(as::scene_preset("vineyard"));
  as::RouteConfig route;
  as::RobotPath path{as::route_waypoints(route.kind, scene.layout), route, scene.world.terrain(), kSeed};
  as::ScanSimulator simulator{scene.world, as::lidar_preset("os1-64"), as::ScanSimConfig{kSeed, 0}};

  arbor::PointCloud scan(std::size_t i) const {
    const double t = static_cast<double>(i) * simulator.model().scan_period_s();
    return simulator.simulate(path, t, i);
  }
};

const Vineyard& vineyard_sim() {
  static const Vineyard v;
  return v;
}

const Input& kitti() {
  static const Input in = [] {
    Input k{"kitti hdl-64e", "hdl-64e", {}};
    for (const char* id : {"00", "05", "07"}) {
      const arbor::io::ScanSequence files(std::string(ARBOR_DATA_DIR) + "/kitti/sequences/" + id);
      Sequence& seq = k.sequences.emplace_back();
      for (std::size_t i = 0; i < files.size(); ++i) seq.push_back(files.read(i));
    }
    return k;
  }();
  return in;
}

const Input& vineyard() {
  static const Input in = [] {
    constexpr std::size_t kFirst = 600, kScans = 100;  // t = 60 s at 10 Hz: in the first alley
    Input v{"vineyard os1-64", "os1-64", {Sequence{}}};
    for (std::size_t i = kFirst; i < kFirst + kScans; ++i) v.sequences[0].push_back(vineyard_sim().scan(i));
    return v;
  }();
  return in;
}

af::LidarFrontendConfig frontend_config(const std::string& sensor, bool one_thread) {
  af::LidarFrontendConfig config;
  config.sensor = af::sensor_preset(sensor);
  if (one_thread) {
    config.projection.threads = 1;
    config.odometry.threads = 1;
    config.features.threads = 1;
  }
  return config;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

struct Stage {
  const char* counter;
  double (*ms)(const af::FrontendTimings&);
};

// In pipeline order; Google Benchmark prints counters sorted by name, so _avg and _med pair up.
const Stage kStages[] = {
    {"deskew", [](const af::FrontendTimings& t) { return t.deskew_ms; }},
    {"proj", [](const af::FrontendTimings& t) { return t.projection_ms; }},
    {"ground", [](const af::FrontendTimings& t) { return t.ground_ms; }},
    {"seg", [](const af::FrontendTimings& t) { return t.segmentation_ms; }},
    {"feat", [](const af::FrontendTimings& t) { return t.features_ms; }},
    {"odom", [](const af::FrontendTimings& t) { return t.odometry_ms; }},
    {"map", [](const af::FrontendTimings& t) { return t.mapping_ms; }},
    {"total", [](const af::FrontendTimings& t) { return t.total_ms(); }},
};

void set_stage_counters(benchmark::State& state, const std::vector<af::FrontendTimings>& frames) {
  for (const Stage& stage : kStages) {
    std::vector<double> ms;
    ms.reserve(frames.size());
    for (const auto& f : frames) ms.push_back(stage.ms(f));
    state.counters[std::string(stage.counter) + "_avg"] = mean(ms);
    state.counters[std::string(stage.counter) + "_med"] = median(ms);
  }
  state.counters["frames"] = static_cast<double>(frames.size());
}

// Args: {input (0 = KITTI, 1 = vineyard), threads (1 = one, 0 = all)}.
void BM_Frontend(benchmark::State& state) {
  const Input& in = state.range(0) == 0 ? kitti() : vineyard();  // loaded before any thread cap
  const bool one_thread = state.range(1) == 1;
  // The cap covers the stages' own task arenas too; the serial configs skip making them at all.
  std::unique_ptr<tbb::global_control> cap;
  if (one_thread)
    cap = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, 1);
  const af::LidarFrontendConfig config = frontend_config(in.sensor, one_thread);

  std::vector<af::FrontendTimings> frames;
  std::size_t warnings = 0;
  for (auto _ : state) {
    for (const Sequence& seq : in.sequences) {
      af::LidarFrontend frontend(config);
      for (std::size_t i = 0; i < seq.size(); ++i) {
        const af::FrontendResult r = frontend.process(seq[i]);
        warnings += r.warnings.size();
        if (i > 0) frames.push_back(r.timings);
      }
    }
  }
  set_stage_counters(state, frames);
  state.counters["warn"] =
      benchmark::Counter(static_cast<double>(warnings), benchmark::Counter::kAvgIterations);
  state.SetLabel(in.name + (one_thread ? ", 1 thread" : ", all threads"));
}

// Both thread settings of one input; the iteration count is per registration, hence one each.
template <int kInput, int kIterations>
void frontend_rows(benchmark::internal::Benchmark* b) {
  b->Args({kInput, 1})
      ->Args({kInput, 0})
      ->Iterations(kIterations)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}
BENCHMARK(BM_Frontend)->Apply(frontend_rows<0, 3>);  // KITTI: 30 scans an iteration
BENCHMARK(BM_Frontend)->Apply(frontend_rows<1, 1>);  // vineyard: 100 scans

constexpr std::size_t kMemoryScans = 1500;
constexpr std::size_t kMemoryEvery = 100;

std::size_t memory_scans() {
  const char* env = std::getenv("ARBOR_BENCH_MEMORY_SCANS");
  if (env == nullptr) return kMemoryScans;
  errno = 0;
  char* end = nullptr;
  const unsigned long long n = std::strtoull(env, &end, 10);
  if (!std::isdigit(static_cast<unsigned char>(env[0])) || *end != '\0' || errno != 0 || n == 0)
    throw std::invalid_argument(
        std::string("ARBOR_BENCH_MEMORY_SCANS: expected a positive scan count, got '") + env + "'");
  return static_cast<std::size_t>(n);
}

double rss_mib() {
  std::ifstream statm("/proc/self/statm");
  std::size_t total_pages = 0, resident_pages = 0;
  if (!(statm >> total_pages >> resident_pages))
    throw std::runtime_error("/proc/self/statm: expected the total and resident page counts");
  return static_cast<double>(resident_pages) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

struct MemorySample {
  std::size_t scans = 0;
  double rss_mib = 0.0;
  std::size_t keyframes = 0, edge_points = 0, surf_points = 0;
};

MemorySample sample_memory(std::size_t scans, const af::LidarFrontend& frontend) {
  const af::LocalMap& map = frontend.mapping().local_map();
  return {scans, rss_mib(), map.num_keyframes(), map.edge_tree().size(), map.surf_tree().size()};
}

void print_memory_table(const std::vector<MemorySample>& rows) {
  std::fprintf(stderr, "%8s %9s %9s %11s %11s\n", "scans", "rss_mib", "keyframes", "map_edges", "map_surfs");
  for (const MemorySample& r : rows)
    std::fprintf(stderr, "%8zu %9.1f %9zu %11zu %11zu\n", r.scans, r.rss_mib, r.keyframes, r.edge_points,
                 r.surf_points);
}

void set_memory_counters(benchmark::State& state, const std::vector<MemorySample>& rows) {
  std::size_t points_max = 0, keyframes_max = 0;
  for (const MemorySample& r : rows) {
    points_max = std::max(points_max, r.edge_points + r.surf_points);
    keyframes_max = std::max(keyframes_max, r.keyframes);
  }
  state.counters["rss_first_mib"] = rows.empty() ? 0.0 : rows.front().rss_mib;
  state.counters["rss_last_mib"] = rows.empty() ? 0.0 : rows.back().rss_mib;
  state.counters["map_points_max"] = static_cast<double>(points_max);
  state.counters["keyframes_max"] = static_cast<double>(keyframes_max);
}

void BM_FrontendMemory(benchmark::State& state) {
  std::size_t scans = 0;
  try {
    scans = memory_scans();
    rss_mib();  // fail before the long run when statm cannot be read
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const Vineyard& sim = vineyard_sim();
  const af::LidarFrontendConfig config = frontend_config("os1-64", false);
  std::vector<MemorySample> rows;
  double frontend_ms = 0.0;
  for (auto _ : state) {
    rows.clear();
    af::LidarFrontend frontend(config);
    for (std::size_t i = 0; i < scans; ++i) {
      frontend_ms += frontend.process(sim.scan(i)).timings.total_ms();
      if ((i + 1) % kMemoryEvery == 0 || i + 1 == scans) rows.push_back(sample_memory(i + 1, frontend));
    }
  }
  print_memory_table(rows);
  set_memory_counters(state, rows);
  // The front end's share of the wall time (the rest is simulation), ms per scan.
  state.counters["total_avg"] =
      benchmark::Counter(frontend_ms / static_cast<double>(scans), benchmark::Counter::kAvgIterations);
  state.SetLabel("vineyard os1-64, all threads, " + std::to_string(scans) + " scans");
}

BENCHMARK(BM_FrontendMemory)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
