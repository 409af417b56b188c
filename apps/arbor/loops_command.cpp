// `arbor loops`: a loop detector (Scan Context, or LeGO-LOAM's Euclidean search) run over the
// keyframes of a recording, its proposals verified by NDT-ICP as the pipeline would, and both scored
// against the ground truth: precision/recall per revisit radius, revisit events, timings.
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/core/voxel_grid.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/scan_sequence.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/loop/euclidean_loop.hpp"
#include "arbor/loop/loop_evaluation.hpp"
#include "arbor/loop/scan_context_database.hpp"
#include "arbor/registration/ndt_icp.hpp"
#include "commands.hpp"
#include "loops_report.hpp"
#include "progress.hpp"
#include "resource_usage.hpp"

namespace arbor::cli {
namespace {

using Cloud = std::vector<Eigen::Vector3f>;

constexpr double kCloudLeafM = 0.3;  ///< voxel leaf of the clouds the verification registers

struct LoopsOptions {
  std::string gt, scans, detector = "sc", est, out, radius = "3,5";
  double keyframe_m = 1.0, threshold = 0.0, max_range_m = 40.0, sensor_height_m = 1.0, min_age_s = 30.0;
  bool threshold_given = false, no_verify = false;
};

void require_flag(bool ok, const char* flag, const std::string& why) {
  if (!ok) throw io::ConfigError(flag, "", why);
}

std::vector<double> parse_radii(const std::string& text) {
  std::vector<double> radii;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? comma : comma - start);
    char* end = nullptr;
    errno = 0;
    const double r = std::strtod(item.c_str(), &end);
    require_flag(
        !item.empty() && errno == 0 && end == item.c_str() + item.size() && std::isfinite(r) && r > 0.0,
        "--radius", "expected radii > 0 in metres separated by commas (3,5), got '" + text + "'");
    require_flag(std::find(radii.begin(), radii.end(), r) == radii.end(), "--radius",
                 "radius " + item + " is given twice");
    radii.push_back(r);
    if (comma == std::string::npos) return radii;
    start = comma + 1;
  }
}

/// Checks the flags the option parser does not; returns the radii.
std::vector<double> check_flags(const LoopsOptions& o) {
  require_flag(std::isfinite(o.keyframe_m) && o.keyframe_m >= 0.0, "--keyframe-m",
               fmt::format("must be >= 0 m (0: every scan), got {}", o.keyframe_m));
  require_flag(std::isfinite(o.max_range_m) && o.max_range_m > 0.0, "--max-range",
               fmt::format("must be > 0 m, got {}", o.max_range_m));
  require_flag(std::isfinite(o.sensor_height_m), "--sensor-height", "must be finite");
  require_flag(std::isfinite(o.min_age_s) && o.min_age_s >= 0.0, "--min-age",
               fmt::format("must be >= 0 s, got {}", o.min_age_s));
  require_flag(!o.threshold_given || (std::isfinite(o.threshold) && o.threshold >= 0.0), "--threshold",
               fmt::format("must be >= 0, got {}", o.threshold));
  return parse_radii(o.radius);
}

/// One pose per scan, at the scan's time when the file has stamps and the scans have a times.txt.
Trajectory read_poses(const std::string& file, const io::ScanSequence& seq) {
  Trajectory t = io::detect_trajectory_format(file) == io::TrajectoryFormat::Kitti
                     ? io::read_kitti_trajectory(file)
                     : io::read_tum_trajectory(file);
  if (t.size() != seq.size())
    throw io::FormatError(
        file, "", fmt::format("{} poses for {} scans in {}", t.size(), seq.size(), seq.root().string()));
  if (t.has_stamps() && seq.has_times()) {
    for (std::size_t i = 0; i < t.size(); ++i)
      if (std::abs(t.stamps_s[i] - seq.stamp_s(i)) > 1e-3)
        throw io::FormatError(file, fmt::format("pose {}", i),
                              fmt::format("stamp {:.6f} s, but scan {} was taken at {:.6f} s", t.stamps_s[i],
                                          i, seq.stamp_s(i)));
  }
  return t;
}

/// Everything read and checked before the first scan is: a bad input writes nothing.
struct LoopsInput {
  explicit LoopsInput(const LoopsOptions& o)
      : radii_m(check_flags(o)), seq(o.scans), gt(read_poses(o.gt, seq)) {
    if (!o.est.empty()) est = read_poses(o.est, seq);
    for (std::size_t i = 1; i < seq.size(); ++i)
      if (seq.stamp_s(i) < seq.stamp_s(i - 1))
        throw io::FormatError(seq.root(), fmt::format("scan {}", i),
                              "its time stamp is before the previous scan's");
  }
  std::vector<double> radii_m;
  io::ScanSequence seq;
  Trajectory gt;
  std::optional<Trajectory> est;
};

/// Scan indices: the first scan, then each after keyframe_m more of the ground-truth path.
std::vector<std::size_t> select_keyframes(const Trajectory& gt, double keyframe_m) {
  const std::vector<double> along = gt.cumulative_distance_m();
  std::vector<std::size_t> keyframes{0};
  for (std::size_t i = 1; i < along.size(); ++i)
    if (along[i] - along[keyframes.back()] >= keyframe_m) keyframes.push_back(i);
  return keyframes;
}

struct Detection {
  std::vector<std::optional<loop::LoopCandidate>> proposals;  ///< per keyframe
  double descriptor_ms = 0.0, query_ms = 0.0;                 ///< over all keyframes
};

// Online, as the pipeline runs it: each keyframe is added, then queried against the earlier ones.
Detection detect_scan_context(const LoopsInput& in, const std::vector<std::size_t>& keyframes,
                              const loop::ScanContextSearchConfig& config) {
  loop::ScanContextDatabase db(config);
  Detection d;
  Progress progress("scan context", keyframes.size());
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    const PointCloud scan = in.seq.read(keyframes[k]);
    const CpuMeter descriptor_clock;
    loop::ScanContext sc = loop::make_scan_context(scan.points, config.descriptor);
    d.descriptor_ms += 1e3 * descriptor_clock.wall_s();
    const CpuMeter query_clock;
    db.add(std::move(sc), in.seq.stamp_s(keyframes[k]));
    d.proposals.push_back(db.best_match(k));
    d.query_ms += 1e3 * query_clock.wall_s();
    progress.update(k + 1);
  }
  progress.finish();
  return d;
}

Detection detect_euclidean(const LoopsInput& in, const std::vector<std::size_t>& keyframes,
                           const loop::EuclideanLoopConfig& config) {
  const Trajectory& where = in.est ? *in.est : in.gt;
  loop::EuclideanLoopDetector detector(config);
  Detection d;
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    const CpuMeter query_clock;
    detector.add(where.poses[keyframes[k]].translation(), in.seq.stamp_s(keyframes[k]));
    d.proposals.push_back(detector.best_match(k));
    d.query_ms += 1e3 * query_clock.wall_s();
  }
  return d;
}

Eigen::Isometry3d relative_pose(const Trajectory& t, std::size_t target, std::size_t source) {
  return t.poses[target].inverse() * t.poses[source];
}

/// The clouds the verification registers, per keyframe id: its scan reduced to kCloudLeafM and,
/// with --est, merged with the previous and next keyframes' scans placed by the estimate (a local
/// submap: one scan of a vine row repeats every vine, a few metres of row much less). The estimate
/// only, never the ground truth, which would hand the registration its answer.
class VerificationClouds {
 public:
  VerificationClouds(const LoopsInput& in, const std::vector<std::size_t>& keyframes,
                     const std::set<std::size_t>& centres)
      : in_(in), keyframes_(keyframes) {
    std::set<std::size_t> needed;
    for (const std::size_t k : centres) {
      needed.insert(k);
      if (in.est && k > 0) needed.insert(k - 1);
      if (in.est && k + 1 < keyframes.size()) needed.insert(k + 1);
    }
    const auto scans = for_each_parallel(needed, [&](std::size_t k) { return reduced_scan(k); });
    clouds_ = for_each_parallel(centres, [&](std::size_t k) { return submap(k, scans); });
  }
  const Cloud& at(std::size_t k) const { return clouds_.at(k); }

 private:
  template <typename Make>
  static std::map<std::size_t, Cloud> for_each_parallel(const std::set<std::size_t>& ids, const Make& make) {
    const std::vector<std::size_t> list(ids.begin(), ids.end());
    std::vector<Cloud> made(list.size());
    tbb::parallel_for(std::size_t{0}, list.size(), [&](std::size_t i) { made[i] = make(list[i]); });
    std::map<std::size_t, Cloud> out;
    for (std::size_t i = 0; i < list.size(); ++i) out.emplace(list[i], std::move(made[i]));
    return out;
  }
  Cloud reduced_scan(std::size_t k) const {
    Cloud finite;
    for (const auto& p : in_.seq.read(keyframes_[k]).points)
      if (p.allFinite()) finite.push_back(p);
    return voxel_centroids(finite, kCloudLeafM);
  }
  Cloud submap(std::size_t k, const std::map<std::size_t, Cloud>& scans) const {
    if (!in_.est) return scans.at(k);
    Cloud merged;
    for (std::size_t j = k == 0 ? 0 : k - 1; j <= std::min(k + 1, keyframes_.size() - 1); ++j) {
      const Eigen::Isometry3f T_k_j = relative_pose(*in_.est, keyframes_[k], keyframes_[j]).cast<float>();
      for (const auto& p : scans.at(j)) merged.push_back(T_k_j * p);
    }
    return voxel_centroids(merged, kCloudLeafM);
  }

  const LoopsInput& in_;
  const std::vector<std::size_t>& keyframes_;
  std::map<std::size_t, Cloud> clouds_;
};

registration::NdtIcpConfig verification_config() {
  registration::NdtIcpConfig config;
  config.start_offsets_m = registration::along_track_offsets(2.4, 1.2);
  config.start_yaws_rad = {-0.14, 0.14};
  return config;
}

LoopVerification verify_one(const Cloud& source, const Cloud& target, const Eigen::Isometry3d& guess,
                            const Eigen::Isometry3d& T_target_source_gt,
                            const registration::NdtIcpConfig& config) {
  const CpuMeter clock;
  const registration::RegistrationResult r = registration::ndt_icp_align(source, target, guess, config);
  LoopVerification v;
  v.ms = 1e3 * clock.wall_s();
  v.accepted = registration::accepted(r, config);
  v.fitness = r.fitness;
  v.alternative_fitness = r.alternative_fitness;
  const Eigen::Isometry3d error = T_target_source_gt.inverse() * r.T_target_source;
  v.error_m = error.translation().norm();
  v.error_deg = rotation_angle_rad(error.linear()) * 180.0 / M_PI;
  v.transform_ok = v.error_m <= kMaxLoopErrorM && v.error_deg <= kMaxLoopErrorDeg;
  return v;
}

// The proposals at or below the threshold, registered query (source) onto match (target), one
// call after another: each call's own parallel loops kept 2 cores 190 % busy on the short vineyard
// route, and running the calls in parallel as well was no faster (4.7 s against 4.4 s for 10
// calls). One at a time, each call's wall time is also the latency the pipeline would see.
std::vector<std::optional<LoopVerification>> verify(const LoopsInput& in,
                                                    const std::vector<std::size_t>& keyframes,
                                                    const Detection& d, bool scan_context, double threshold,
                                                    double& wall_s) {
  std::vector<std::size_t> todo;
  std::set<std::size_t> centres;
  for (std::size_t k = 0; k < d.proposals.size(); ++k) {
    if (!d.proposals[k] || d.proposals[k]->distance > threshold) continue;
    todo.push_back(k);
    centres.insert({d.proposals[k]->query, d.proposals[k]->match});
  }
  const CpuMeter clock;
  const VerificationClouds clouds(in, keyframes, centres);
  const registration::NdtIcpConfig config = verification_config();
  std::vector<std::optional<LoopVerification>> out(d.proposals.size());
  Progress progress("verification", todo.size());
  for (std::size_t i = 0; i < todo.size(); ++i) {
    const loop::LoopCandidate& c = *d.proposals[todo[i]];
    const std::size_t query = keyframes[c.query], match = keyframes[c.match];
    Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
    if (scan_context)
      guess.linear() = Eigen::AngleAxisd(c.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    if (!scan_context && in.est) guess = relative_pose(*in.est, match, query);
    out[todo[i]] =
        verify_one(clouds.at(c.query), clouds.at(c.match), guess, relative_pose(in.gt, match, query), config);
    progress.update(i + 1);
  }
  progress.finish();
  wall_s = clock.wall_s();
  return out;
}

// The detector the flags ask for, run over the keyframes; fills in the report's detector fields.
Detection run_detector(const LoopsOptions& o, const LoopsInput& in, const std::vector<std::size_t>& keyframes,
                       LoopsReport& r) {
  r.detector = o.detector;
  if (o.detector == "sc") {
    loop::ScanContextSearchConfig config;
    config.descriptor.max_range_m = o.max_range_m;
    config.descriptor.sensor_height_m = o.sensor_height_m;
    // The time gap alone excludes recent keyframes, the same one the scoring uses: a count of
    // keyframes would hide revisits the scoring expects to be found.
    config.exclude_recent = 0;
    config.exclude_recent_s = o.min_age_s;
    r.threshold = o.threshold_given ? o.threshold : config.threshold;
    r.distance_unit = "Scan Context distance";
    return detect_scan_context(in, keyframes, config);
  }
  r.oracle = !in.est;
  if (r.oracle)
    std::cerr << "arbor: warning: --detector euclidean without --est searches the ground-truth positions: "
                 "an oracle, not LeGO-LOAM's baseline (which searches the drifting odometry)\n";
  loop::EuclideanLoopConfig config;
  config.min_age_s = o.min_age_s;
  r.threshold = o.threshold_given ? o.threshold : config.radius_m;
  r.distance_unit = "m";
  return detect_euclidean(in, keyframes, config);
}

void add_timings(const Detection& d, std::size_t keyframes, LoopsReport& r) {
  r.descriptor_ms_per_keyframe = d.descriptor_ms / static_cast<double>(keyframes);
  r.query_ms_per_keyframe = d.query_ms / static_cast<double>(keyframes);
  double verification_ms = 0.0;
  for (const LoopRow& row : r.rows)
    if (row.verification) verification_ms += row.verification->ms;
  if (r.under_threshold > 0 && r.verify)
    r.verification_ms_per_call = verification_ms / static_cast<double>(r.under_threshold);
}

int run_loops(const LoopsOptions& o) {
  const LoopsInput in(o);
  const std::vector<std::size_t> keyframes = select_keyframes(in.gt, o.keyframe_m);
  LoopsReport r;
  r.verify = !o.no_verify;
  r.keyframe_m = o.keyframe_m;
  r.min_age_s = o.min_age_s;
  r.scans = in.seq.size();
  r.keyframes = keyframes.size();
  const Detection d = run_detector(o, in, keyframes, r);
  std::vector<std::optional<LoopVerification>> verified(keyframes.size());
  if (r.verify) verified = verify(in, keyframes, d, o.detector == "sc", r.threshold, r.verification_wall_s);
  std::vector<Eigen::Vector3d> positions;
  std::vector<double> stamps_s;
  for (const std::size_t i : keyframes) {
    positions.push_back(in.gt.poses[i].translation());
    stamps_s.push_back(in.seq.stamp_s(i));
  }
  score_loops_report(positions, stamps_s, d.proposals, verified, in.radii_m, r);
  add_timings(d, keyframes.size(), r);
  print_loops_report(r, std::cout);
  if (!o.out.empty()) write_loops_report(o.out, r);
  return 0;
}

}  // namespace

Runner register_loops(CLI::App& app) {
  auto o = std::make_shared<LoopsOptions>();
  auto* sub =
      app.add_subcommand("loops",
                         "Evaluate loop detection on a recording: Scan Context or LeGO-LOAM's Euclidean "
                         "search over the keyframes, NDT-ICP verification, precision/recall against "
                         "ground truth");
  sub->add_option("--gt", o->gt, "Ground-truth poses (KITTI or TUM), one per scan")->required();
  sub->add_option("--scans", o->scans, "Scan directory (KITTI sequence or .bin/.pcd/.ply files, times.txt)")
      ->required();
  sub->add_option("--detector", o->detector, "sc (Scan Context) or euclidean (LeGO-LOAM's radius search)")
      ->check(CLI::IsMember({"sc", "euclidean"}))
      ->capture_default_str();
  sub->add_option("--est", o->est,
                  "Estimated poses (odometry, KITTI or TUM): the Euclidean detector searches them, the "
                  "verification's submaps and guesses come from them");
  sub->add_option("--out", o->out, "Write loops.csv, pr_R<radius>.csv, pr.svg and summary.json here");
  sub->add_option("--keyframe-m", o->keyframe_m,
                  "A keyframe every this much ground-truth path, m (0: every scan)")
      ->capture_default_str();
  sub->add_option("--radius", o->radius, "Revisit radii for the ground truth, m, comma-separated")
      ->capture_default_str();
  CLI::Option* threshold = sub->add_option(
      "--threshold", o->threshold, "Operating threshold on the distance (default: sc 0.2, euclidean 7 m)");
  sub->add_flag("--no-verify", o->no_verify, "Skip the NDT-ICP verification");
  sub->add_option("--max-range", o->max_range_m, "Scan Context radius, m")->capture_default_str();
  sub->add_option("--sensor-height", o->sensor_height_m, "Sensor height above the ground, m (Scan Context)")
      ->capture_default_str();
  sub->add_option("--min-age", o->min_age_s, "A loop's match is at least this much older, s")
      ->capture_default_str();
  return [o, threshold] {
    o->threshold_given = threshold->count() > 0;
    return run_loops(*o);
  };
}

}  // namespace arbor::cli
