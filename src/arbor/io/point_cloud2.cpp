#include "arbor/io/point_cloud2.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "arbor/io/error.hpp"

namespace arbor::io {
namespace {

bool host_is_big_endian() {
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 0;
}

std::size_t type_size(std::uint8_t type) {
  switch (type) {
    case kInt8:
    case kUint8:
      return 1;
    case kInt16:
    case kUint16:
      return 2;
    case kInt32:
    case kUint32:
    case kFloat32:
      return 4;
    case kFloat64:
      return 8;
    default:
      return 0;
  }
}

std::string type_name(std::uint8_t type) {
  static const char* const names[] = {"int8",  "uint8",  "int16",   "uint16",
                                      "int32", "uint32", "float32", "float64"};
  if (type >= 1 && type <= 8) return names[type - 1];
  return "unknown type " + std::to_string(type);
}

bool is_integer(std::uint8_t type) { return type >= kInt8 && type <= kUint32; }
bool is_float(std::uint8_t type) { return type == kFloat32 || type == kFloat64; }

template <class T>
T load(const std::uint8_t* p, bool swap) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

template <class T>
void store(std::uint8_t* p, T value) {
  std::memcpy(p, &value, sizeof(T));  // host order; the message's is_bigendian says which
}

double load_as_double(const std::uint8_t* p, std::uint8_t type, bool swap) {
  switch (type) {
    case kInt8:
      return load<std::int8_t>(p, swap);
    case kUint8:
      return load<std::uint8_t>(p, swap);
    case kInt16:
      return load<std::int16_t>(p, swap);
    case kUint16:
      return load<std::uint16_t>(p, swap);
    case kInt32:
      return load<std::int32_t>(p, swap);
    case kUint32:
      return load<std::uint32_t>(p, swap);
    case kFloat32:
      return static_cast<double>(load<float>(p, swap));
    default:
      return load<double>(p, swap);
  }
}

/// One field of the message that the decoder uses.
struct FieldRef {
  bool present = false;
  std::uint32_t offset = 0;
  std::uint8_t type = 0;
};

enum class TimeKind { None, OusterNs, RelativeS, SecNsec, TimestampS };

struct Layout {
  FieldRef x, y, z, intensity, ring, time, time_nsec;
  TimeKind time_kind = TimeKind::None;
};

class Decoder {
 public:
  Decoder(const PointCloud2View& msg, std::filesystem::path file, std::string where)
      : msg_(msg), file_(std::move(file)), where_(std::move(where)) {}

  PointCloud decode();

 private:
  [[noreturn]] void fail(const std::string& message) const { throw io::FormatError(file_, where_, message); }
  FieldRef find(const std::string& name) const;
  FieldRef require_float(const std::string& name) const;
  FieldRef optional_typed(const std::string& name, bool integer_only) const;
  Layout layout() const;
  void check_sizes() const;
  void decode_point(const std::uint8_t* p, std::size_t index, const Layout& l, PointCloud& cloud) const;
  double relative_time(const std::uint8_t* p, const Layout& l) const;

  const PointCloud2View& msg_;
  std::filesystem::path file_;
  std::string where_;
  bool swap_ = false;
};

FieldRef Decoder::find(const std::string& name) const {
  for (const PointField& f : msg_.fields) {
    if (f.name != name) continue;
    const std::size_t size = type_size(f.datatype);
    if (size == 0) fail("field " + name + " has " + type_name(f.datatype));
    const std::uint64_t end = std::uint64_t{f.offset} + size * std::max<std::uint32_t>(f.count, 1);
    if (end > msg_.point_step) {
      fail("field " + name + " (offset " + std::to_string(f.offset) + ", " + type_name(f.datatype) +
           ") ends beyond point_step " + std::to_string(msg_.point_step));
    }
    return FieldRef{true, f.offset, f.datatype};
  }
  return {};
}

FieldRef Decoder::require_float(const std::string& name) const {
  const FieldRef f = find(name);
  if (!f.present) fail("no field " + name + " (x, y and z are required)");
  if (!is_float(f.type)) fail("field " + name + " is " + type_name(f.type) + ", expected float32 or float64");
  return f;
}

FieldRef Decoder::optional_typed(const std::string& name, bool integer_only) const {
  const FieldRef f = find(name);
  if (f.present && integer_only && !is_integer(f.type)) {
    fail("field " + name + " is " + type_name(f.type) + ", expected an integer type");
  }
  if (f.present && !integer_only && !is_float(f.type)) {
    fail("field " + name + " is " + type_name(f.type) + ", expected float32 or float64");
  }
  return f;
}

Layout Decoder::layout() const {
  Layout l;
  l.x = require_float("x");
  l.y = require_float("y");
  l.z = require_float("z");
  l.intensity = find("intensity");
  l.ring = optional_typed("ring", true);
  if (!l.ring.present) l.ring = optional_typed("laser_id", true);
  if ((l.time = optional_typed("t", true)).present) {
    l.time_kind = TimeKind::OusterNs;
  } else if ((l.time = optional_typed("time", false)).present) {
    l.time_kind = TimeKind::RelativeS;
  } else if ((l.time = optional_typed("time_sec", true)).present) {
    l.time_nsec = optional_typed("time_nsec", true);
    if (!l.time_nsec.present) fail("field time_sec without time_nsec");
    l.time_kind = TimeKind::SecNsec;
  } else if ((l.time = optional_typed("timestamp", false)).present) {
    l.time_kind = TimeKind::TimestampS;
  }
  return l;
}

void Decoder::check_sizes() const {
  const std::uint64_t points = std::uint64_t{msg_.width} * msg_.height;
  if (points > 0 && msg_.point_step == 0) fail("point_step is 0");
  if (std::uint64_t{msg_.row_step} < std::uint64_t{msg_.width} * msg_.point_step) {
    fail("row_step " + std::to_string(msg_.row_step) + " < width " + std::to_string(msg_.width) +
         " x point_step " + std::to_string(msg_.point_step));
  }
  const std::uint64_t expected = std::uint64_t{msg_.row_step} * msg_.height;
  if (msg_.data_size != expected) {
    fail("data has " + std::to_string(msg_.data_size) + " bytes, expected row_step " +
         std::to_string(msg_.row_step) + " x height " + std::to_string(msg_.height) + " = " +
         std::to_string(expected));
  }
}

double Decoder::relative_time(const std::uint8_t* p, const Layout& l) const {
  const double value = load_as_double(p + l.time.offset, l.time.type, swap_);
  switch (l.time_kind) {
    case TimeKind::OusterNs:
      return value * 1e-9;
    case TimeKind::SecNsec: {
      // Differences in integers first: absolute seconds in a double lose the nanoseconds.
      const double nsec = load_as_double(p + l.time_nsec.offset, l.time_nsec.type, swap_);
      const double dsec = value - static_cast<double>(msg_.stamp_sec);
      return dsec + (nsec - static_cast<double>(msg_.stamp_nsec)) * 1e-9;
    }
    case TimeKind::TimestampS:
      return std::abs(value) >= 1e6 ? value - msg_.stamp_s() : value;
    default:
      return value;
  }
}

void Decoder::decode_point(const std::uint8_t* p, std::size_t index, const Layout& l,
                           PointCloud& cloud) const {
  const double x = load_as_double(p + l.x.offset, l.x.type, swap_);
  const double y = load_as_double(p + l.y.offset, l.y.type, swap_);
  const double z = load_as_double(p + l.z.offset, l.z.type, swap_);
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return;  // no return
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  if (std::max({std::abs(x), std::abs(y), std::abs(z)}) > kFloatMax) {
    fail("point " + std::to_string(index) + ": x, y or z is beyond float range");
  }
  cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  if (l.intensity.present) {
    const double v = load_as_double(p + l.intensity.offset, l.intensity.type, swap_);
    if (!(std::abs(v) <= kFloatMax)) fail("point " + std::to_string(index) + ": intensity is not finite");
    cloud.intensity.push_back(static_cast<float>(v));
  }
  if (l.ring.present) {
    const double v = load_as_double(p + l.ring.offset, l.ring.type, swap_);
    if (v < 0.0 || v > 65535.0) {
      fail("point " + std::to_string(index) + ": ring " + std::to_string(static_cast<long long>(v)) +
           " outside 0..65535");
    }
    cloud.ring.push_back(static_cast<std::uint16_t>(v));
  }
  if (l.time_kind != TimeKind::None) {
    const double t = relative_time(p, l);
    if (!(std::abs(t) <= 1e6)) {
      fail("point " + std::to_string(index) + ": time is not finite or not near the header stamp");
    }
    cloud.time_s.push_back(static_cast<float>(t));
  }
}

PointCloud Decoder::decode() {
  swap_ = msg_.is_bigendian != host_is_big_endian();
  const Layout l = layout();
  check_sizes();
  const std::size_t n = static_cast<std::size_t>(msg_.width) * msg_.height;
  PointCloud cloud;
  cloud.reserve(n);
  for (std::uint32_t row = 0; row < msg_.height; ++row) {
    const std::uint8_t* row_start = msg_.data + std::size_t{row} * msg_.row_step;
    for (std::uint32_t col = 0; col < msg_.width; ++col) {
      decode_point(row_start + std::size_t{col} * msg_.point_step, std::size_t{row} * msg_.width + col, l,
                   cloud);
    }
  }
  const bool organised = msg_.height > 1 && cloud.size() == n;
  cloud.width = organised ? msg_.width : static_cast<std::uint32_t>(cloud.size());
  cloud.height = organised ? msg_.height : 1;
  cloud.stamp_s = msg_.stamp_s();
  return cloud;
}

struct OutField {
  const char* name;
  std::uint32_t offset;
  std::uint8_t type;
};

PointField make_field(const OutField& f) { return PointField{f.name, f.offset, f.type, 1}; }

// As ros::Time::fromSec: whole seconds down, the rest rounded to nanoseconds, carried.
void set_stamp(PointCloud2Message& msg, double stamp_s) {
  auto sec = static_cast<std::int64_t>(std::floor(stamp_s));
  auto nsec = std::llround((stamp_s - static_cast<double>(sec)) * 1e9);
  if (nsec >= 1000000000) {
    ++sec;
    nsec -= 1000000000;
  }
  msg.stamp_sec = sec;
  msg.stamp_nsec = static_cast<std::uint32_t>(nsec);
}

void check_encodable(const PointCloud& cloud, PointCloud2Layout layout) {
  if (!cloud.channels_consistent()) throw std::invalid_argument("encode_point_cloud2: inconsistent channels");
  if (!(cloud.stamp_s >= 0.0 && cloud.stamp_s < 4294967295.0)) {
    throw std::invalid_argument("encode_point_cloud2: stamp outside the range of a message stamp");
  }
  for (const float t : cloud.time_s) {
    const bool ok = layout == PointCloud2Layout::Ouster ? (t >= 0.0f && t < 4.29f) : std::isfinite(t);
    if (!ok)
      throw std::invalid_argument("encode_point_cloud2: time_s " + std::to_string(t) + " not encodable");
  }
}

}  // namespace

std::string point_field_type_name(std::uint8_t datatype) { return type_name(datatype); }

PointCloud2View PointCloud2Message::view() const {
  PointCloud2View v;
  v.stamp_sec = stamp_sec;
  v.stamp_nsec = stamp_nsec;
  v.height = height;
  v.width = width;
  v.fields = fields;
  v.is_bigendian = is_bigendian;
  v.point_step = point_step;
  v.row_step = row_step;
  v.data = data.data();
  v.data_size = data.size();
  v.is_dense = is_dense;
  return v;
}

PointCloud decode_point_cloud2(const PointCloud2View& msg, const std::filesystem::path& file,
                               const std::string& where) {
  return Decoder(msg, file, where).decode();
}

PointCloud2Message encode_point_cloud2(const PointCloud& cloud, PointCloud2Layout layout,
                                       const std::string& frame_id) {
  check_encodable(cloud, layout);
  const bool ouster = layout == PointCloud2Layout::Ouster;
  const OutField intensity{"intensity", ouster ? 16u : 12u, kFloat32};
  const OutField ring{"ring", ouster ? 26u : 16u, kUint16};
  const OutField time = ouster ? OutField{"t", 20, kUint32} : OutField{"time", 18, kFloat32};
  PointCloud2Message msg;
  msg.frame_id = frame_id;
  set_stamp(msg, cloud.stamp_s);
  for (const OutField& f :
       {OutField{"x", 0, kFloat32}, OutField{"y", 4, kFloat32}, OutField{"z", 8, kFloat32}}) {
    msg.fields.push_back(make_field(f));
  }
  if (cloud.has_intensity()) msg.fields.push_back(make_field(intensity));
  if (cloud.has_time()) msg.fields.push_back(make_field(time));
  if (cloud.has_ring()) msg.fields.push_back(make_field(ring));
  const bool organised = cloud.height > 1 && std::size_t{cloud.width} * cloud.height == cloud.size();
  msg.height = organised ? cloud.height : 1;
  msg.width = organised ? cloud.width : static_cast<std::uint32_t>(cloud.size());
  msg.is_bigendian = host_is_big_endian();
  msg.point_step = ouster ? 48 : 22;
  msg.row_step = msg.point_step * msg.width;
  msg.data.assign(std::size_t{msg.row_step} * msg.height, 0);
  bool dense = true;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::uint8_t* p = msg.data.data() + i * msg.point_step;
    const Eigen::Vector3f& q = cloud.points[i];
    dense = dense && q.allFinite();
    for (int k = 0; k < 3; ++k) store<float>(p + 4 * k, q[k]);
    if (cloud.has_intensity()) store<float>(p + intensity.offset, cloud.intensity[i]);
    if (cloud.has_ring()) store<std::uint16_t>(p + ring.offset, cloud.ring[i]);
    if (cloud.has_time() && ouster) {
      store<std::uint32_t>(p + time.offset,
                           static_cast<std::uint32_t>(std::llround(double{cloud.time_s[i]} * 1e9)));
    } else if (cloud.has_time()) {
      store<float>(p + time.offset, cloud.time_s[i]);
    }
  }
  msg.is_dense = dense;
  return msg;
}

}  // namespace arbor::io
