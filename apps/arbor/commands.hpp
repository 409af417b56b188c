#pragma once
// Each subcommand lives in its own file and registers itself on the root CLI11 app.
// The returned callback runs the command and returns the process exit code.
#include <CLI/CLI.hpp>
#include <functional>

namespace arbor::cli {

using Runner = std::function<int()>;

/// `arbor eval`: scores an estimated trajectory against ground truth.
Runner register_eval(CLI::App& app);

/// `arbor info`: describes and validates a point cloud, scan directory, trajectory or GNSS file.
Runner register_info(CLI::App& app);

/// `arbor simulate`: a simulated orchard/vineyard recording with ground truth.
Runner register_simulate(CLI::App& app);

/// `arbor run`: SLAM on a scan directory.
Runner register_run(CLI::App& app);

/// `arbor loops`: loop detection and verification scored against ground truth.
Runner register_loops(CLI::App& app);
/// `arbor compare`: the paper's Table 1, every mode on one recording against ground truth.
Runner register_compare(CLI::App& app);
/// `arbor report`: the HTML report of a run or compare directory.
Runner register_report(CLI::App& app);
/// `arbor localize`: a recording localised in a saved map bundle.
Runner register_localize(CLI::App& app);
/// `arbor sensor fit`: a sensor file estimated from a recording's scans.
Runner register_sensor(CLI::App& app);

}  // namespace arbor::cli
