// `arbor report`: the HTML report of a run directory or of a compare directory.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "report/report.hpp"

namespace arbor::cli {
namespace {

struct ReportOptions {
  std::string dir, gt, gt_times, out;
};

int run_report(const ReportOptions& o) {
  const std::filesystem::path written = report::write_report_for_dir(o.dir, o.gt, o.out, o.gt_times);
  std::cout << "report: " << written.string() << " (" << std::filesystem::file_size(written) / 1024
            << " KiB)\n";
  return 0;
}

}  // namespace

Runner register_report(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  auto* sub = app.add_subcommand(
      "report",
      "Write one self-contained HTML page (opens offline) from what `arbor run` or `arbor compare` wrote: "
      "top view with loop closures, error over distance, Table 1, per-stage timing, 3D map viewer");
  sub->add_option("dir", o->dir, "A run directory (summary.json in it) or a compare directory (table1.json)")
      ->required();
  sub->add_option("--gt", o->gt,
                  "Ground-truth trajectory, TUM or KITTI (a times.txt beside it stamps it); default: the "
                  "one table1.json names, when it exists");
  sub->add_option("--gt-times", o->gt_times,
                  "Stamps of a KITTI ground truth (default: a times.txt beside it, or the runs' input's)");
  sub->add_option("--out", o->out, "The HTML file to write (default: DIR/report.html)");
  return [o] { return run_report(*o); };
}

}  // namespace arbor::cli
