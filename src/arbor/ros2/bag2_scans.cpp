#include "arbor/ros2/bag2_scans.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <vector>

#include "arbor/io/error.hpp"
#include "arbor/io/topic_choice.hpp"
#include "arbor/ros2/bag2.hpp"
#include "arbor/ros2/point_cloud2_cdr.hpp"

namespace arbor::ros2 {
namespace fs = std::filesystem;

namespace {

struct Indexed {
  double stamp_s;
  Bag2MessageRef message;
};

/// The CDR header and header.stamp: all the index reads of a message.
constexpr std::size_t kStampBytes = 12;

}  // namespace

struct Bag2Scans::Impl {
  Bag2 bag;
  std::string topic;
  std::vector<Indexed> index;

  explicit Impl(const fs::path& path) : bag(path) {}

  std::string where(std::size_t i) const { return topic + " message " + std::to_string(i); }
  void check_index(std::size_t i) const {
    if (i >= index.size())
      throw std::out_of_range("Bag2Scans: message " + std::to_string(i) + " of " +
                              std::to_string(index.size()));
  }
};

Bag2Scans::Bag2Scans(const fs::path& bag, const std::string& topic) : impl_(std::make_unique<Impl>(bag)) {
  std::map<std::string, std::string> types;
  std::map<std::string, std::string> formats;
  for (const Bag2Topic& t : impl_->bag.topics()) {
    types[t.name] = t.type;
    formats[t.name] = t.serialization_format;
  }
  impl_->topic = io::choose_cloud_topic(bag, types, topic, kPointCloud2Type);
  if (formats[impl_->topic] != "cdr") {
    throw io::FormatError(bag, "topic " + impl_->topic,
                          "is serialised as '" + formats[impl_->topic] + "', arbor reads ROS 2's cdr");
  }
  const std::vector<Bag2MessageRef> refs = impl_->bag.messages(impl_->topic);
  if (refs.empty()) throw io::FormatError(bag, "topic " + impl_->topic, "has no messages");
  impl_->index.reserve(refs.size());
  for (std::size_t k = 0; k < refs.size(); ++k) {
    const std::vector<std::uint8_t> head = impl_->bag.read_head(refs[k], kStampBytes);
    const double stamp =
        point_cloud2_stamp_s(head.data(), head.size(), impl_->bag.file_of(refs[k]), impl_->where(k));
    impl_->index.push_back({stamp, refs[k]});
  }
  std::stable_sort(impl_->index.begin(), impl_->index.end(),
                   [](const Indexed& a, const Indexed& b) { return a.stamp_s < b.stamp_s; });
}

Bag2Scans::~Bag2Scans() = default;
Bag2Scans::Bag2Scans(Bag2Scans&&) noexcept = default;
Bag2Scans& Bag2Scans::operator=(Bag2Scans&&) noexcept = default;

std::size_t Bag2Scans::size() const { return impl_->index.size(); }

double Bag2Scans::stamp_s(std::size_t i) const {
  impl_->check_index(i);
  return impl_->index[i].stamp_s;
}

PointCloud Bag2Scans::read(std::size_t i) const {
  impl_->check_index(i);
  const Bag2MessageRef& m = impl_->index[i].message;
  const std::vector<std::uint8_t> bytes = impl_->bag.read(m);
  return read_point_cloud2(bytes.data(), bytes.size(), impl_->bag.file_of(m), impl_->where(i));
}

std::string Bag2Scans::name() const { return impl_->bag.path().string() + ":" + impl_->topic; }

std::string Bag2Scans::describe() const {
  char span[96];
  std::snprintf(span, sizeof(span), "%.3f .. %.3f s", impl_->index.front().stamp_s,
                impl_->index.back().stamp_s);
  return "ROS 2 bag (" + impl_->bag.storage() + ", " + impl_->bag.compression() +
         "): " + std::to_string(size()) + " PointCloud2 messages on " + impl_->topic + ", stamps " + span;
}

const std::string& Bag2Scans::topic() const { return impl_->topic; }

}  // namespace arbor::ros2
