#include "arbor/ros/bag_info.hpp"

#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <algorithm>
#include <limits>
#include <map>

#include "arbor/io/error.hpp"
#include "arbor/ros/bag_open.hpp"
#include "arbor/ros/bag_reader.hpp"
#include "arbor/ros/point_cloud2.hpp"

namespace arbor::ros {

namespace {

void describe_first_cloud(const rosbag::Bag& bag, BagTopicInfo& topic) {
  rosbag::View view(bag, rosbag::TopicQuery(topic.topic));
  for (const rosbag::MessageInstance& m : view) {
    const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    if (!msg) return;
    for (const auto& f : msg->fields) {
      topic.fields.push_back(PointFieldInfo{f.name, f.offset, point_field_type_name(f.datatype), f.count});
    }
    topic.width = msg->width;
    topic.height = msg->height;
    topic.point_step = msg->point_step;
    return;
  }
}

}  // namespace

BagInfo read_bag_info(const std::filesystem::path& bag_file) {
  const auto bag = detail::open_bag(bag_file);
  BagInfo info;
  try {
    rosbag::View view(*bag);
    std::map<std::string, BagTopicInfo> topics;
    for (const rosbag::ConnectionInfo* c : view.getConnections()) {
      BagTopicInfo& t = topics[c->topic];
      t.topic = c->topic;
      t.type = c->datatype;
    }
    for (auto& [name, t] : topics) {
      t.messages = rosbag::View(*bag, rosbag::TopicQuery(name)).size();
      info.messages += t.messages;
      if (t.type == kPointCloud2Type && t.messages > 0) describe_first_cloud(*bag, t);
      info.topics.push_back(t);
    }
    if (info.messages > 0) {
      info.start_s = view.getBeginTime().toSec();
      info.end_s = view.getEndTime().toSec();
    }
  } catch (...) {
    detail::rethrow_as_format_error(bag_file, "");
  }
  return info;
}

std::string point_cloud2_topics(const BagInfo& info) {
  std::string list;
  for (const BagTopicInfo& t : info.topics) {
    if (t.type == kPointCloud2Type) list += (list.empty() ? "" : ", ") + t.topic;
  }
  return list.empty() ? "none" : list;
}

}  // namespace arbor::ros
