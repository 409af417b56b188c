// write_pcd: the PCD writer (the reader is in pcd.cpp).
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

std::string make_header(const PointCloud& c, const std::vector<OutField>& fields, PcdEncoding encoding) {
  std::string names, sizes, types, counts;
  for (const OutField& f : fields) {
    names += std::string(" ") + f.name;
    sizes += " " + std::to_string(f.size);
    types += std::string(" ") + f.type;
    counts += " 1";
  }
  const bool organised = c.height > 1;
  const char* data = encoding == PcdEncoding::Ascii    ? "ascii"
                     : encoding == PcdEncoding::Binary ? "binary"
                                                       : "binary_compressed";
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names + "\nSIZE" + sizes +
         "\nTYPE" + types + "\nCOUNT" + counts + "\nWIDTH " + std::to_string(organised ? c.width : c.size()) +
         "\nHEIGHT " + std::to_string(organised ? c.height : 1) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(c.size()) + "\nDATA " + data + "\n";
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

Bytes compressed_body(const fs::path& file, const std::vector<OutField>& fields, std::size_t n) {
  Bytes arrays;
  arrays.reserve(n * record_size(fields));
  for (const OutField& f : fields) {
    for (std::size_t i = 0; i < n; ++i) append_bits(arrays, f.bits(i), f.size);
  }
  const Bytes packed = lzf_compress(arrays.data(), arrays.size());
  if (packed.size() > std::numeric_limits<std::uint32_t>::max() ||
      arrays.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw FormatError(
        file, "", "cloud of " + std::to_string(arrays.size()) + " bytes is too large for binary_compressed");
  }
  Bytes out;
  append_bits(out, packed.size(), 4);
  append_bits(out, arrays.size(), 4);
  out.insert(out.end(), packed.begin(), packed.end());
  return out;
}

}  // namespace

void write_pcd(const fs::path& file, const PointCloud& cloud, PcdEncoding encoding) {
  check_writable(file, cloud);
  const std::vector<OutField> fields = output_fields(cloud);
  const std::string header = make_header(cloud, fields, encoding);
  Bytes body;
  if (encoding == PcdEncoding::Ascii) {
    body = ascii_body(fields, cloud.size());
  } else if (encoding == PcdEncoding::Binary) {
    body.reserve(cloud.size() * record_size(fields));
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      for (const OutField& f : fields) append_bits(body, f.bits(i), f.size);
    }
  } else {
    body = compressed_body(file, fields, cloud.size());
  }
  AtomicFile atomic(file);
  std::ofstream& out = atomic.stream();
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(reinterpret_cast<const char*>(body.data()), static_cast<std::streamsize>(body.size()));
  atomic.commit();
}

}  // namespace arbor::io
