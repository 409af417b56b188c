#pragma once
// A directory of LiDAR scans read one at a time: a KITTI sequence directory (velodyne/*.bin,
// optional times.txt beside velodyne/), a simulator recording (pcd/*.pcd, preferred over its
// velodyne/ when both exist, times.txt beside), or a plain directory of .bin, .pcd or .ply scans
// (optional times.txt inside it). Scans are ordered by natural sort of their file names.
#include <cstddef>
#include <filesystem>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/io/scan_source.hpp"

namespace arbor::io {

class ScanSequence : public ScanSource {
 public:
  /// Lists the scans. Throws FileError when `dir` is not a directory or holds no scan, FormatError
  /// when scans of more than one format are mixed, or times.txt has a bad line or a line count
  /// other than the scan count.
  explicit ScanSequence(const std::filesystem::path& dir);

  std::size_t size() const override { return paths_.size(); }
  /// Throws std::out_of_range for i >= size().
  const std::filesystem::path& path(std::size_t i) const;
  /// From times.txt, or i * 0.1 s (a 10 Hz sensor) without one. Throws std::out_of_range.
  double stamp_s(std::size_t i) const override;
  /// True when the stamps come from a times.txt.
  bool has_times() const override { return has_times_; }
  /// Reads scan i with read_point_cloud and sets its stamp_s.
  PointCloud read(std::size_t i) const override;
  /// The directory given to the constructor.
  const std::filesystem::path& root() const { return root_; }
  /// The directory.
  std::string name() const override { return root_.string(); }
  /// "scan sequence: N scans, first .. last".
  std::string describe() const override;

 private:
  void check_index(std::size_t i) const;

  std::filesystem::path root_;
  std::vector<std::filesystem::path> paths_;
  std::vector<double> stamps_s_;
  bool has_times_ = false;
};

}  // namespace arbor::io
