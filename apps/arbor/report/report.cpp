#include "report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "arbor/io/atomic_file.hpp"
#include "arbor/io/error.hpp"
#include "map_viewer.hpp"
#include "report_model.hpp"
#include "svg_plot.hpp"

namespace arbor::report {
namespace {

namespace fs = std::filesystem;

// Registered before anything else runs, so that a failure in three.js or in the viewer shows up in
// the page itself (hidden #js-errors, and the title) where a headless test can read it.
constexpr const char* kErrorRecorder = R"JS(
window.arborErrors = [];
function arborRecordError(text) {
  window.arborErrors.push(String(text));
  document.title = 'JS error: ' + text;
  var el = document.getElementById('js-errors');
  if (el) el.textContent = window.arborErrors.join('\n');
}
window.onerror = function (msg, src, line, col) {
  arborRecordError(msg + ' (' + (src || 'inline') + ':' + line + ':' + col + ')');
};
window.addEventListener('unhandledrejection', function (e) { arborRecordError('unhandled rejection: ' + e.reason); });
document.addEventListener('DOMContentLoaded', function () {
  if (window.arborErrors.length) arborRecordError(window.arborErrors.pop());
});
)JS";

constexpr const char* kStyle = R"CSS(
body { font: 14px/1.4 system-ui, sans-serif; margin: 16px 20px; color: #222; background: #fafafa; }
h1 { font-size: 22px; margin: 0 0 4px; } h2 { font-size: 17px; margin: 18px 0 6px; }
.meta, .caption, .note { color: #555; font-size: 13px; } .note { color: #8a4b00; }
.grid2 { display: flex; flex-wrap: wrap; gap: 16px; } .grid2 > section { flex: 1 1 600px; min-width: 0; }
svg.plot { max-width: 100%; height: auto; background: #fff; border: 1px solid #ddd; }
svg.plot text { font-size: 12px; fill: #333; } svg .grid { stroke: #eee; } svg .frame { fill: none; stroke: #888; }
svg .loop { stroke-opacity: 0.8; }
#viewer { width: 100%; height: 480px; background: #15191e; border: 1px solid #ddd; }
.viewer-bar { font-size: 13px; margin-bottom: 4px; } .swatch { display: inline-block; width: 12px; height: 4px;
  margin: 0 4px 3px 8px; }
table.data { border-collapse: collapse; background: #fff; margin: 4px 0; }
table.data th, table.data td { border: 1px solid #ddd; padding: 3px 8px; text-align: right; }
table.data th { background: #f0f0f0; } table.data td:first-child, table.data td:nth-child(2) { text-align: left; }
.row { display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }
)CSS";

std::string viewer_section(const ReportModel& m, const ReportInput& in) {
  ViewerInput v;
  v.max_points = in.max_map_points;
  v.three_dir = in.three_js_dir ? *in.three_js_dir : default_three_js_dir();
  for (const auto& s : m.runs) {  // the last map: compare runs the paper's method last
    if (s.run.has_map) {
      v.map = &s.run.map;
      v.map_label = s.run.mode;
    }
    ViewerTrack t{s.run.mode, s.color, {}};
    for (const auto& T : s.run.trajectory.poses) t.positions.push_back(T.translation());
    v.tracks.push_back(std::move(t));
  }
  return "<section id=\"map3d\"><h2>Map and trajectories, 3D</h2>\n" + viewer_html(v) + "</section>\n";
}

std::string header(const ReportModel& m) {
  std::string runs;
  for (const auto& s : m.runs) runs += (runs.empty() ? "" : ", ") + html_escape(s.run.dir.string());
  std::string notes;
  for (const auto& n : m.notes) notes += "<p class=\"note\">" + html_escape(n) + "</p>\n";
  return fmt::format(
      "<header><h1>{}</h1><p class=\"meta\">runs: {} &middot; ground truth: {} &middot; written by arbor "
      "report</p>\n{}</header>\n",
      html_escape(m.title), runs, m.gt ? html_escape(m.gt_label) : "none", notes);
}

/// Known modes first in the paper's order, then any others by name.
void sort_modes(std::vector<fs::path>& dirs) {
  const std::map<std::string, int> rank = {{"loam", 0}, {"lego", 1}, {"sc-ndt-icp", 2}};
  const auto key = [&](const fs::path& p) {
    const auto it = rank.find(p.filename().string());
    return std::make_pair(it == rank.end() ? 3 : it->second, p.filename().string());
  };
  std::sort(dirs.begin(), dirs.end(), [&](const fs::path& a, const fs::path& b) { return key(a) < key(b); });
}

}  // namespace

std::string build_report_html(const ReportInput& in) {
  const ReportModel m = build_model(in);
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<meta name=\"viewport\" "
      "content=\"width=device-width\"><title>{}</title>\n<script>{}</script>\n<style>{}</style></head>\n"
      "<body data-viewer=\"pending\">\n<pre id=\"js-errors\" hidden></pre>\n{}<div class=\"grid2\">\n{}{}"
      "</div>\n{}{}{}</body></html>\n",
      html_escape(m.title), kErrorRecorder, kStyle, header(m), top_view_section(m), viewer_section(m, in),
      error_section(m), table_section(m), timing_section(m));
}

void write_report(const ReportInput& in, const fs::path& html_out) {
  const std::string html = build_report_html(in);  // everything read and checked before the file opens
  io::write_file_atomically(html_out, html);
}

ReportInput report_input_for_dir(const fs::path& dir, const fs::path& ground_truth) {
  if (!fs::is_directory(dir)) throw io::FileError(dir, "", "no such directory");
  ReportInput in;
  fs::path name = fs::absolute(dir).lexically_normal();
  if (name.filename().empty()) name = name.parent_path();
  in.title = "ArborSLAM report: " + name.filename().string();
  if (!ground_truth.empty()) in.ground_truth = ground_truth;
  if (fs::exists(dir / "summary.json") || fs::exists(dir / "trajectory_tum.txt") ||
      fs::exists(dir / "trajectory.txt")) {
    in.run_dirs.push_back(dir);
    return in;
  }
  if (fs::exists(dir / "table1.json")) {
    in.table1_json = dir / "table1.json";
    const nlohmann::json t = read_json_file(dir / "table1.json");
    if (!t.is_object() || !t.contains("rows") || !t["rows"].is_array())
      throw io::FormatError(dir / "table1.json", "rows", "expected an array of Table 1 rows");
    for (const auto& row : t["rows"]) {
      if (!row.is_object() || !row.contains("algorithm") || !row["algorithm"].is_string())
        throw io::FormatError(dir / "table1.json", "rows", "a row without an algorithm name");
      in.run_dirs.push_back(dir / row["algorithm"].get<std::string>());
    }
    if (!in.ground_truth && t.contains("ground_truth") && t["ground_truth"].is_string() &&
        fs::is_regular_file(t["ground_truth"].get<std::string>()))
      in.ground_truth = t["ground_truth"].get<std::string>();
    if (t.contains("scene") && t["scene"].is_string()) in.title += " (" + t["scene"].get<std::string>() + ")";
    return in;
  }
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_directory() && fs::exists(entry.path() / "summary.json"))
      in.run_dirs.push_back(entry.path());
  if (in.run_dirs.empty())
    throw io::FileError(dir, "",
                        "neither a run directory (no summary.json) nor a compare directory (no table1.json, "
                        "no <mode>/summary.json)");
  sort_modes(in.run_dirs);
  return in;
}

fs::path write_report_for_dir(const fs::path& dir, const fs::path& ground_truth, const fs::path& html_out,
                              const fs::path& ground_truth_times) {
  ReportInput in = report_input_for_dir(dir, ground_truth);
  if (!ground_truth_times.empty()) in.ground_truth_times = ground_truth_times;
  const fs::path out = html_out.empty() ? dir / "report.html" : html_out;
  write_report(in, out);
  return out;
}

}  // namespace arbor::report
