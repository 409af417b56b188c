// The figures and tables of the page, drawn from a ReportModel.
#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "report_model.hpp"
#include "svg_plot.hpp"

namespace arbor::report {
namespace {

Eigen::Vector2d xy(const Eigen::Vector3d& p) { return {p.x(), p.y()}; }

std::vector<Eigen::Vector2d> xy_of(const std::vector<Eigen::Vector3d>& positions) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(positions.size());
  for (const auto& p : positions) out.push_back(xy(p));
  return out;
}

std::string cell(const std::optional<double>& v, const char* format) {
  return v ? fmt::format(fmt::runtime(format), *v) : std::string("-");
}

/// The relative change against LeGO-LOAM's row, as compare_command.cpp prints it.
std::string versus(const std::optional<double>& value, const std::optional<double>& base) {
  if (!value || !base || !(*base > 0.0)) return "";
  return fmt::format("{:+.1f} %", 100.0 * (*value - *base) / *base);
}

/// Stage names in pipeline order; keys the summary has beyond these follow, by name.
std::vector<std::string> stage_order(const ReportModel& m) {
  std::vector<std::string> order = {"deskew",   "projection", "ground",       "segmentation", "features",
                                    "odometry", "mapping",    "loop_closure", "optimization"};
  std::vector<std::string> present;
  for (const auto& name : order)
    for (const auto& s : m.runs)
      if (s.run.summary["stage_ms_mean"].contains(name)) {
        present.push_back(name);
        break;
      }
  for (const auto& s : m.runs)
    for (const auto& [name, v] : s.run.summary["stage_ms_mean"].items())
      if (std::find(present.begin(), present.end(), name) == present.end()) present.push_back(name);
  return present;
}

}  // namespace

std::string top_view_section(const ReportModel& m) {
  PlotRange range{1e300, -1e300, 1e300, -1e300};
  if (m.gt)
    for (const auto& T : m.gt->poses) range.include(T.translation().x(), T.translation().y());
  for (const auto& s : m.runs) {
    for (const auto& p : s.positions) range.include(p.x(), p.y());
    for (const auto& [q, c] : s.loops) {
      range.include(q.x(), q.y());
      range.include(c.x(), c.y());
    }
  }
  range.pad(0.05);
  SvgPlot plot(620, 480, range, true);
  plot.axes("x (m)", "y (m)");
  std::vector<LegendEntry> legend;
  if (m.gt) {
    std::vector<Eigen::Vector2d> gt;
    for (const auto& T : m.gt->poses) gt.push_back(xy(T.translation()));
    plot.polyline(gt, "#222", 2.0, true, "gt");
    legend.push_back({"ground truth", "#222", true});
  }
  std::size_t total_loops = 0;
  for (const auto& s : m.runs) {
    plot.polyline(xy_of(s.positions), s.color, 1.6, false, "trajectory");
    for (const auto& [q, c] : s.loops) plot.segment(xy(q), xy(c), s.color, 1.2, "loop");
    total_loops += s.loops.size();
    legend.push_back({fmt::format("{} ({} loops)", s.run.mode, s.loops.size()), s.color, false});
  }
  if (!m.runs.empty() && !m.runs.front().positions.empty())
    plot.marker(xy(m.runs.front().positions.front()), "#000", 4, "start");
  plot.legend(legend);
  return fmt::format(
      "<section id=\"top-view\"><h2>Trajectories, top view</h2>\n{}<p class=\"caption\">x-y of every mode{}; "
      "straight segments join the query and the match of each accepted loop closure ({} in all), as in the "
      "paper's Fig. 10.</p></section>\n",
      plot.str("top-view-svg", "Top view of the trajectories and loop closures"),
      m.gt ? " after SE(3) alignment onto the ground truth (dashed)" : " as estimated", total_loops);
}

std::string error_section(const ReportModel& m) {
  if (!m.gt)
    return "<section id=\"errors\"><h2>Position error over distance</h2><p class=\"note\">No ground truth: "
           "nothing to compare against.</p></section>\n";
  PlotRange range{0.0, 1e-3, 0.0, 1e-3};
  for (const auto& s : m.runs)
    for (const auto& e : s.error_curve) range.include(e.x(), e.y());
  range.y1 *= 1.08;
  SvgPlot plot(1240, 320, range, false);
  plot.axes("distance travelled along the ground truth (m)", "APE (m)");
  std::vector<LegendEntry> legend;
  for (const auto& s : m.runs) {
    plot.polyline(s.error_curve, s.color, 1.5, false, "error");
    legend.push_back({fmt::format("{}: RMSE {:.3f} m", s.run.mode, s.eval->paper.rmse_m), s.color, false});
  }
  plot.legend(legend);
  return fmt::format(
      "<section id=\"errors\"><h2>Position error over distance</h2>\n{}<p class=\"caption\">Absolute "
      "position error of each matched pose after SE(3) Umeyama alignment onto the ground truth ({}), as "
      "<code>arbor eval</code> computes it.</p></section>\n",
      plot.str("error-svg", "Position error over distance travelled"), m.gt_label);
}

std::string table_section(const ReportModel& m) {
  std::optional<double> lego_rmse, lego_std;
  for (const auto& r : m.table)
    if (r.algorithm == "lego") {
      lego_rmse = r.rmse_m;
      lego_std = r.std_m;
    }
  std::string rows;
  for (const auto& r : m.table)
    rows += fmt::format(
        "<tr class=\"table1-row\" data-algorithm=\"{0}\"><td>{1}</td><td>{0}</td><td>{2:.1f}</td><td>{3:.1f}"
        "</td><td>{4:.0f}</td><td>{5}</td><td>{6}</td><td>{7}</td><td>{8}</td><td>{9}</td><td>{10}</td></"
        "tr>\n",
        html_escape(r.algorithm), html_escape(r.scene), r.length_m, r.time_s, r.cpu_percent,
        cell(r.rmse_m, "{:.3f}"), cell(r.std_m, "{:.3f}"), r.loops_accepted, versus(r.rmse_m, lego_rmse),
        versus(r.std_m, lego_std), cell(r.map_error_m, "{:.3f}"));
  return fmt::format(
      "<section id=\"table1\"><h2>Table 1</h2>\n<table class=\"data\"><thead><tr><th>Scene</th><th>Algorithm"
      "</th><th>Length (m)</th><th>Time (s)</th><th>CPU Rate (%)</th><th>RMSE (m)</th><th>STD (m)</th><th>"
      "loops</th><th>RMSE vs lego</th><th>STD vs lego</th><th>map error (m)</th></tr></thead>\n<tbody>\n{}"
      "</tbody></table>\n<p class=\"caption\">RMSE and STD are the paper's eq. 7 and 8 over the APE. Source: "
      "{}.</p></section>\n",
      rows, html_escape(m.table_source));
}

std::string timing_section(const ReportModel& m) {
  const std::vector<std::string> stages = stage_order(m);
  std::vector<std::pair<std::string, std::string>> series;
  std::vector<std::vector<double>> values;
  std::string head = "<th>stage (mean ms per frame)</th>", body;
  for (const auto& s : m.runs) {
    series.emplace_back(s.run.mode, s.color);
    head += "<th>" + html_escape(s.run.mode) + "</th>";
    std::vector<double> v;
    for (const auto& st : stages) {
      const auto& stage = s.run.summary["stage_ms_mean"];
      v.push_back(stage.contains(st) ? stage[st].get<double>() : 0.0);
    }
    values.push_back(v);
  }
  for (std::size_t k = 0; k < stages.size(); ++k) {
    body += "<tr><td>" + html_escape(stages[k]) + "</td>";
    for (const auto& v : values) body += fmt::format("<td>{:.2f}</td>", v[k]);
    body += "</tr>\n";
  }
  body += "<tr class=\"total\"><td>whole frame (mean / p95)</td>";
  for (const auto& s : m.runs) {
    const auto& f = s.run.summary.value("ms_per_frame", nlohmann::json::object());
    const bool ok = f.contains("mean") && f["mean"].is_number() && f.contains("p95") && f["p95"].is_number();
    body += ok ? fmt::format("<td>{:.2f} / {:.2f}</td>", f["mean"].get<double>(), f["p95"].get<double>())
               : std::string("<td>-</td>");
  }
  body += "</tr>\n";
  return fmt::format(
      "<section id=\"timing\"><h2>Per-stage timing</h2>\n<div class=\"row\">{}<table "
      "class=\"data\"><thead><tr>"
      "{}</tr></thead><tbody>\n{}</tbody></table></div><p class=\"caption\">Mean milliseconds per frame of "
      "each stage (summary.json's stage_ms_mean), on the machine that ran them.</p></section>\n",
      bar_chart_svg("timing-svg", "Per-stage timing", stages, series, values, "ms per frame"), head, body);
}

}  // namespace arbor::report
