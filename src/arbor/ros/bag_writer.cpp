#include "arbor/ros/bag_writer.hpp"

#include <console_bridge/console.h>
#include <rosbag/bag.h>
#include <unistd.h>
#include <stdexcept>
#include <system_error>

#include "arbor/io/error.hpp"

namespace arbor::ros {

namespace fs = std::filesystem;

struct BagWriter::Impl {
  fs::path file, temporary;
  std::string topic, frame_id;
  PointCloud2Layout layout = PointCloud2Layout::Ouster;
  rosbag::Bag bag;
  double last_stamp_s = -1.0;
  bool open = false;
  bool committed = false;
};

BagWriter::BagWriter(const fs::path& bag_file, std::string topic, PointCloud2Layout layout,
                     BagCompression compression, std::string frame_id)
    : impl_(std::make_unique<Impl>()) {
  impl_->file = bag_file;
  // Same directory, so the final rename is atomic; the pid keeps concurrent writers apart.
  impl_->temporary = bag_file;
  impl_->temporary += ".tmp-" + std::to_string(::getpid());
  impl_->topic = std::move(topic);
  impl_->frame_id = std::move(frame_id);
  impl_->layout = layout;
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);  // errors are thrown instead
  try {
    impl_->bag.open(impl_->temporary.string(), rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    throw io::FileError(bag_file, "", std::string("cannot write a bag: ") + e.what());
  }
  impl_->open = true;
  switch (compression) {
    case BagCompression::Lz4:
      impl_->bag.setCompression(rosbag::compression::LZ4);
      break;
    case BagCompression::Bz2:
      impl_->bag.setCompression(rosbag::compression::BZ2);
      break;
    default:
      impl_->bag.setCompression(rosbag::compression::Uncompressed);
  }
}

BagWriter::~BagWriter() {
  if (impl_ == nullptr || impl_->committed) return;
  try {
    if (impl_->open) impl_->bag.close();
  } catch (...) {  // a destructor must not throw; the temporary goes anyway
  }
  std::error_code ec;
  fs::remove(impl_->temporary, ec);
}

void BagWriter::write(const PointCloud& cloud) {
  if (!impl_->open) throw std::logic_error("BagWriter::write after commit");
  if (cloud.stamp_s < impl_->last_stamp_s) throw std::invalid_argument("BagWriter: stamps go backwards");
  const sensor_msgs::PointCloud2 msg = to_point_cloud2(cloud, impl_->layout, impl_->frame_id);
  // rosbag refuses a record time of 0 (a simulator's first scan); the header keeps the true stamp.
  const ::ros::Time time = std::max(msg.header.stamp, ::ros::TIME_MIN);
  try {
    impl_->bag.write(impl_->topic, time, msg);
  } catch (const std::exception& e) {
    throw io::FileError(impl_->file, "", std::string("writing the bag failed: ") + e.what());
  }
  impl_->last_stamp_s = cloud.stamp_s;
}

void BagWriter::commit() {
  if (!impl_->open) throw std::logic_error("BagWriter::commit twice");
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    throw io::FileError(impl_->file, "", std::string("closing the bag failed: ") + e.what());
  }
  impl_->open = false;
  std::error_code ec;
  fs::rename(impl_->temporary, impl_->file, ec);
  if (ec) throw io::FileError(impl_->file, "", "cannot rename the temporary bag: " + ec.message());
  impl_->committed = true;
}

void write_bag(const fs::path& bag_file, const std::string& topic, const std::vector<PointCloud>& clouds,
               PointCloud2Layout layout, BagCompression compression) {
  BagWriter writer(bag_file, topic, layout, compression);
  for (const PointCloud& cloud : clouds) writer.write(cloud);
  writer.commit();
}

}  // namespace arbor::ros
