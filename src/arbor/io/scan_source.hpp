#pragma once
// Where the scans of a run come from, read one at a time in stamp order: a scan directory
// (ScanSequence), a ROS1 bag topic (ros::BagScans), ... The apps take any of them.
#include <cstddef>
#include <string>

#include "arbor/core/point_cloud.hpp"

namespace arbor::io {

class ScanSource {
 public:
  virtual ~ScanSource() = default;

  virtual std::size_t size() const = 0;
  /// Stamp of scan i in seconds, non-decreasing in i. Throws std::out_of_range for i >= size().
  virtual double stamp_s(std::size_t i) const = 0;
  /// True when the stamps come from the data (times.txt, message headers), not a nominal rate.
  virtual bool has_times() const = 0;
  /// Scan i with its stamp_s set. Throws std::out_of_range, io errors for bad data.
  virtual PointCloud read(std::size_t i) const = 0;
  /// What to call the source in messages and reports: a directory, or "file.bag:/topic".
  virtual std::string name() const = 0;
  /// One line for `arbor info` and logs: kind, scan count, first and last item or stamp range.
  virtual std::string describe() const = 0;
};

}  // namespace arbor::io
