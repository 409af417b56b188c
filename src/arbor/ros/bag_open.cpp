#include "arbor/ros/bag_open.hpp"

#include <console_bridge/console.h>
#include <exception>
#include <fstream>
#include <system_error>

#include "arbor/io/error.hpp"

namespace arbor::ros::detail {

namespace fs = std::filesystem;

std::unique_ptr<rosbag::Bag> open_bag(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw io::FileError(file, "", "does not exist");
  if (fs::is_directory(file, ec)) throw io::FileError(file, "", "is a directory, expected a ROS1 bag");
  if (!std::ifstream(file, std::ios::binary)) throw io::FileError(file, "", "cannot be opened for reading");
  // rosbag reports through console_bridge as well as by throwing; the exception is what we report,
  // so its console lines would only repeat it (and break the CLI's one-line errors).
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  check_bag_records(file);
  auto bag = std::make_unique<rosbag::Bag>();
  try {
    bag->open(file.string(), rosbag::bagmode::Read);
  } catch (...) {
    rethrow_as_format_error(file, "");
  }
  return bag;
}

void rethrow_as_format_error(const fs::path& file, const std::string& where) {
  try {
    throw;
  } catch (const io::IoError&) {
    throw;
  } catch (const rosbag::BagUnindexedException&) {
    throw io::FormatError(file, where,
                          "ROS1 bag without an index (truncated, or not closed by the recorder)");
  } catch (const std::exception& e) {
    throw io::FormatError(
        file, where, std::string("not a readable ROS1 bag (not a bag, truncated or corrupt): ") + e.what());
  }
}

}  // namespace arbor::ros::detail
