#include "arbor/io/topic_choice.hpp"

#include <algorithm>

#include "arbor/io/error.hpp"

namespace arbor::io {
namespace {

std::string cloud_topics(const std::map<std::string, std::string>& types, const std::string& cloud_type) {
  std::string list;
  for (const auto& [name, type] : types) {
    if (type != cloud_type) continue;
    list += (list.empty() ? "" : ", ") + name;
  }
  return list.empty() ? "none" : list;
}

}  // namespace

std::string choose_cloud_topic(const std::filesystem::path& bag,
                               const std::map<std::string, std::string>& types, const std::string& topic,
                               const std::string& cloud_type) {
  const std::string clouds = cloud_topics(types, cloud_type);
  if (topic.empty()) {
    const auto n =
        std::count_if(types.begin(), types.end(), [&](const auto& t) { return t.second == cloud_type; });
    if (n == 1) return clouds;
    throw ConfigError(bag, "topic",
                      n == 0 ? "the bag has no " + cloud_type + " topic"
                             : "the bag has " + std::to_string(n) + " PointCloud2 topics (" + clouds +
                                   "): choose one with --topic");
  }
  const auto it = types.find(topic);
  if (it == types.end())
    throw ConfigError(bag, "topic " + topic, "not in the bag; its PointCloud2 topics: " + clouds);
  if (it->second != cloud_type) {
    throw ConfigError(bag, "topic " + topic,
                      "is " + it->second + ", expected " + cloud_type + "; PointCloud2 topics: " + clouds);
  }
  return topic;
}

}  // namespace arbor::io
