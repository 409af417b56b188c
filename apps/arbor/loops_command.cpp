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
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/core/voxel_grid.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/loop/drift_gate.hpp"
#include "arbor/loop/euclidean_loop.hpp"
#include "arbor/loop/loop_evaluation.hpp"
#include "arbor/loop/scan_context_database.hpp"
#include "arbor/pipeline/slam_config.hpp"
#include "arbor/registration/lego_icp.hpp"
#include "arbor/registration/ndt_icp.hpp"
#include "commands.hpp"
#include "loops_report.hpp"
#include "progress.hpp"
#include "resource_usage.hpp"
#include "scan_input.hpp"

namespace arbor::cli {
namespace {

using Cloud = std::vector<Eigen::Vector3f>;

constexpr double kCloudLeafM = 0.3;  ///< voxel leaf of the clouds the verification registers
/// Keyframes either side of the match in LeGO-LOAM's loop submap (historyKeyframeSearchNum).
constexpr std::size_t kLegoHistoryKeyframes = 25;

struct LoopsOptions {
  std::string gt, scans, detector = "sc", est, out, radius = "3,5";
  std::string verifier;  ///< "ndt-icp" or "icp"; empty: the detector's own (sc: ndt-icp, euclidean: icp)
  std::string starts = "correlative";  ///< NDT-ICP's start search: correlative or every
  double keyframe_m = 1.0, threshold = 0.0, max_range_m = 80.0, sensor_height_m = 1.0, min_age_s = 30.0;
  double uniqueness_ratio = loop::ScanContextSearchConfig{}.uniqueness_ratio;
  int candidates = loop::ScanContextSearchConfig{}.tree_candidates;
  bool threshold_given = false, no_verify = false, no_drift_gate = false;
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
  require_flag(std::isfinite(o.uniqueness_ratio) && o.uniqueness_ratio > 0.0, "--uniqueness-ratio",
               fmt::format("must be > 0 (>= 1: off), got {}", o.uniqueness_ratio));
  require_flag(!o.threshold_given || (std::isfinite(o.threshold) && o.threshold >= 0.0), "--threshold",
               fmt::format("must be >= 0, got {}", o.threshold));
  return parse_radii(o.radius);
}

/// One pose per scan, at the scan's time when the file has stamps and the scans have a times.txt.
Trajectory read_poses(const std::string& file, const io::ScanSource& seq) {
  Trajectory t = io::detect_trajectory_format(file) == io::TrajectoryFormat::Kitti
                     ? io::read_kitti_trajectory(file)
                     : io::read_tum_trajectory(file);
  if (t.size() != seq.size())
    throw io::FormatError(file, "",
                          fmt::format("{} poses for {} scans in {}", t.size(), seq.size(), seq.name()));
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
      : radii_m(check_flags(o)),
        source(open_scan_input(o.scans, "")),
        seq(*source),
        gt(read_poses(o.gt, seq)) {
    if (!o.est.empty()) est = read_poses(o.est, seq);  // the source checked the stamps run forwards
  }
  std::vector<double> radii_m;
  std::unique_ptr<io::ScanSource> source;  ///< a scan directory or a bag
  const io::ScanSource& seq;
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
  std::size_t not_unique = 0;                  ///< best matches the uniqueness test dropped (Scan Context)
  double descriptor_ms = 0.0, query_ms = 0.0;  ///< over all keyframes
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
    std::optional<loop::LoopCandidate> best = db.best_match(k);
    d.query_ms += 1e3 * query_clock.wall_s();
    // A match that does not stand out from another place is not proposed at any threshold.
    if (best && !best->unique) {
      ++d.not_unique;
      best.reset();
    }
    d.proposals.push_back(best);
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
/// with --est, merged with the scans of the `span` keyframes before and after it placed by the
/// estimate (a local submap: one scan of a vine row repeats every vine, a few metres of row much
/// less). The estimate only, never the ground truth, which would hand the registration its answer.
/// Queries (sources) and matches (targets) have a span each: NDT-ICP registers submaps of +-1
/// keyframe onto each other; LeGO-LOAM the query's scan alone onto +-25 keyframes around the match.
class VerificationClouds {
 public:
  VerificationClouds(const LoopsInput& in, const std::vector<std::size_t>& keyframes,
                     const std::set<std::size_t>& queries, std::size_t query_span,
                     const std::set<std::size_t>& matches, std::size_t match_span)
      : in_(in), keyframes_(keyframes) {
    std::set<std::size_t> needed;
    add_needed(queries, query_span, needed);
    add_needed(matches, match_span, needed);
    const auto scans = for_each_parallel(needed, [&](std::size_t k) { return reduced_scan(k); });
    sources_ = for_each_parallel(queries, [&](std::size_t k) { return submap(k, query_span, scans); });
    targets_ = for_each_parallel(matches, [&](std::size_t k) { return submap(k, match_span, scans); });
  }
  const Cloud& source(std::size_t k) const { return sources_.at(k); }
  const Cloud& target(std::size_t k) const { return targets_.at(k); }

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
  std::size_t first(std::size_t k, std::size_t span) const { return in_.est ? k - std::min(k, span) : k; }
  std::size_t last(std::size_t k, std::size_t span) const {
    return in_.est ? std::min(k + span, keyframes_.size() - 1) : k;
  }
  void add_needed(const std::set<std::size_t>& centres, std::size_t span,
                  std::set<std::size_t>& needed) const {
    for (const std::size_t k : centres)
      for (std::size_t j = first(k, span); j <= last(k, span); ++j) needed.insert(j);
  }
  Cloud reduced_scan(std::size_t k) const {
    Cloud finite;
    for (const auto& p : in_.seq.read(keyframes_[k]).points)
      if (p.allFinite()) finite.push_back(p);
    return voxel_centroids(finite, kCloudLeafM);
  }
  Cloud submap(std::size_t k, std::size_t span, const std::map<std::size_t, Cloud>& scans) const {
    if (first(k, span) == last(k, span)) return scans.at(k);
    Cloud merged;
    for (std::size_t j = first(k, span); j <= last(k, span); ++j) {
      const Eigen::Isometry3f T_k_j = relative_pose(*in_.est, keyframes_[k], keyframes_[j]).cast<float>();
      for (const auto& p : scans.at(j)) merged.push_back(T_k_j * p);
    }
    return voxel_centroids(merged, kCloudLeafM);
  }

  const LoopsInput& in_;
  const std::vector<std::size_t>& keyframes_;
  std::map<std::size_t, Cloud> sources_, targets_;
};

/// The paper's NDT-ICP with its ambiguity test, or LeGO-LOAM's single ICP.
struct Verifier {
  bool ndt_icp = true;
  registration::NdtIcpConfig ndt_icp_config = pipeline::SlamConfig::default_ndt_icp();
  registration::LegoIcpConfig lego_config;
};

LoopVerification verify_one(const Cloud& source, const Cloud& target, const Eigen::Isometry3d& guess,
                            const Eigen::Isometry3d& T_target_source_gt, const Verifier& verifier) {
  const CpuMeter clock;
  const registration::RegistrationResult r =
      verifier.ndt_icp ? registration::ndt_icp_align(source, target, guess, verifier.ndt_icp_config)
                       : registration::lego_icp_align(source, target, guess, verifier.lego_config);
  LoopVerification v;
  v.ms = 1e3 * clock.wall_s();
  v.accepted = verifier.ndt_icp ? registration::accepted(r, verifier.ndt_icp_config)
                                : registration::accepted(r, verifier.lego_config);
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
                                                    const Verifier& verifier,
                                                    const std::optional<loop::DriftGateConfig>& gate,
                                                    double& wall_s) {
  std::vector<std::optional<LoopVerification>> out(d.proposals.size());
  std::vector<std::size_t> todo;
  std::set<std::size_t> queries, matches;
  const std::vector<double> path_m = in.est ? in.est->cumulative_distance_m() : std::vector<double>{};
  for (std::size_t k = 0; k < d.proposals.size(); ++k) {
    if (!d.proposals[k] || d.proposals[k]->distance > threshold) continue;
    const loop::LoopCandidate& c = *d.proposals[k];
    if (gate) {
      // The descriptor's claim: the query at its match's place, turned by the yaw it found.
      Eigen::Isometry3d claim = Eigen::Isometry3d::Identity();
      claim.linear() = Eigen::AngleAxisd(c.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const std::size_t query = keyframes[c.query], match = keyframes[c.match];
      const Eigen::Isometry3d odometry = relative_pose(*in.est, match, query);
      LoopVerification v;
      v.drift_m = loop::drift_disagreement_m(odometry, claim);
      v.implausible = !loop::plausible_loop(odometry, claim, path_m[query] - path_m[match], *gate);
      if (v.implausible) {
        out[k] = v;
        continue;
      }
    }
    todo.push_back(k);
    queries.insert(d.proposals[k]->query);
    matches.insert(d.proposals[k]->match);
  }
  const CpuMeter clock;
  const VerificationClouds clouds(in, keyframes, queries, verifier.ndt_icp ? 1 : 0, matches,
                                  verifier.ndt_icp ? 1 : kLegoHistoryKeyframes);
  Progress progress("verification", todo.size());
  for (std::size_t i = 0; i < todo.size(); ++i) {
    const loop::LoopCandidate& c = *d.proposals[todo[i]];
    const std::size_t query = keyframes[c.query], match = keyframes[c.match];
    Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
    if (scan_context)
      guess.linear() = Eigen::AngleAxisd(c.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    if (!scan_context && in.est) guess = relative_pose(*in.est, match, query);
    const std::optional<double> drift_m = out[todo[i]] ? out[todo[i]]->drift_m : std::nullopt;
    out[todo[i]] = verify_one(clouds.source(c.query), clouds.target(c.match), guess,
                              relative_pose(in.gt, match, query), verifier);
    out[todo[i]]->drift_m = drift_m;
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
    config.uniqueness_ratio = o.uniqueness_ratio;
    config.tree_candidates = o.candidates;
    r.uniqueness_ratio = o.uniqueness_ratio;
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
  std::vector<double> calls_ms;
  for (const LoopRow& row : r.rows)
    if (row.verification) {
      verification_ms += row.verification->ms;
      if (!row.verification->implausible) calls_ms.push_back(row.verification->ms);  // registered
    }
  if (r.registration_calls() > 0 && r.verify) {
    r.verification_ms_per_call = verification_ms / static_cast<double>(r.registration_calls());
    std::sort(calls_ms.begin(), calls_ms.end());
    if (!calls_ms.empty()) {
      r.verification_ms_median = calls_ms[calls_ms.size() / 2];
      r.verification_ms_max = calls_ms.back();
    }
  }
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
  r.not_unique = d.not_unique;
  std::vector<std::optional<LoopVerification>> verified(keyframes.size());
  Verifier verifier;
  verifier.ndt_icp = o.verifier.empty() ? o.detector == "sc" : o.verifier == "ndt-icp";
  r.verifier = verifier.ndt_icp ? "ndt-icp" : "icp";
  verifier.ndt_icp_config.search =
      o.starts == "every" ? registration::StartSearch::Every : registration::StartSearch::Correlative;
  if (o.starts == "every") verifier.ndt_icp_config.max_alternative_ratio = 0.9;  // as measured with it
  // The drift gate needs the odometry; the Euclidean search is a gate of its own.
  if (o.detector == "sc" && in.est && !o.no_drift_gate) r.drift_gate = loop::DriftGateConfig{};
  if (r.verify)
    verified = verify(in, keyframes, d, o.detector == "sc", r.threshold, verifier, r.drift_gate,
                      r.verification_wall_s);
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
  sub->add_option("--scans", o->scans,
                  "Scan directory (KITTI sequence or .bin/.pcd/.ply files, times.txt) or ROS1 bag")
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
      "--threshold", o->threshold, "Operating threshold on the distance (default: sc 0.3, euclidean 7 m)");
  sub->add_option("--verify", o->verifier,
                  "ndt-icp (the paper's, with its ambiguity test) or icp (LeGO-LOAM's: one ICP from the "
                  "estimate, fitness <= 0.3); default: ndt-icp for sc, icp for euclidean")
      ->check(CLI::IsMember({"ndt-icp", "icp"}));
  sub->add_flag("--no-drift-gate", o->no_drift_gate,
                "Scan Context with --est: register every proposal, also those the odometry contradicts by "
                "more than 5 m + 10 % of the path between them");
  sub->add_flag("--no-verify", o->no_verify, "Skip the NDT-ICP verification");
  sub->add_option(
         "--starts", o->starts,
         "NDT-ICP's starts: correlative (the best poses of a correlative search around the guess) or "
         "every (NDT and ICP from each of the fixed offsets and yaws, the earlier method)")
      ->check(CLI::IsMember({"correlative", "every"}))
      ->capture_default_str();
  sub->add_option("--max-range", o->max_range_m, "Scan Context radius, m")->capture_default_str();
  sub->add_option("--sensor-height", o->sensor_height_m, "Sensor height above the ground, m (Scan Context)")
      ->capture_default_str();
  sub->add_option("--uniqueness-ratio", o->uniqueness_ratio,
                  "Scan Context: the best match at most this fraction of the best other place's distance "
                  "(>= 1: off)")
      ->capture_default_str();
  sub->add_option("--candidates", o->candidates, "Scan Context: ring-key candidates per query (stage 1's K)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--min-age", o->min_age_s, "A loop's match is at least this much older, s")
      ->capture_default_str();
  return [o, threshold] {
    o->threshold_given = threshold->count() > 0;
    return run_loops(*o);
  };
}

}  // namespace arbor::cli
