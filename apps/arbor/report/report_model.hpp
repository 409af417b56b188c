#pragma once
// The report's data once read and scored: what every section of the page draws from.
#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "arbor/core/trajectory.hpp"
#include "arbor/eval/evaluate.hpp"
#include "report.hpp"
#include "run_data.hpp"

namespace arbor::report {

struct ScoredRun {
  RunData run;
  std::string color;                         ///< CSS colour of the mode in every figure
  std::optional<eval::EvalReport> eval;      ///< against the ground truth, when there is one
  std::vector<Eigen::Vector3d> positions;    ///< aligned onto the ground truth when scored
  std::vector<LoopSegment> loops;            ///< accepted loops, aligned the same way
  std::vector<Eigen::Vector2d> error_curve;  ///< (ground-truth distance m, APE m) per matched pose
};

/// One row of Table 1; the optional figures are "-" when unknown.
struct TableRow {
  std::string scene, algorithm;
  double length_m = 0.0, time_s = 0.0, cpu_percent = 0.0;
  std::optional<double> rmse_m, std_m, map_error_m;
  std::size_t loops_accepted = 0;
};

struct ReportModel {
  std::string title;
  std::vector<ScoredRun> runs;
  std::optional<Trajectory> gt;
  std::string gt_label;
  std::vector<TableRow> table;
  std::string table_source;        ///< where Table 1 came from
  std::vector<std::string> notes;  ///< shown at the top of the page
};

/// Reads and scores everything `in` names (see write_report for the errors).
ReportModel build_model(const ReportInput& in);

/// The page's sections, each an HTML fragment.
std::string top_view_section(const ReportModel& m);
std::string error_section(const ReportModel& m);
std::string table_section(const ReportModel& m);
std::string timing_section(const ReportModel& m);

}  // namespace arbor::report
