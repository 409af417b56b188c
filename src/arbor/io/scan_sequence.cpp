#include "arbor/io/scan_sequence.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <stdexcept>
#include <string>
#include <system_error>

#include "arbor/io/error.hpp"
#include "arbor/io/natural_sort.hpp"
#include "arbor/io/point_cloud_io.hpp"
#include "arbor/io/trajectory_io.hpp"

namespace arbor::io {
namespace {

namespace fs = std::filesystem;

constexpr double kDefaultPeriodS = 0.1;  // KITTI's Velodyne, and most spinning LiDARs, run at 10 Hz

std::string lower_extension(const fs::path& file) {
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Every scan file of `dir` in natural order. Mixing formats is refused rather than guessed at:
// a stray export of another format usually means the directory is not what the user thinks.
std::vector<fs::path> list_scans(const fs::path& dir, const fs::path& root) {
  std::vector<fs::path> scans;
  std::map<std::string, std::size_t> by_extension;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec) || !is_point_cloud_file(it->path())) continue;
    scans.push_back(it->path());
    ++by_extension[lower_extension(it->path())];
  }
  if (ec) throw FileError(dir, "", "cannot list the directory: " + ec.message());
  if (scans.empty()) {
    throw FileError(root, "", "no scans found in " + dir.string() + " (expected .bin, .pcd or .ply files)");
  }
  if (by_extension.size() > 1) {
    std::string found;
    for (const auto& [ext, count] : by_extension) {
      found += (found.empty() ? "" : ", ") + std::to_string(count) + " " + ext;
    }
    throw FormatError(dir, "", "mixed scan formats (" + found + "), expected files of one format");
  }
  std::sort(scans.begin(), scans.end(), [](const fs::path& a, const fs::path& b) {
    return natural_less(a.filename().string(), b.filename().string());
  });
  return scans;
}

std::vector<double> read_stamps(const fs::path& times_file, std::size_t scan_count) {
  std::vector<double> stamps = read_times(times_file);
  if (stamps.size() != scan_count) {
    throw FormatError(times_file, "",
                      "has " + std::to_string(stamps.size()) + " time stamps but the sequence has " +
                          std::to_string(scan_count) + " scans");
  }
  // Every consumer (the front end first) needs time to run forwards; say where it does not.
  for (std::size_t i = 1; i < stamps.size(); ++i)
    if (stamps[i] < stamps[i - 1])
      throw FormatError(times_file, at_line(i + 1),
                        "time stamp " + std::to_string(stamps[i]) + " is before the previous one (" +
                            std::to_string(stamps[i - 1]) + ")");
  return stamps;
}

}  // namespace

ScanSequence::ScanSequence(const fs::path& dir) : root_(dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw FileError(dir, "", fs::exists(dir, ec) ? "is not a directory" : "does not exist");
  }
  // KITTI keeps the scans in velodyne/ and times.txt one level up; `arbor simulate --format pcd`
  // writes pcd/ (with ring and per-point time fields, which KITTI's .bin cannot carry, so pcd/ wins
  // when both are there); a plain directory holds both scans and times.txt.
  fs::path scan_dir = dir;
  for (const char* sub : {"pcd", "velodyne"})
    if (fs::is_directory(dir / sub, ec)) {
      scan_dir = dir / sub;
      break;
    }
  paths_ = list_scans(scan_dir, dir);
  const fs::path times_file = dir / "times.txt";
  if (fs::exists(times_file, ec)) {
    stamps_s_ = read_stamps(times_file, paths_.size());
    has_times_ = true;
  } else {
    stamps_s_.resize(paths_.size());
    for (std::size_t i = 0; i < paths_.size(); ++i) stamps_s_[i] = static_cast<double>(i) * kDefaultPeriodS;
  }
}

void ScanSequence::check_index(std::size_t i) const {
  if (i >= paths_.size()) {
    throw std::out_of_range("ScanSequence: scan " + std::to_string(i) + " requested, " + root_.string() +
                            " has " + std::to_string(paths_.size()));
  }
}

const fs::path& ScanSequence::path(std::size_t i) const {
  check_index(i);
  return paths_[i];
}

double ScanSequence::stamp_s(std::size_t i) const {
  check_index(i);
  return stamps_s_[i];
}

PointCloud ScanSequence::read(std::size_t i) const {
  check_index(i);
  PointCloud cloud = read_point_cloud(paths_[i]);
  cloud.stamp_s = stamps_s_[i];
  return cloud;
}

std::string ScanSequence::describe() const {
  return "scan sequence: " + std::to_string(size()) + " scans, " + paths_.front().filename().string() +
         " .. " + paths_.back().filename().string();
}

}  // namespace arbor::io
