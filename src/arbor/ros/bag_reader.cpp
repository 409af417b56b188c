#include "arbor/ros/bag_reader.hpp"

#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <algorithm>
#include <cstdio>
#include <map>
#include <mutex>
#include <stdexcept>

#include "arbor/io/error.hpp"
#include "arbor/io/topic_choice.hpp"
#include "arbor/ros/bag_open.hpp"
#include "arbor/ros/point_cloud2.hpp"

namespace arbor::ros {

namespace fs = std::filesystem;

namespace {

struct Indexed {
  double stamp_s;
  std::size_t message;  ///< into Impl::messages (bag order, which breaks ties between stamps)
};

/// topic -> message type, over every connection of the bag.
std::map<std::string, std::string> topic_types(const rosbag::Bag& bag) {
  rosbag::View view(bag);
  std::map<std::string, std::string> types;
  for (const rosbag::ConnectionInfo* c : view.getConnections()) types.emplace(c->topic, c->datatype);
  return types;
}

}  // namespace

struct BagScans::Impl {
  fs::path file;
  std::string topic;
  std::unique_ptr<rosbag::Bag> bag;
  std::vector<rosbag::MessageInstance> messages;  // not assignable, so sorted through `index`
  std::vector<Indexed> index;
  mutable std::mutex mutex;  // rosbag::Bag keeps read buffers and the current chunk: not reentrant

  void check_index(std::size_t i) const {
    if (i >= index.size()) {
      throw std::out_of_range("BagScans: message " + std::to_string(i) + " of " +
                              std::to_string(index.size()));
    }
  }
  std::string where(std::size_t i) const { return topic + " message " + std::to_string(i); }
  boost::shared_ptr<sensor_msgs::PointCloud2> instantiate(const rosbag::MessageInstance& m,
                                                          const std::string& at) const {
    boost::shared_ptr<sensor_msgs::PointCloud2> msg;
    try {
      detail::check_point_cloud2_message(m, file, at);
      msg = m.instantiate<sensor_msgs::PointCloud2>();
    } catch (...) {
      detail::rethrow_as_format_error(file, at);
    }
    if (!msg)
      throw io::FormatError(file, at, "message is not a " + std::string(kPointCloud2Type) + " (md5 differs)");
    return msg;
  }
};

BagScans::BagScans(const fs::path& bag_file, const std::string& topic) : impl_(std::make_unique<Impl>()) {
  impl_->file = bag_file;
  impl_->bag = detail::open_bag(bag_file);
  try {
    impl_->topic = io::choose_cloud_topic(bag_file, topic_types(*impl_->bag), topic, kPointCloud2Type);
    rosbag::View view(*impl_->bag, rosbag::TopicQuery(impl_->topic));
    // The header stamps are only in the messages, so indexing reads each once (decompressing every
    // chunk of the topic once); ordering by them keeps stamps non-decreasing for the front end.
    for (const rosbag::MessageInstance& m : view) {
      const std::size_t order = impl_->index.size();
      const auto msg = impl_->instantiate(m, impl_->where(order));
      impl_->index.push_back(Indexed{msg->header.stamp.toSec(), order});
      impl_->messages.push_back(m);
    }
  } catch (const io::IoError&) {
    throw;
  } catch (...) {
    detail::rethrow_as_format_error(bag_file, "topic " + impl_->topic);
  }
  if (impl_->index.empty()) throw io::FormatError(bag_file, "topic " + impl_->topic, "has no messages");
  std::stable_sort(impl_->index.begin(), impl_->index.end(),
                   [](const Indexed& a, const Indexed& b) { return a.stamp_s < b.stamp_s; });
}

BagScans::~BagScans() = default;
BagScans::BagScans(BagScans&&) noexcept = default;
BagScans& BagScans::operator=(BagScans&&) noexcept = default;

std::size_t BagScans::size() const { return impl_->index.size(); }

double BagScans::stamp_s(std::size_t i) const {
  impl_->check_index(i);
  return impl_->index[i].stamp_s;
}

PointCloud BagScans::read(std::size_t i) const {
  impl_->check_index(i);
  const std::string at = impl_->where(i);
  boost::shared_ptr<sensor_msgs::PointCloud2> msg;
  {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    msg = impl_->instantiate(impl_->messages[impl_->index[i].message], at);
  }
  return from_point_cloud2(*msg, impl_->file, at);
}

std::string BagScans::name() const { return impl_->file.string() + ":" + impl_->topic; }

std::string BagScans::describe() const {
  char span[96];
  std::snprintf(span, sizeof(span), "%.3f .. %.3f s", impl_->index.front().stamp_s,
                impl_->index.back().stamp_s);
  return "ROS1 bag: " + std::to_string(size()) + " PointCloud2 messages on " + impl_->topic + ", stamps " +
         span;
}

const fs::path& BagScans::file() const { return impl_->file; }
const std::string& BagScans::topic() const { return impl_->topic; }

}  // namespace arbor::ros
