#pragma once
// What the report reads back from a run directory that `arbor run` or `arbor compare` wrote: the
// trajectory, the summary, the loop list, the pose graph's keyframe poses and the map. Every reader
// is the io/ one; only loops.csv, which exists nowhere else, is parsed here.
#include <Eigen/Core>

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/core/trajectory.hpp"

namespace arbor::report {

/// One row of loops.csv (only the columns the report uses).
struct LoopRow {
  std::size_t query = 0, match = 0;  ///< keyframe ids (pose-graph node ids)
  double query_stamp_s = 0.0, match_stamp_s = 0.0;
  bool accepted = false;
};

/// A segment between the query and the match of an accepted loop, in the run's map frame.
using LoopSegment = std::pair<Eigen::Vector3d, Eigen::Vector3d>;

struct RunData {
  std::filesystem::path dir;
  std::string mode;                       ///< summary.json's "mode", else the folder's name
  std::filesystem::path trajectory_file;  ///< trajectory_tum.txt (stamped) or trajectory.txt
  Trajectory trajectory;
  nlohmann::json summary;      ///< checked: length_m, wall_time_s, cpu_percent, stage_ms_mean, loops.accepted
  std::vector<LoopRow> loops;  ///< empty when loops.csv is absent
  std::vector<LoopSegment> loop_segments;  ///< of the accepted loops whose poses were found
  bool has_map = false;
  PointCloud map;  ///< map.pcd (or map.ply), in the frame of the trajectory
};

/// Reads a run directory. Requires summary.json and trajectory_tum.txt or trajectory.txt; loops.csv,
/// graph.g2o and map.pcd / map.ply are optional. Throws io::FileError (not a run directory, a
/// missing required file) and io::FormatError (a file the io/ readers reject, summary.json not JSON
/// or without a required field, a malformed loops.csv).
RunData load_run_dir(const std::filesystem::path& dir);

/// loops.csv as `arbor run` writes it: a header naming the columns, then one row per proposal.
/// Columns are found by name (query, match, query_stamp_s, match_stamp_s, accepted).
std::vector<LoopRow> read_loops_csv(const std::filesystem::path& file);

/// A ground-truth trajectory: TUM, or KITTI stamped by `times` when given (its count must match),
/// else by a times.txt beside it, else by the first of `fallback_times` (the runs' input
/// sequences) that holds one stamp per pose; untimed when none fits (then paired by index).
Trajectory read_ground_truth(const std::filesystem::path& file,
                             const std::optional<std::filesystem::path>& times = {},
                             const std::vector<std::filesystem::path>& fallback_times = {});

/// The number at `pointer` (a JSON pointer such as "/loops/accepted") of a summary or table file;
/// io::FormatError naming `file` and the key when it is absent or not a finite number.
double json_number(const nlohmann::json& j, const std::string& pointer, const std::filesystem::path& file);

/// The same for a count: a whole number >= 0.
std::size_t json_count(const nlohmann::json& j, const std::string& pointer,
                       const std::filesystem::path& file);

/// Parses a JSON file; io::FileError when unreadable, io::FormatError when it is not JSON.
nlohmann::json read_json_file(const std::filesystem::path& file);

}  // namespace arbor::report
