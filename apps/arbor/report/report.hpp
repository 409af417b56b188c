#pragma once
// The visual report of one run or of a comparison (`arbor report`, and `--report` of run/compare):
// one self-contained HTML page built from the files the runs wrote, so it also works on old outputs.
// It holds the top view of the trajectories against the ground truth with the accepted loops (the
// paper's Fig. 10), the position error over distance travelled, Table 1, the per-stage timings and
// a 3D viewer of the map (three.js inlined; no network needed to open it).
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace arbor::report {

struct ReportInput {
  std::vector<std::filesystem::path> run_dirs;        ///< one per mode, in the order to show them
  std::optional<std::filesystem::path> ground_truth;  ///< TUM or KITTI (times.txt beside it, if any)
  std::optional<std::filesystem::path>
      ground_truth_times;                            ///< stamps of a KITTI ground truth (as --gt-times)
  std::optional<std::filesystem::path> table1_json;  ///< from `arbor compare`; else Table 1 is computed
  std::string title = "ArborSLAM report";
  std::optional<std::filesystem::path> three_js_dir;  ///< default: default_three_js_dir()
  std::size_t max_map_points = 300000;                ///< the 3D viewer's map is thinned to this
};

/// Reads every input, builds the page and writes it to `html_out` through a temporary file and a
/// rename, so nothing is written when an input is bad. Throws io::FileError / io::FormatError naming
/// the file (missing trajectory or summary.json, corrupt files, a run that cannot be scored against
/// the ground truth) and io::ConfigError for an empty run list. A missing three.js is not an
/// error: the page then says so in place of the 3D viewer.
void write_report(const ReportInput& in, const std::filesystem::path& html_out);

/// The page as text (what write_report writes).
std::string build_report_html(const ReportInput& in);

/// What `dir` holds, as a ReportInput: a run directory (summary.json in it), or a compare directory
/// (table1.json and/or <mode>/summary.json folders; table1.json's order, else loam, lego, sc-ndt-icp,
/// then the rest by name). The ground truth is `ground_truth` when not empty, else table1.json's
/// "ground_truth" when that file exists. Throws io::FileError when `dir` is neither.
ReportInput report_input_for_dir(const std::filesystem::path& dir,
                                 const std::filesystem::path& ground_truth = {});

/// The one call for `--report`: report_input_for_dir + write_report into `html_out` (default
/// DIR/report.html); `ground_truth_times` stamps a KITTI ground truth (compare's --gt-times; without
/// it a times.txt beside the ground truth or in the runs' input is used). Returns the path written.
std::filesystem::path write_report_for_dir(const std::filesystem::path& dir,
                                           const std::filesystem::path& ground_truth = {},
                                           const std::filesystem::path& html_out = {},
                                           const std::filesystem::path& ground_truth_times = {});

}  // namespace arbor::report
