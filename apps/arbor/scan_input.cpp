#include "scan_input.hpp"

#include <algorithm>
#include <cctype>
#include <system_error>

#include "arbor/io/error.hpp"
#include "arbor/io/scan_sequence.hpp"
#include "arbor/ros2/bag2.hpp"
#include "arbor/ros2/bag2_scans.hpp"
#ifdef ARBOR_HAVE_ROS
#include "arbor/ros/bag_reader.hpp"
#endif

namespace arbor::cli {

namespace fs = std::filesystem;

bool is_bag_file(const fs::path& input) {
  std::string ext = input.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".bag";
}

std::unique_ptr<io::ScanSource> open_scan_input(const fs::path& input, const std::string& topic) {
  std::error_code ec;
  if (ros2::is_bag2(input)) return std::make_unique<ros2::Bag2Scans>(input, topic);
  if (fs::is_directory(input, ec)) {
    if (!topic.empty())
      throw io::ConfigError("--topic", "", "is for a bag; " + input.string() + " is a scan directory");
    return std::make_unique<io::ScanSequence>(input);
  }
  if (!fs::exists(input, ec)) throw io::FileError(input, "", "does not exist");
  if (!is_bag_file(input)) {
    throw io::FileError(
        input, "", "is neither a scan directory nor a bag (ROS 1 .bag; ROS 2 .mcap, .db3 or its directory)");
  }
#ifdef ARBOR_HAVE_ROS
  return std::make_unique<ros::BagScans>(input, topic);
#else
  throw io::FileError(input, "", "is a ROS1 bag, but arbor was built without ROS");
#endif
}

fs::path recording_dir(const fs::path& input) {
  std::error_code ec;
  // A ROS 2 bag directory sits inside its recording (`arbor simulate --format mcap` writes scans/).
  const bool bag_dir =
      fs::is_directory(input, ec) && ros2::is_bag2(input) && !fs::exists(input / "poses.txt", ec);
  if (fs::is_directory(input, ec) && !bag_dir) return input;
  const fs::path parent = input.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

}  // namespace arbor::cli
