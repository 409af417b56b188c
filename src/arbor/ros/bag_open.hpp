#pragma once
// Opening a bag for reading with rosbag's exceptions turned into io errors (internal to ros/).
#include <rosbag/bag.h>
#include <filesystem>
#include <memory>
#include <string>

namespace arbor::ros::detail {

/// Throws io::FileError for a missing or unreadable file, io::FormatError for anything rosbag
/// refuses (not a bag, unsupported version, truncated, unindexed, corrupt index).
std::unique_ptr<rosbag::Bag> open_bag(const std::filesystem::path& file);

/// For a catch block around rosbag calls: rethrows io errors unchanged and anything else from
/// rosbag or deserialisation as io::FormatError(file, where, "corrupt bag: ...").
[[noreturn]] void rethrow_as_format_error(const std::filesystem::path& file, const std::string& where);

}  // namespace arbor::ros::detail
