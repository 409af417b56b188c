#pragma once
// The scans a command reads, from what the user named: a scan directory, a ROS 1 bag, or a ROS 2
// bag (its directory, or an .mcap or .db3 file).
#include <filesystem>
#include <memory>
#include <string>

#include "arbor/io/scan_source.hpp"

namespace arbor::cli {

/// A ROS 2 bag -> ros2::Bag2Scans, another directory -> io::ScanSequence, a .bag file ->
/// ros::BagScans; of a bag, `topic` (empty: the bag's only PointCloud2 topic). Throws io::ConfigError naming
/// --topic when one is given for a directory, io::FileError for anything else or a bag when built without
/// ROS, and what the sources throw.
std::unique_ptr<io::ScanSource> open_scan_input(const std::filesystem::path& input, const std::string& topic);

/// True for a path ending in .bag (any case).
bool is_bag_file(const std::filesystem::path& input);

/// Where the recording's other files (world.ply, poses.txt) sit: the directory itself, or the
/// directory holding the bag (file or ROS 2 bag directory).
std::filesystem::path recording_dir(const std::filesystem::path& input);

}  // namespace arbor::cli
