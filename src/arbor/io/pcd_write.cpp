// write_pcd: the PCD writer (the reader is in pcd.cpp).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <system_error>
#include <vector>

#include "arbor/io/atomic_file.hpp"
#include "arbor/io/detail/binary_codec.hpp"
#include "arbor/io/detail/cloud_write.hpp"
#include "arbor/io/detail/text_scan.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/lzf.hpp"
#include "arbor/io/pcd.hpp"

namespace arbor::io {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;
using detail::append_bits;
using detail::float_bits;

/// One written field: its header description and the raw little-endian bits of point i.
struct OutField {
  const char* name;
  char type;
  std::size_t size;
  std::function<std::uint64_t(std::size_t)> bits;
};

std::vector<OutField> output_fields(const PointCloud& c) {
  std::vector<OutField> out;
  out.push_back({"x", 'F', 4, [&c](std::size_t i) { return float_bits(c.points[i].x()); }});
  out.push_back({"y", 'F', 4, [&c](std::size_t i) { return float_bits(c.points[i].y()); }});
  out.push_back({"z", 'F', 4, [&c](std::size_t i) { return float_bits(c.points[i].z()); }});
  if (c.has_intensity())
    out.push_back({"intensity", 'F', 4, [&c](std::size_t i) { return float_bits(c.intensity[i]); }});
  if (c.has_ring()) out.push_back({"ring", 'U', 2, [&c](std::size_t i) { return std::uint64_t{c.ring[i]}; }});
  if (c.has_time()) out.push_back({"time", 'F', 4, [&c](std::size_t i) { return float_bits(c.time_s[i]); }});
  return out;
}

void check_writable(const fs::path& file, const PointCloud& c) {
  if (!c.channels_consistent()) {
    throw FormatError(file, "",
                      "cannot write: " + std::to_string(c.size()) + " points but intensity/ring/time have " +
                          std::to_string(c.intensity.size()) + "/" + std::to_string(c.ring.size()) + "/" +
                          std::to_string(c.time_s.size()) + " values");
  }
  if (c.height > 1 && std::uint64_t{c.width} * c.height != c.size()) {
    throw FormatError(file, "",
                      "cannot write: organised cloud is " + std::to_string(c.width) + " x " +
                          std::to_string(c.height) + " but has " + std::to_string(c.size()) + " points");
  }
  const auto fail = [&file](std::size_t i, const char* what) {
    throw FormatError(file, "point " + std::to_string(i), std::string("cannot write ") + what);
  };
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.points[i].array().isInf().any()) fail(i, "an infinite coordinate");
    if (c.points[i].array().isNaN().any()) continue;  // a no-return; the reader drops it
    if (c.has_intensity() && !std::isfinite(c.intensity[i])) fail(i, "a NaN/Inf intensity");
    if (c.has_time() && !std::isfinite(c.time_s[i])) fail(i, "a NaN/Inf time");
  }
}

detail::WrittenChannels channels_of(const PointCloud& c) {
  return {c.has_intensity(), c.has_ring(), c.has_time()};
}

Bytes ascii_body(const std::vector<OutField>& fields, std::size_t n) {
  Bytes out;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < fields.size(); ++j) {
      const std::uint64_t bits = fields[j].bits(i);
      if (j > 0) out.push_back(' ');
      if (fields[j].type == 'F') {
        detail::append_shortest(out, detail::float_from_bits(static_cast<std::uint32_t>(bits)));
      } else {
        detail::append_decimal(out, bits);
      }
    }
    out.push_back('\n');
  }
  return out;
}

std::size_t record_size(const std::vector<OutField>& fields) {
  std::size_t size = 0;
  for (const OutField& f : fields) size += f.size;
  return size;
}

}  // namespace

void write_pcd(const fs::path& file, const PointCloud& cloud, PcdEncoding encoding) {
  check_writable(file, cloud);
  const std::vector<OutField> fields = output_fields(cloud);
  const bool organised = cloud.height > 1;
  const std::string header = detail::pcd_header(channels_of(cloud), organised ? cloud.width : cloud.size(),
                                                organised ? cloud.height : 1, cloud.size(), encoding);
  AtomicFile atomic(file);
  std::ofstream& out = atomic.stream();
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  if (encoding == PcdEncoding::BinaryCompressed) {
    detail::write_pcd_compressed_body(
        out, file, detail::pcd_field_sizes(channels_of(cloud)), cloud.size(),
        [&fields](std::size_t f, std::size_t first, std::size_t count, Bytes& bytes) {
          for (std::size_t i = first; i < first + count; ++i)
            append_bits(bytes, fields[f].bits(i), fields[f].size);
        });
    atomic.commit();
    return;
  }
  Bytes body;
  if (encoding == PcdEncoding::Ascii) {
    body = ascii_body(fields, cloud.size());
  } else {
    body.reserve(cloud.size() * record_size(fields));
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      for (const OutField& f : fields) append_bits(body, f.bits(i), f.size);
    }
  }
  out.write(reinterpret_cast<const char*>(body.data()), static_cast<std::streamsize>(body.size()));
  atomic.commit();
}

namespace detail {

std::vector<std::size_t> pcd_field_sizes(const WrittenChannels& c) {
  std::vector<std::size_t> sizes = {4, 4, 4};
  if (c.intensity) sizes.push_back(4);
  if (c.ring) sizes.push_back(2);
  if (c.time) sizes.push_back(4);
  return sizes;
}

std::string pcd_header(const WrittenChannels& c, std::size_t width, std::size_t height, std::size_t points,
                       PcdEncoding encoding) {
  std::string names = " x y z", sizes = " 4 4 4", types = " F F F", counts = " 1 1 1";
  const auto add = [&](const char* name, const char* size, const char* type) {
    names += std::string(" ") + name;
    sizes += std::string(" ") + size;
    types += std::string(" ") + type;
    counts += " 1";
  };
  if (c.intensity) add("intensity", "4", "F");
  if (c.ring) add("ring", "2", "U");
  if (c.time) add("time", "4", "F");
  const char* data = encoding == PcdEncoding::Ascii    ? "ascii"
                     : encoding == PcdEncoding::Binary ? "binary"
                                                       : "binary_compressed";
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names + "\nSIZE" + sizes +
         "\nTYPE" + types + "\nCOUNT" + counts + "\nWIDTH " + std::to_string(width) + "\nHEIGHT " +
         std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) + "\nDATA " +
         data + "\n";
}

void write_pcd_compressed_body(std::ostream& out, const fs::path& file,
                               const std::vector<std::size_t>& field_sizes, std::size_t points,
                               const FieldChunk& fill) {
  std::size_t record = 0;
  for (const std::size_t s : field_sizes) record += s;
  const std::uint64_t raw = std::uint64_t{record} * points;
  const auto too_large = [&](std::uint64_t bytes) {
    return FormatError(file, "",
                       "cloud of " + std::to_string(bytes) + " bytes is too large for binary_compressed");
  };
  if (raw > std::numeric_limits<std::uint32_t>::max()) throw too_large(raw);
  const std::streampos sizes_at = out.tellp();
  Bytes sizes;
  append_bits(sizes, 0, 4);
  append_bits(sizes, raw, 4);
  out.write(reinterpret_cast<const char*>(sizes.data()), 8);
  constexpr std::size_t kChunkPoints = 1u << 18;  // 1 MiB of a 4-byte field
  std::uint64_t packed_total = 0;
  Bytes chunk;
  for (std::size_t f = 0; f < field_sizes.size(); ++f) {
    for (std::size_t first = 0; first < points; first += kChunkPoints) {
      chunk.clear();
      fill(f, first, std::min(kChunkPoints, points - first), chunk);
      const Bytes packed = lzf_compress(chunk.data(), chunk.size());
      out.write(reinterpret_cast<const char*>(packed.data()), static_cast<std::streamsize>(packed.size()));
      packed_total += packed.size();
    }
  }
  if (packed_total > std::numeric_limits<std::uint32_t>::max()) throw too_large(packed_total);
  const std::streampos end = out.tellp();
  sizes.clear();
  append_bits(sizes, packed_total, 4);
  out.seekp(sizes_at);
  out.write(reinterpret_cast<const char*>(sizes.data()), 4);
  out.seekp(end);
}

}  // namespace detail

}  // namespace arbor::io
