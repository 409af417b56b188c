#include "scan_feed.hpp"

#include <cmath>

#include "arbor/frontend/scan_check.hpp"
#include "arbor/io/error.hpp"

namespace arbor::cli {

std::optional<PointCloud> usable_scan(const io::ScanSource& seq, std::size_t i,
                                      std::optional<double> last_stamp_s,
                                      const frontend::LidarFrontendConfig& config, SkipCounts& skips,
                                      WarningLog& log) {
  const auto skip = [&](const char* reason, const std::string& why) -> std::optional<PointCloud> {
    skips.skip(reason);
    log.warn(i, fmt::format("skipped ({}): {}", reason, why));
    return std::nullopt;
  };
  PointCloud scan;
  try {
    scan = seq.read(i);
  } catch (const io::IoError& e) {
    return skip("unreadable", e.what());
  }
  if (!std::isfinite(scan.stamp_s)) return skip("non_finite", "non-finite stamp");
  if (last_stamp_s && !(scan.stamp_s > *last_stamp_s))
    return skip("stamp_not_increasing", fmt::format("stamp {:.6f} s is not after the last scan's ({:.6f} s)",
                                                    scan.stamp_s, *last_stamp_s));
  frontend::ScanCheckConfig checks = config.scan_check;
  checks.beams = config.kind == frontend::FrontendKind::Lego;  // the dense front end needs no beam table
  const frontend::ScanCheck check = frontend::check_scan(scan, config.sensor, checks);
  if (check.problem != frontend::ScanProblem::None)
    return skip(frontend::to_string(check.problem), check.message);
  if (check.non_finite_points > 0) {
    skips.non_finite_points += check.non_finite_points;
    log.warn(i, fmt::format("dropped {} points with a NaN/Inf coordinate", check.non_finite_points));
    return frontend::drop_non_finite(scan);
  }
  return scan;
}

}  // namespace arbor::cli
