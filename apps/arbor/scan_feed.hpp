#pragma once
// What `arbor run` and `arbor localize` share about feeding scans: warnings rate-limited per
// kind, skipped scans counted by reason, and the checks a scan passes before the pipeline sees it.
#include <fmt/format.h>

#include <cctype>
#include <cstddef>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "arbor/core/point_cloud.hpp"
#include "arbor/frontend/lidar_frontend.hpp"
#include "arbor/io/scan_source.hpp"

namespace arbor::cli {

// One line per distinct problem on stderr, not one per scan: a kind (the message without its
// numbers) is printed the 1st, 10th, 100th, ... time, with the count, and flush() prints the
// totals of the kinds that were held back, each with its last message whole (the kind alone has
// lost its figures and the digits of sensor names).
class WarningLog {
 public:
  void warn(std::size_t frame, const std::string& message) {
    Seen& seen = counts_[kind_of(message)];
    const std::size_t n = ++seen.count;
    seen.last_frame = frame;
    seen.last_message = message;
    if (n != next_print(n)) return;
    std::cerr << fmt::format("arbor: warning: frame {}: {}{}\n", frame, message,
                             n > 1 ? fmt::format(" ({} times so far)", n) : "");
  }
  void flush() const {
    for (const auto& [kind, seen] : counts_)
      if (seen.count > 1 && seen.count != next_print(seen.count))
        std::cerr << fmt::format("arbor: warning: {} times in all, the last at frame {}: {}\n", seen.count,
                                 seen.last_frame, seen.last_message);
  }

 private:
  static std::size_t next_print(std::size_t n) {
    std::size_t p = 1;
    while (p * 10 <= n) p *= 10;
    return p;
  }
  static std::string kind_of(const std::string& message) {
    std::string k;
    for (char c : message)
      if (!std::isdigit(static_cast<unsigned char>(c)) && c != '.') k += c;
    return k;
  }
  struct Seen {
    std::size_t count = 0;
    std::size_t last_frame = 0;
    std::string last_message;
  };
  std::map<std::string, Seen> counts_;
};

struct SkipCounts {
  std::map<std::string, std::size_t> by_reason{
      {"empty", 0},      {"too_few_points", 0}, {"stamp_not_increasing", 0},
      {"unreadable", 0}, {"wrong_sensor", 0},   {"non_finite", 0}};
  std::size_t total = 0, predicted_only = 0, non_finite_points = 0;
  void skip(const std::string& reason) {
    ++by_reason[reason];
    ++total;
  }
  nlohmann::json json() const {
    nlohmann::json j(by_reason);
    j["total"] = total;
    return j;
  }
};

/// Scan i of `seq` ready for the front end, or nullopt when it is skipped (counted in `skips`,
/// warned about in `log`): unreadable, a non-finite stamp or one not after `last_stamp_s`, or a scan
/// that fails frontend::check_scan; non-finite points dropped (counted).
std::optional<PointCloud> usable_scan(const io::ScanSource& seq, std::size_t i,
                                      std::optional<double> last_stamp_s,
                                      const frontend::LidarFrontendConfig& config, SkipCounts& skips,
                                      WarningLog& log);

}  // namespace arbor::cli
