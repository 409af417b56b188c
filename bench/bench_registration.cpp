// Registration against PCL: our NDT, ICP (point-to-point and point-to-plane) and NDT-ICP next to
// PCL's pcl::NormalDistributionsTransform, pcl::IterativeClosestPoint and PCL NDT then PCL ICP, on
// the same pairs from the same initial guesses. A plain main() that prints one table per pair (no
// Google Benchmark: the timings are medians over the perturbed runs themselves).
//
// Pairs: the real 32-ring pair of shared/data/registration (reference T_target_source.txt), KITTI 05
// scans 0 -> 3 (reference: the ground truth in the LiDAR frame), and two simulated OS1-64 vineyard
// pairs in one alley: 1.5 m and 5 deg apart, and 2 m apart facing the other way (yaw + 180 deg).
// Every cloud is reduced by arbor::voxel_centroids at one leaf (printed) before any method sees it.
//
// Guesses: 50 per pair (ARBOR_BENCH_GUESSES overrides it), half in each of two bands: the reference
// moved along a random direction and turned about a random axis by magnitudes drawn uniformly
// within the band, from a fixed seed, so every method starts from the same guesses:
//   small: 0 - 0.5 m and 0 - 5 deg;   large: 0.5 - 2 m and 5 - 15 deg.
// Per pair, method and band: the success rate (error below 0.1 m and 1 deg against the reference),
// and medians over the runs of the time of one whole alignment (target preparation included), the
// iterations (all stages) and the rotation and translation errors. Ours runs with all threads and
// again capped at 1 thread (tbb::global_control plus threads = 1; the result must not change), since
// PCL's NDT and ICP are single-threaded. Then, per pair, the speed ratio PCL / ours for NDT, ICP
// (point-to-point) and NDT-ICP (from the mean of the two bands' median times), and the issue's
// targets: ours at least 5x faster than PCL at 1 thread at equal or better accuracy (at least PCL's
// success in both bands, small-band median errors within 0.02 deg and 5 mm of PCL's), and NDT-ICP's
// large-band success at least ICP's (point-to-point) and NDT's.
//
// PCL gets our parameters: NDT resolution, step size (max_step), outlier ratio, minimum points per
// cube and iterations, and our step epsilon as its translation (squared, PCL's unit) and rotation
// (cosine) epsilons; ICP the correspondence distance, iterations, step epsilon likewise, and our mean
// distance epsilon as its Euclidean fitness epsilon (PCL: relative change of the mean squared
// distance). PCL NDT-ICP mirrors ours with NdtIcpConfig's own NDT and ICP parameters: the clouds
// reduced to ndt_leaf_m (timed), one PCL NDT per stage resolution, coarsest first, then PCL ICP on
// the clouds as given, from the guess only (a note is printed if ours tries further starts).
//
// Run: build/bench/bench_registration   (about 18 min on 2 cores: PCL's 0.4-4 s per alignment is
//      most of it; ours is 20-300 ms)
// Quick run: ARBOR_BENCH_GUESSES=10 build/bench/bench_registration   (5 guesses per band, ~4 min)
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "arbor/core/voxel_grid.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/kitti_bin.hpp"
#include "arbor/io/kitti_calib.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/registration/icp.hpp"
#include "arbor/registration/ndt.hpp"
#include "arbor/registration/ndt_icp.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"

#ifdef ARBOR_HAVE_PCL
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>
#endif

namespace {

namespace ar = arbor::registration;
namespace fs = std::filesystem;
using Cloud = std::vector<Eigen::Vector3f>;

constexpr double kLeafM = 0.25;
constexpr double kSuccessTransM = 0.1;
constexpr double kSuccessRotDeg = 1.0;
constexpr std::uint64_t kSeed = 20240917;
constexpr double kDegToRad = M_PI / 180.0;

struct Pair {
  std::string name;
  Cloud source, target;
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();  ///< the reference
};

// ---- pairs ---------------------------------------------------------------------------------------

fs::path data_dir() {
  const char* env = std::getenv("ARBOR_DATA_DIR");
  return env != nullptr ? fs::path(env) : fs::path(ARBOR_DATA_DIR);
}

// A 4x4 matrix, 16 numbers in rows; the rotation is projected back onto SO(3) because the file
// keeps six digits.
Eigen::Isometry3d read_matrix4(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw arbor::io::FileError(file, "", "cannot open");
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) {
    if (!(in >> M(i / 4, i % 4)) || !std::isfinite(M(i / 4, i % 4)))
      throw arbor::io::FormatError(file, arbor::io::at_line(static_cast<std::size_t>(i / 4 + 1)),
                                   "expected 16 finite numbers, a 4x4 matrix in rows");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(Eigen::Matrix3d(M.topLeftCorner<3, 3>())).normalized().toRotationMatrix();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

Pair real_pair() {
  const fs::path dir = data_dir() / "registration";
  return {"real 32-ring pair", arbor::voxel_centroids(arbor::io::read_ply(dir / "source.ply").points, kLeafM),
          arbor::voxel_centroids(arbor::io::read_ply(dir / "target.ply").points, kLeafM),
          read_matrix4(dir / "T_target_source.txt")};
}

Pair kitti_pair(int target_frame, int source_frame) {
  const fs::path seq = data_dir() / "kitti" / "sequences" / "05";
  const arbor::Trajectory gt = arbor::io::camera_poses_to_lidar(
      arbor::io::read_kitti_trajectory(data_dir() / "kitti" / "poses" / "05.txt"),
      arbor::io::read_kitti_calib_tr(seq / "calib.txt"));
  auto scan = [&](int k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.bin", k);
    return arbor::voxel_centroids(arbor::io::read_kitti_bin(seq / "velodyne" / name).points, kLeafM);
  };
  const auto pose = [&](int k) { return gt.poses.at(static_cast<std::size_t>(k)); };
  return {"KITTI 05 " + std::to_string(target_frame) + " <- " + std::to_string(source_frame),
          scan(source_frame), scan(target_frame), pose(target_frame).inverse() * pose(source_frame)};
}

// The sensor 1 m above the ground in `alley` at `y_m` along it, heading `yaw_rad` from +y.
Eigen::Isometry3d alley_pose(const arbor::sim::Scene& scene, std::size_t alley, double y_m, double yaw_rad) {
  const double x = scene.layout.alley_x_m().at(alley);
  const float ground = scene.world.terrain().height(static_cast<float>(x), static_cast<float>(y_m));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2 + yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y_m, static_cast<double>(ground) + 1.0);
  return T;
}

std::vector<Pair> vineyard_pairs() {
  const arbor::sim::Scene scene = arbor::sim::build_scene(arbor::sim::scene_preset("vineyard"));
  const arbor::sim::ScanSimulator simulator(scene.world, arbor::sim::lidar_preset("os1-64"), {});
  auto pair = [&](const std::string& name, const Eigen::Isometry3d& T_world_target,
                  const Eigen::Isometry3d& T_world_source) {
    return Pair{name, arbor::voxel_centroids(simulator.simulate_at(T_world_source, 0.0, 2).points, kLeafM),
                arbor::voxel_centroids(simulator.simulate_at(T_world_target, 0.0, 1).points, kLeafM),
                T_world_target.inverse() * T_world_source};
  };
  const Eigen::Isometry3d target = alley_pose(scene, 10, 60.0, 0.0);
  return {pair("vineyard 1.5 m, 5 deg", target, alley_pose(scene, 10, 61.5, 5.0 * kDegToRad)),
          pair("vineyard reverse 2 m, 180 deg", target, alley_pose(scene, 10, 62.0, M_PI))};
}

// ---- guesses -------------------------------------------------------------------------------------

struct Band {
  const char* name;
  double min_m, max_m, min_deg, max_deg;
};
const Band kBands[] = {{"small", 0.0, 0.5, 0.0, 5.0}, {"large", 0.5, 2.0, 5.0, 15.0}};

std::size_t guesses_per_pair() {
  const char* env = std::getenv("ARBOR_BENCH_GUESSES");
  if (env == nullptr) return 50;
  errno = 0;
  char* end = nullptr;
  const unsigned long long n = std::strtoull(env, &end, 10);
  if (!std::isdigit(static_cast<unsigned char>(env[0])) || *end != '\0' || errno != 0 || n < 2)
    throw std::invalid_argument(
        std::string("ARBOR_BENCH_GUESSES: expected a count of at least 2 (one per band), got '") + env + "'");
  return static_cast<std::size_t>(n);
}

// splitmix64: the same draws with every standard library (std:: distributions are not portable).
struct Rng {
  std::uint64_t state;
  double uniform() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
  Eigen::Vector3d unit_vector() {
    const double z = 2.0 * uniform() - 1.0;
    const double phi = 2.0 * M_PI * uniform();
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
};

std::vector<Eigen::Isometry3d> guesses(const Eigen::Isometry3d& reference, const Band& band, std::size_t n,
                                       std::uint64_t seed) {
  Rng rng{seed};
  std::vector<Eigen::Isometry3d> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double trans_m = band.min_m + (band.max_m - band.min_m) * rng.uniform();
    const double rot_deg = band.min_deg + (band.max_deg - band.min_deg) * rng.uniform();
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    D.translation() = rng.unit_vector() * trans_m;
    D.linear() = Eigen::AngleAxisd(rot_deg * kDegToRad, rng.unit_vector()).toRotationMatrix();
    out.push_back(reference * D);
  }
  return out;
}

// ---- methods -------------------------------------------------------------------------------------

struct Run {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  int iterations = 0;
};
enum class Family { Ndt, Icp, NdtIcp, Other };
struct Method {
  std::string name;
  Family family;
  bool ours;  ///< threaded: run with all threads and with 1
  std::function<Run(const Eigen::Isometry3d& guess, int threads)> align;
};

// One set of parameters for both libraries.
ar::NdtConfig ndt_config() { return {}; }
ar::IcpConfig icp_config(ar::IcpMethod method) {
  ar::IcpConfig c;
  c.method = method;
  return c;
}
ar::NdtIcpConfig ndt_icp_config() { return {}; }

Run run_of(const ar::RegistrationResult& r) { return {r.T_target_source, r.iterations}; }

std::vector<Method> our_methods(const Pair& p) {
  std::vector<Method> m;
  m.push_back({"ours NDT", Family::Ndt, true, [&p](const Eigen::Isometry3d& guess, int threads) {
                 ar::NdtConfig c = ndt_config();
                 c.threads = threads;
                 return run_of(ar::ndt_align(p.source, p.target, guess, c));
               }});
  const std::pair<const char*, ar::IcpMethod> icps[] = {{"ours ICP pt-pt", ar::IcpMethod::PointToPoint},
                                                        {"ours ICP pt-plane", ar::IcpMethod::PointToPlane}};
  for (const auto& [name, method] : icps)
    m.push_back({name, method == ar::IcpMethod::PointToPoint ? Family::Icp : Family::Other, true,
                 [&p, method = method](const Eigen::Isometry3d& guess, int threads) {
                   ar::IcpConfig c = icp_config(method);
                   c.threads = threads;
                   return run_of(ar::icp_align(p.source, p.target, guess, c));
                 }});
  m.push_back({"ours NDT-ICP", Family::NdtIcp, true, [&p](const Eigen::Isometry3d& guess, int threads) {
                 ar::NdtIcpConfig c = ndt_icp_config();
                 c.ndt.threads = threads;
                 c.icp.threads = threads;
                 return run_of(ar::ndt_icp_align(p.source, p.target, guess, c));
               }});
  return m;
}

#ifdef ARBOR_HAVE_PCL
using PclCloud = pcl::PointCloud<pcl::PointXYZ>;

PclCloud::Ptr to_pcl(const Cloud& points) {
  PclCloud::Ptr out(new PclCloud);
  out->reserve(points.size());
  for (const Eigen::Vector3f& q : points) out->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  return out;
}

// PCL keeps the ICP iteration count protected.
class PclIcp : public pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
 public:
  int iterations() const { return nr_iterations_; }
};

// The PCL stages update `run` in place: its transform is the guess in and the result out, and
// their iterations add up.
void pcl_ndt(const PclCloud::Ptr& source, const PclCloud::Ptr& target, const ar::NdtConfig& c,
             double resolution_m, Run& run) {
  pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
  ndt.setResolution(static_cast<float>(resolution_m));
  ndt.setMinPointPerVoxel(c.min_points_per_cell);
  ndt.setStepSize(c.max_step);
  ndt.setOulierRatio(c.outlier_ratio);
  ndt.setMaximumIterations(c.max_iterations);
  ndt.setTransformationEpsilon(c.step_epsilon * c.step_epsilon);
  ndt.setTransformationRotationEpsilon(std::cos(c.step_epsilon));
  ndt.setInputTarget(target);
  ndt.setInputSource(source);
  PclCloud aligned;
  ndt.align(aligned, run.T_target_source.matrix().cast<float>());
  run.T_target_source = Eigen::Isometry3d(ndt.getFinalTransformation().cast<double>());
  run.iterations += ndt.getFinalNumIteration();
}

void pcl_icp(const PclCloud::Ptr& source, const PclCloud::Ptr& target, const ar::IcpConfig& c, Run& run) {
  PclIcp icp;
  icp.setMaxCorrespondenceDistance(c.max_correspondence_distance_m);
  icp.setMaximumIterations(c.max_iterations);
  icp.setTransformationEpsilon(c.step_epsilon * c.step_epsilon);
  icp.setTransformationRotationEpsilon(std::cos(c.step_epsilon));
  icp.setEuclideanFitnessEpsilon(c.mean_distance_epsilon_m);
  icp.setInputTarget(target);
  icp.setInputSource(source);
  PclCloud aligned;
  icp.align(aligned, run.T_target_source.matrix().cast<float>());
  run.T_target_source = Eigen::Isometry3d(icp.getFinalTransformation().cast<double>());
  run.iterations += icp.iterations();
}

// PCL's clouds are made once per pair, outside the timing: ours gets its vectors as they are.
std::vector<Method> pcl_methods(const Pair& p) {
  const PclCloud::Ptr source = to_pcl(p.source), target = to_pcl(p.target);
  std::vector<Method> m;
  m.push_back({"PCL NDT", Family::Ndt, false, [=](const Eigen::Isometry3d& guess, int) {
                 Run run{guess, 0};
                 pcl_ndt(source, target, ndt_config(), ndt_config().resolution_m, run);
                 return run;
               }});
  m.push_back({"PCL ICP", Family::Icp, false, [=](const Eigen::Isometry3d& guess, int) {
                 Run run{guess, 0};
                 pcl_icp(source, target, icp_config(ar::IcpMethod::PointToPoint), run);
                 return run;
               }});
  m.push_back({"PCL NDT+ICP", Family::NdtIcp, false, [=, &p](const Eigen::Isometry3d& guess, int) {
                 const ar::NdtIcpConfig c = ndt_icp_config();
                 const PclCloud::Ptr coarse_source = to_pcl(arbor::voxel_centroids(p.source, c.ndt_leaf_m));
                 const PclCloud::Ptr coarse_target = to_pcl(arbor::voxel_centroids(p.target, c.ndt_leaf_m));
                 Run run{guess, 0};
                 for (const double resolution_m : c.ndt.coarse_resolutions_m)
                   pcl_ndt(coarse_source, coarse_target, c.ndt, resolution_m, run);
                 pcl_ndt(coarse_source, coarse_target, c.ndt, c.ndt.resolution_m, run);
                 pcl_icp(source, target, c.icp, run);
                 return run;
               }});
  return m;
}
#endif

// ---- measuring -----------------------------------------------------------------------------------

struct Error {
  double rot_deg, trans_m;
};
Error pose_error(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& reference) {
  const Eigen::Isometry3d E = reference.inverse() * estimate;
  return {Eigen::AngleAxisd(E.linear()).angle() / kDegToRad, E.translation().norm()};
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

struct Stats {
  double success = 0.0;  ///< share of the runs, 0-1
  double ms_all = 0.0, ms_one = 0.0, iterations = 0.0, rot_deg = 0.0, trans_m = 0.0;
  std::size_t thread_mismatches = 0;  ///< runs whose 1-thread result differs from the all-thread one
};

double time_ms(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

Stats measure(const Method& m, const std::vector<Eigen::Isometry3d>& starts, const Eigen::Isometry3d& ref) {
  std::vector<Run> runs(starts.size());
  std::vector<double> ms_all, ms_one, iterations, rot, trans;
  for (std::size_t i = 0; i < starts.size(); ++i)
    ms_all.push_back(time_ms([&] { runs[i] = m.align(starts[i], 0); }));
  Stats s;
  if (m.ours) {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    for (std::size_t i = 0; i < starts.size(); ++i) {
      Run serial;
      ms_one.push_back(time_ms([&] { serial = m.align(starts[i], 1); }));
      if (!serial.T_target_source.matrix().isApprox(runs[i].T_target_source.matrix(), 1e-9))
        ++s.thread_mismatches;
    }
  } else {
    ms_one = ms_all;  // single-threaded: one measurement
  }
  for (const Run& r : runs) {
    const Error e = pose_error(r.T_target_source, ref);
    rot.push_back(e.rot_deg);
    trans.push_back(e.trans_m);
    iterations.push_back(r.iterations);
    if (e.rot_deg < kSuccessRotDeg && e.trans_m < kSuccessTransM) s.success += 1.0;
  }
  s.success /= static_cast<double>(starts.size());
  s.ms_all = median(ms_all);
  s.ms_one = median(ms_one);
  s.iterations = median(iterations);
  s.rot_deg = median(rot);
  s.trans_m = median(trans);
  return s;
}

// ---- the table -----------------------------------------------------------------------------------

struct Row {
  const Method* method;
  Stats band[2];
};

const Row* find_row(const std::vector<Row>& rows, Family family, bool ours) {
  for (const Row& r : rows)
    if (r.method->family == family && r.method->ours == ours) return &r;
  return nullptr;
}

// Equal or better: at least PCL's success in both bands, and small-band median errors within
// 0.02 deg / 5 mm of PCL's (the noise of a median over the guesses).
bool as_accurate(const Row& ours, const Row& pcl) {
  const Stats &o = ours.band[0], &q = pcl.band[0];
  return ours.band[0].success >= pcl.band[0].success && ours.band[1].success >= pcl.band[1].success &&
         o.rot_deg <= q.rot_deg + 0.02 && o.trans_m <= q.trans_m + 0.005;
}

void print_targets(const std::vector<Row>& rows) {
  const std::pair<Family, const char*> families[] = {
      {Family::Ndt, "NDT"}, {Family::Icp, "ICP pt-pt"}, {Family::NdtIcp, "NDT-ICP"}};
  for (const auto& [family, label] : families) {
    const Row *ours = find_row(rows, family, true), *pcl = find_row(rows, family, false);
    if (ours == nullptr || pcl == nullptr) continue;
    const double ms_pcl = 0.5 * (pcl->band[0].ms_one + pcl->band[1].ms_one);
    const double all = ms_pcl / (0.5 * (ours->band[0].ms_all + ours->band[1].ms_all));
    const double one = ms_pcl / (0.5 * (ours->band[0].ms_one + ours->band[1].ms_one));
    const bool accurate = as_accurate(*ours, *pcl);
    std::printf("  speed PCL/ours %-9s  %6.1fx all threads  %6.1fx 1 thread   accuracy %-17s  target %s\n",
                label, all, one, accurate ? "equal or better" : "WORSE",
                one >= 5.0 && accurate ? "met" : "MISSED");
  }
  const Row *fused = find_row(rows, Family::NdtIcp, true), *ndt = find_row(rows, Family::Ndt, true),
            *icp = find_row(rows, Family::Icp, true);
  const double s = fused->band[1].success;
  std::printf("  large-band success: NDT-ICP %.0f %%, NDT %.0f %%, ICP %.0f %%   target (>= both) %s\n",
              100 * s, 100 * ndt->band[1].success, 100 * icp->band[1].success,
              s >= ndt->band[1].success && s >= icp->band[1].success ? "met" : "MISSED");
}

void print_pair(const Pair& p, const std::vector<Row>& rows) {
  const Error motion = pose_error(p.T_target_source, Eigen::Isometry3d::Identity());
  std::printf("\n%s: source %zu, target %zu points; reference motion %.2f m, %.1f deg\n", p.name.c_str(),
              p.source.size(), p.target.size(), motion.trans_m, motion.rot_deg);
  std::printf("  %-18s %-5s %6s %9s %9s %6s %8s %8s\n", "method", "band", "succ%", "ms(all)", "ms(1thr)",
              "iters", "rot deg", "trans m");
  for (const Row& r : rows)
    for (int b = 0; b < 2; ++b) {
      const Stats& s = r.band[b];
      std::printf("  %-18s %-5s %6.0f %9.1f %9.1f %6.0f %8.3f %8.3f%s\n", r.method->name.c_str(),
                  kBands[b].name, 100.0 * s.success, s.ms_all, s.ms_one, s.iterations, s.rot_deg, s.trans_m,
                  s.thread_mismatches ? "  (1-thread result differs)" : "");
    }
  print_targets(rows);
}

void bench_pair(const Pair& p, std::size_t n, std::uint64_t seed) {
  std::vector<Method> methods = our_methods(p);
#ifdef ARBOR_HAVE_PCL
  for (Method& m : pcl_methods(p)) methods.push_back(std::move(m));
#endif
  const std::vector<Eigen::Isometry3d> starts[2] = {guesses(p.T_target_source, kBands[0], n - n / 2, seed),
                                                    guesses(p.T_target_source, kBands[1], n / 2, seed + 1)};
  std::vector<Row> rows;
  for (const Method& m : methods) {
    Row r{&m, {}};
    for (int b = 0; b < 2; ++b) r.band[b] = measure(m, starts[b], p.T_target_source);
    rows.push_back(r);
  }
  print_pair(p, rows);
  std::fflush(stdout);
}

}  // namespace

int main() {
  try {
    const std::size_t n = guesses_per_pair();
    std::printf(
        "Registration: ours vs PCL%s. Clouds voxel-downsampled to %.2f m (centroids) for every "
        "method.\n",
#ifdef ARBOR_HAVE_PCL
        "",
#else
        " (built without PCL: our rows only)",
#endif
        kLeafM);
    std::printf(
        "%zu guesses per pair: %zu small (0-0.5 m, 0-5 deg), %zu large (0.5-2 m, 5-15 deg), seed %llu.\n", n,
        n - n / 2, n / 2, static_cast<unsigned long long>(kSeed));
    std::printf(
        "succ%% = error < %.1f m and %.0f deg; ms, iters and errors are medians over the band's runs;\n"
        "ms(1thr): ours capped at one thread (PCL is single-threaded: its one time in both columns).\n",
        kSuccessTransM, kSuccessRotDeg);
    if (!ndt_icp_config().start_offsets_m.empty())
      std::printf("Note: ours NDT-ICP tries %zu further starts, PCL NDT+ICP the guess only.\n",
                  ndt_icp_config().start_offsets_m.size());
    std::vector<Pair> pairs;
    pairs.push_back(real_pair());
    pairs.push_back(kitti_pair(0, 3));
    for (Pair& p : vineyard_pairs()) pairs.push_back(std::move(p));
    for (std::size_t i = 0; i < pairs.size(); ++i) bench_pair(pairs[i], n, kSeed + 2 * i);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_registration: %s\n", e.what());
    return 1;
  }
  return 0;
}
