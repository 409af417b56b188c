#include "loops_report.hpp"

#include <fmt/format.h>

#include <array>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "arbor/io/error.hpp"
#include "json_file.hpp"

namespace arbor::cli {
namespace {

namespace fs = std::filesystem;

std::string radius_label(double radius_m) { return fmt::format("{:g}", radius_m); }

double event_recall(std::size_t detected, std::size_t events) {
  return events == 0 ? 0.0 : static_cast<double>(detected) / static_cast<double>(events);
}

std::string loops_csv(const LoopsReport& r) {
  std::string s = "query,match,query_stamp_s,match_stamp_s,distance,shift,yaw_deg,gt_distance_m";
  for (const RadiusScore& rs : r.radii) s += ",true_R" + radius_label(rs.radius_m);
  s += ",drift_m,verified,fitness,alternative_fitness,error_m,error_deg,transform_ok\n";
  for (const LoopRow& row : r.rows) {
    const loop::LoopCandidate& c = row.candidate;
    s += fmt::format("{},{},{:.6f},{:.6f},{:.6f},{},{:.3f},{:.4f}", c.query, c.match, row.query_stamp_s,
                     row.match_stamp_s, c.distance, c.shift, c.yaw_rad * 180.0 / M_PI, row.gt_distance_m);
    for (const bool t : row.true_loop) s += t ? ",1" : ",0";
    const auto& v = row.verification;
    if (v && v->drift_m)
      s += fmt::format(",{:.3f}", *v->drift_m);
    else
      s += ",";  // no estimate, or not verified
    if (v && !v->implausible) {
      s += fmt::format(",{},{:.6g},{:.6g},{:.4f},{:.3f},{}\n", v->accepted ? 1 : 0, v->fitness,
                       v->alternative_fitness, v->error_m, v->error_deg, v->transform_ok ? 1 : 0);
    } else {
      s += ",,,,,,\n";  // not registered: above the threshold, stopped by the drift gate, or --no-verify
    }
  }
  return s;
}

std::string pr_csv(const loop::LoopScore& score) {
  std::string s = "threshold,tp,fp,precision,recall,f1\n";
  for (const loop::PrPoint& p : score.curve)
    s += fmt::format("{:.6f},{},{},{:.6f},{:.6f},{:.6f}\n", p.threshold, p.true_positives, p.false_positives,
                     p.precision, p.recall, p.f1);
  return s;
}

// The plot's frame in SVG user units: recall on x, precision on y, both over [0, 1].
struct PlotFrame {
  double width = 560.0, height = 420.0, left = 64.0, right = 24.0, top = 40.0, bottom = 56.0;
  double x(double recall) const { return left + recall * (width - left - right); }
  double y(double precision) const { return top + (1.0 - precision) * (height - top - bottom); }
};

std::string svg_axes(const PlotFrame& f, const std::string& title) {
  std::string s;
  for (int i = 0; i <= 5; ++i) {
    const double v = 0.2 * i;
    s += fmt::format(R"(<line x1="{0:.1f}" y1="{1:.1f}" x2="{0:.1f}" y2="{2:.1f}" stroke="#ddd"/>)"
                     "\n",
                     f.x(v), f.y(0.0), f.y(1.0));
    s += fmt::format(R"(<line x1="{1:.1f}" y1="{0:.1f}" x2="{2:.1f}" y2="{0:.1f}" stroke="#ddd"/>)"
                     "\n",
                     f.y(v), f.x(0.0), f.x(1.0));
    s += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle">{:.1f}</text>)"
                     "\n",
                     f.x(v), f.y(0.0) + 18.0, v);
    s += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="end">{:.1f}</text>)"
                     "\n",
                     f.x(0.0) - 6.0, f.y(v) + 4.0, v);
  }
  s += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="none" stroke="#000"/>)"
                   "\n",
                   f.x(0.0), f.y(1.0), f.x(1.0) - f.x(0.0), f.y(0.0) - f.y(1.0));
  s += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle">recall</text>)"
                   "\n",
                   0.5 * (f.x(0.0) + f.x(1.0)), f.height - 16.0);
  s += fmt::format(
      R"svg(<text x="18" y="{0:.1f}" text-anchor="middle" transform="rotate(-90 18 {0:.1f})">precision</text>)svg"
      "\n",
      0.5 * (f.y(0.0) + f.y(1.0)));
  s += fmt::format(R"(<text x="{:.1f}" y="24" text-anchor="middle" font-size="14">{}</text>)"
                   "\n",
                   0.5 * f.width, title);
  return s;
}

std::string pr_svg(const LoopsReport& r) {
  static constexpr std::array<const char*, 6> colours{"#1f77b4", "#d62728", "#2ca02c",
                                                      "#ff7f0e", "#9467bd", "#8c564b"};
  const PlotFrame f;
  std::string s =
      fmt::format(R"(<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" )"
                  R"(font-family="sans-serif" font-size="12">)"
                  "\n"
                  R"(<rect width="100%" height="100%" fill="#fff"/>)"
                  "\n",
                  f.width, f.height);
  s += svg_axes(f, fmt::format("Loop detection ({}): precision vs recall", r.detector));
  const std::size_t n = r.radii.size();
  for (std::size_t i = 0; i < n; ++i) {
    const char* colour = colours[i % colours.size()];
    const loop::LoopScore& score = r.radii[i].score;
    std::string points;
    for (const loop::PrPoint& p : score.curve) {
      points += fmt::format("{:.1f},{:.1f} ", f.x(p.recall), f.y(p.precision));
      s += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="2.5" fill="{}"/>)"
                       "\n",
                       f.x(p.recall), f.y(p.precision), colour);
    }
    s += fmt::format(R"(<polyline points="{}" fill="none" stroke="{}" stroke-width="1.5"/>)"
                     "\n",
                     points, colour);
    // The legend in the lower left corner, where a precision/recall curve rarely goes.
    const double y = f.y(0.0) - 12.0 - 18.0 * static_cast<double>(n - 1 - i);
    s += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="{}" stroke-width="2"/>)"
                     "\n",
                     f.x(0.0) + 10.0, y - 4.0, f.x(0.0) + 34.0, y - 4.0, colour);
    s += fmt::format(R"(<text x="{:.1f}" y="{:.1f}">revisit radius {} m: best F1 {:.3f} at {:.3g}</text>)"
                     "\n",
                     f.x(0.0) + 40.0, y, radius_label(r.radii[i].radius_m), score.best_f1.f1,
                     score.best_f1.threshold);
  }
  return s + "</svg>\n";
}

nlohmann::json point_json(const loop::PrPoint& p) {
  return {{"threshold", p.threshold}, {"tp", p.true_positives}, {"fp", p.false_positives},
          {"precision", p.precision}, {"recall", p.recall},     {"f1", p.f1}};
}

nlohmann::json radius_json(const LoopsReport& r, const RadiusScore& rs) {
  const loop::LoopScore& s = rs.score;
  nlohmann::json before = point_json(s.at_threshold);
  before["events_detected"] = s.events_detected;
  before["event_recall"] = event_recall(s.events_detected, s.revisit_events);
  nlohmann::json after = nullptr;
  if (r.verify) {
    after = point_json(s.verified);
    after["events_detected"] = s.events_detected_verified;
    after["event_recall"] = event_recall(s.events_detected_verified, s.revisit_events);
  }
  return {{"radius_m", rs.radius_m},          {"keyframes", s.keyframes},
          {"revisits", s.revisits},           {"revisit_events", s.revisit_events},
          {"best_f1", point_json(s.best_f1)}, {"before_verification", before},
          {"after_verification", after}};
}

nlohmann::json summary_json(const LoopsReport& r) {
  nlohmann::json radii = nlohmann::json::array();
  for (const RadiusScore& rs : r.radii) radii.push_back(radius_json(r, rs));
  return {{"detector", r.detector},
          {"distance_unit", r.distance_unit},
          {"oracle", r.oracle},
          {"verification", r.verify},
          {"verifier", r.verifier},
          {"threshold", r.threshold},
          {"keyframe_m", r.keyframe_m},
          {"min_age_s", r.min_age_s},
          {"scans", r.scans},
          {"keyframes", r.keyframes},
          {"proposals", r.rows.size()},
          {"under_threshold", r.under_threshold},
          {"not_unique", r.not_unique},
          {"uniqueness_ratio", r.uniqueness_ratio},
          {"drift_gate", r.drift_gate ? nlohmann::json{{"fraction", r.drift_gate->fraction},
                                                       {"min_m", r.drift_gate->min_m},
                                                       {"stopped", r.implausible}}
                                      : nlohmann::json(nullptr)},
          {"accepted", r.accepted},
          {"wrong_transforms", r.wrong_transforms},
          {"max_loop_error", {{"m", kMaxLoopErrorM}, {"deg", kMaxLoopErrorDeg}}},
          {"radii", radii},
          {"timings",
           {{"descriptor_ms_per_keyframe", r.descriptor_ms_per_keyframe},
            {"query_ms_per_keyframe", r.query_ms_per_keyframe},
            {"verification_ms_per_call", r.verification_ms_per_call},
            {"verification_ms_median", r.verification_ms_median},
            {"verification_ms_max", r.verification_ms_max},
            {"verification_calls", r.verify ? r.registration_calls() : 0},
            {"verification_wall_s", r.verification_wall_s}}}};
}

std::string score_columns(const loop::PrPoint& p, std::size_t events, std::size_t of) {
  return fmt::format("{:5} {:5} {:6.3f} {:6.3f} {:>3}/{:<3}", p.true_positives, p.false_positives,
                     p.precision, p.recall, events, of);
}

}  // namespace

void score_loops_report(const std::vector<Eigen::Vector3d>& positions, const std::vector<double>& stamps_s,
                        const std::vector<std::optional<loop::LoopCandidate>>& proposals,
                        const std::vector<std::optional<LoopVerification>>& verifications,
                        const std::vector<double>& radii_m, LoopsReport& r) {
  std::vector<loop::Proposal> scored;
  for (std::size_t k = 0; k < proposals.size(); ++k) {
    const auto& v = verifications.at(k);
    scored.push_back({proposals[k], v && v->accepted, v && v->transform_ok});
    if (!proposals[k]) continue;
    LoopRow row{*proposals[k],
                stamps_s.at(proposals[k]->query),
                stamps_s.at(proposals[k]->match),
                (positions.at(proposals[k]->query) - positions.at(proposals[k]->match)).norm(),
                {},
                v};
    for (const double radius : radii_m)
      row.true_loop.push_back(row.gt_distance_m <= radius &&
                              row.match_stamp_s <= row.query_stamp_s - r.min_age_s);
    r.under_threshold += row.candidate.distance <= r.threshold;
    r.accepted += v && v->accepted;
    r.implausible += v && v->implausible;
    r.wrong_transforms += v && v->accepted && !v->transform_ok;
    r.rows.push_back(row);
  }
  for (const double radius : radii_m) {
    r.radii.push_back(
        {radius, loop::score_loops(positions, stamps_s, scored, {radius, r.min_age_s}, r.threshold)});
  }
}

void print_loops_report(const LoopsReport& r, std::ostream& out) {
  std::string s = fmt::format(
      "loops: {} keyframes of {} scans (one per {:g} m of ground truth), detector {}{}, threshold {:g} "
      "({})\n",
      r.keyframes, r.scans, r.keyframe_m, r.detector,
      r.oracle ? " (on ground-truth positions: an oracle)" : "", r.threshold, r.distance_unit);
  s += fmt::format("proposals {}", r.rows.size());
  if (r.detector == "sc" && r.uniqueness_ratio < 1.0)
    s +=
        fmt::format(" ({} more not unique: best > {:g} x another place's)", r.not_unique, r.uniqueness_ratio);
  s += fmt::format(", at or below the threshold {}", r.under_threshold);
  if (r.verify)
    if (r.drift_gate) s += fmt::format(", stopped by the drift gate {}", r.implausible);
  if (r.verify)
    s += fmt::format(", accepted by {} {}, of which {} off by > {:g} m or {:g} deg (counted false)",
                     r.verifier == "icp" ? "ICP" : "NDT-ICP", r.accepted, r.wrong_transforms, kMaxLoopErrorM,
                     kMaxLoopErrorDeg);
  const std::string columns =
      fmt::format("{:>5} {:>5} {:>6} {:>6} {:>7}", "TP", "FP", "prec", "recall", "events");
  s += fmt::format("\n{:39} | {:<33} | {}\n", "", fmt::format("at threshold {:g}", r.threshold),
                   "after verification");
  s += fmt::format("{:>6} {:>8} {:>6} {:>6} {:>9} | {} | {}\n", "radius", "revisits", "events", "bestF1",
                   "at dist", columns, columns);
  for (const RadiusScore& rs : r.radii) {
    const loop::LoopScore& sc = rs.score;
    s += fmt::format("{:>4} m {:8} {:6} {:6.3f} {:9.4g} | {} | {}\n", radius_label(rs.radius_m), sc.revisits,
                     sc.revisit_events, sc.best_f1.f1, sc.best_f1.threshold,
                     score_columns(sc.at_threshold, sc.events_detected, sc.revisit_events),
                     r.verify ? score_columns(sc.verified, sc.events_detected_verified, sc.revisit_events)
                              : std::string("(--no-verify)"));
  }
  s += fmt::format("timings: descriptor {:.2f} ms/keyframe, query {:.3f} ms/keyframe",
                   r.descriptor_ms_per_keyframe, r.query_ms_per_keyframe);
  if (r.verify)
    s += fmt::format(", verification {:.0f} ms/call (median {:.0f}, max {:.0f}; {} calls, {:.1f} s wall)",
                     r.verification_ms_per_call, r.verification_ms_median, r.verification_ms_max,
                     r.registration_calls(), r.verification_wall_s);
  out << s << "\n";
}

void write_loops_report(const std::filesystem::path& dir, const LoopsReport& r) {
  std::error_code failed;
  fs::create_directories(dir, failed);
  if (failed) throw io::FileError(dir, "", "cannot create the output directory: " + failed.message());
  write_text_file(dir / "loops.csv", loops_csv(r));
  for (const RadiusScore& rs : r.radii)
    write_text_file(dir / ("pr_R" + radius_label(rs.radius_m) + ".csv"), pr_csv(rs.score));
  write_text_file(dir / "pr.svg", pr_svg(r));
  write_json_file(dir / "summary.json", summary_json(r));  // last: its presence means the set is whole
}

}  // namespace arbor::cli
