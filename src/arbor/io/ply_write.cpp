// write_ply: the PLY writer (the reader is in ply.cpp).
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>

#include "arbor/io/atomic_file.hpp"
#include "arbor/io/detail/binary_codec.hpp"
#include "arbor/io/detail/cloud_write.hpp"
#include "arbor/io/detail/text_scan.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/ply.hpp"

namespace arbor::io {
namespace {

namespace fs = std::filesystem;

// A cloud the reader would reject is refused up front rather than written.
void check_writable(const fs::path& file, const PointCloud& cloud) {
  if (!cloud.channels_consistent()) {
    throw FormatError(file, "", "cannot write: an optional channel's length differs from the point count");
  }
  const auto finite = [](float v) { return std::isfinite(v); };
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const bool ok = cloud.points[i].allFinite() && (!cloud.has_intensity() || finite(cloud.intensity[i])) &&
                    (!cloud.has_time() || finite(cloud.time_s[i]));
    if (!ok) throw FormatError(file, "point " + std::to_string(i), "cannot write a non-finite value");
  }
}

// Appends values in the file's encoding; ascii values are followed by a space that end_record()
// turns into the line end.
class RecordWriter {
 public:
  explicit RecordWriter(PlyEncoding encoding) : encoding_(encoding) {}

  void value(float v) {
    if (encoding_ != PlyEncoding::Ascii) return append(detail::float_bits(v), 4);
    detail::append_shortest(out_, v);
    out_.push_back(' ');
  }

  void ring(std::uint16_t r) {
    if (encoding_ != PlyEncoding::Ascii) return append(r, 2);
    detail::append_decimal(out_, r);
    out_.push_back(' ');
  }

  void end_record() {
    if (encoding_ == PlyEncoding::Ascii) out_.back() = '\n';
  }

  std::string& buffer() { return out_; }

 private:
  void append(std::uint32_t bits, std::size_t n) {
    detail::append_bits(out_, bits, n, encoding_ == PlyEncoding::BinaryBigEndian);
  }

  PlyEncoding encoding_;
  std::string out_;
};

}  // namespace

void write_ply(const fs::path& file, const PointCloud& cloud, PlyEncoding encoding) {
  check_writable(file, cloud);
  AtomicFile atomic(file);
  std::ofstream& out = atomic.stream();
  RecordWriter writer(encoding);
  std::string& buffer = writer.buffer();
  buffer =
      detail::ply_header({cloud.has_intensity(), cloud.has_ring(), cloud.has_time()}, cloud.size(), encoding);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (int k = 0; k < 3; ++k) writer.value(cloud.points[i][k]);
    if (cloud.has_intensity()) writer.value(cloud.intensity[i]);
    if (cloud.has_ring()) writer.ring(cloud.ring[i]);
    if (cloud.has_time()) writer.value(cloud.time_s[i]);
    writer.end_record();
    if (buffer.size() > (1u << 20) || i + 1 == cloud.size()) {
      out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      buffer.clear();
    }
  }
  if (cloud.empty()) out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  atomic.commit();
}

namespace detail {

std::string ply_header(const WrittenChannels& c, std::size_t points, PlyEncoding encoding) {
  static const char* const formats[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  std::string h = "ply\nformat " + std::string(formats[static_cast<int>(encoding)]) + " 1.0\n";  // enum order
  h += "comment written by ArborSLAM\nelement vertex " + std::to_string(points) + "\n";
  h += "property float x\nproperty float y\nproperty float z\n";
  if (c.intensity) h += "property float intensity\n";
  if (c.ring) h += "property ushort ring\n";
  if (c.time) h += "property float time\n";
  return h + "end_header\n";
}

}  // namespace detail

}  // namespace arbor::io
