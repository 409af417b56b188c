#include "arbor/io/kitti_bin.hpp"

#include "arbor/io/atomic_file.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include "arbor/io/detail/binary_codec.hpp"
#include "arbor/io/error.hpp"

namespace arbor::io {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kRecordBytes = 16;

// Byte-wise decoding keeps the reader independent of the host's byte order (KITTI is little endian).
float float_le(const char* bytes) {
  std::uint32_t bits = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    bits |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  }
  float value = 0.0f;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

void append_float_le(std::string& out, float value) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  for (std::size_t i = 0; i < 4; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xFFu));
}

}  // namespace

PointCloud read_kitti_bin(const fs::path& file) {
  const std::string bytes = detail::read_file_bytes(file, "a KITTI .bin scan");
  const std::size_t records = bytes.size() / kRecordBytes;
  if (bytes.size() % kRecordBytes != 0) {
    throw FormatError(
        file, at_byte(records * kRecordBytes),
        "size " + std::to_string(bytes.size()) +
            " bytes is not a multiple of 16 (float32 x, y, z, intensity records): the last record has " +
            std::to_string(bytes.size() % kRecordBytes) + " bytes");
  }
  PointCloud cloud;
  cloud.points.resize(records);
  cloud.intensity.resize(records);
  static const char* const names[] = {"x", "y", "z", "intensity"};
  for (std::size_t r = 0; r < records; ++r) {
    float v[4];
    for (std::size_t k = 0; k < 4; ++k) {
      v[k] = float_le(bytes.data() + r * kRecordBytes + 4 * k);
      if (!std::isfinite(v[k])) {
        throw FormatError(
            file, "record " + std::to_string(r) + " (" + at_byte(r * kRecordBytes + 4 * k) + ")",
            std::string(names[k]) + " is " + std::to_string(v[k]) + ", expected a finite float32");
      }
    }
    cloud.points[r] = Eigen::Vector3f(v[0], v[1], v[2]);
    cloud.intensity[r] = v[3];
  }
  cloud.width = static_cast<std::uint32_t>(records);
  cloud.height = 1;
  return cloud;
}

void write_kitti_bin(const fs::path& file, const PointCloud& cloud) {
  if (!cloud.channels_consistent()) {
    throw FormatError(file, "", "cannot write: an optional channel's length differs from the point count");
  }
  std::string bytes;
  bytes.reserve(cloud.size() * kRecordBytes);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float intensity = cloud.has_intensity() ? cloud.intensity[i] : 0.0f;
    if (!cloud.points[i].allFinite() || !std::isfinite(intensity)) {
      throw FormatError(file, "point " + std::to_string(i), "cannot write a non-finite value");
    }
    for (int k = 0; k < 3; ++k) append_float_le(bytes, cloud.points[i][k]);
    append_float_le(bytes, intensity);
  }
  write_file_atomically(file, std::string(bytes.data(), bytes.size()));
}

}  // namespace arbor::io
