#pragma once
// Opening a bag for reading with rosbag's exceptions turned into io errors (internal to ros/).
#include <rosbag/bag.h>
#include <rosbag/message_instance.h>
#include <filesystem>
#include <memory>
#include <string>

namespace arbor::ros::detail {

/// Throws io::FileError for a missing or unreadable file, io::FormatError for anything rosbag
/// refuses (not a bag, unsupported version, truncated, unindexed, corrupt index).
std::unique_ptr<rosbag::Bag> open_bag(const std::filesystem::path& file);

/// Walks the record layout of a format 2.0 bag and throws io::FormatError (file, byte offset) for a
/// record whose header or data length overruns the file, or a chunk whose uncompressed size is
/// implausible: rosbag would allocate such sizes before checking them. Other files pass unchecked.
void check_bag_records(const std::filesystem::path& file);
/// Throws io::FormatError(file, where) when the serialised bytes of a PointCloud2 message `m` have
/// an array length prefix (fields, frame_id, data) running past the message: roscpp would allocate it.
void check_point_cloud2_message(const rosbag::MessageInstance& m, const std::filesystem::path& file,
                                const std::string& where);
/// For a catch block around rosbag calls: rethrows io errors unchanged and anything else from
/// rosbag or deserialisation as io::FormatError(file, where, "corrupt bag: ...").
[[noreturn]] void rethrow_as_format_error(const std::filesystem::path& file, const std::string& where);

}  // namespace arbor::ros::detail
