#include "arbor/io/cloud_stream.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include "arbor/io/atomic_file.hpp"
#include "arbor/io/detail/binary_codec.hpp"
#include "arbor/io/detail/cloud_write.hpp"
#include "arbor/io/error.hpp"

namespace arbor::io {

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

constexpr std::size_t kBlockBytes = 1u << 20;

/// Reads `bytes` bytes at `offset` of the scratch file (FileError naming `file` when it cannot).
void read_block(std::ifstream& in, const fs::path& file, std::uint64_t offset, std::size_t bytes,
                Bytes& out) {
  out.resize(bytes);
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw FileError(file, "", "cannot read back the points staged for it");
}

}  // namespace

CloudStreamWriter::CloudStreamWriter(std::vector<Output> outputs, bool intensity)
    : outputs_(std::move(outputs)), intensity_(intensity) {
  if (outputs_.empty()) throw std::invalid_argument("CloudStreamWriter: no output");
  scratch_ = outputs_.front().file;
  scratch_ += ".points-" + std::to_string(::getpid());
  spill_.open(scratch_, std::ios::binary | std::ios::trunc);
  if (!spill_) throw FileError(outputs_.front().file, "", "cannot stage its points in " + scratch_.string());
}

CloudStreamWriter::~CloudStreamWriter() {
  spill_.close();
  std::error_code ignored;
  fs::remove(scratch_, ignored);
}

void CloudStreamWriter::append(const PointCloud& part) {
  if (committed_) throw std::logic_error("CloudStreamWriter: append after commit");
  const fs::path& file = outputs_.front().file;
  if (part.has_intensity() != intensity_ && !part.empty())
    throw FormatError(file, "",
                      intensity_ ? "a part of the cloud without intensities" : "a part with intensities");
  if (!part.channels_consistent())
    throw FormatError(file, "", "cannot write: a part's channels differ in length from its points");
  for (std::size_t i = 0; i < part.size(); ++i) {
    if (!part.points[i].allFinite() || (intensity_ && !std::isfinite(part.intensity[i])))
      throw FormatError(file, "point " + std::to_string(points_ + i), "cannot write a non-finite value");
  }
  Bytes block;
  block.reserve(part.size() * (intensity_ ? 16 : 12));
  for (std::size_t i = 0; i < part.size(); ++i) {
    for (int k = 0; k < 3; ++k) detail::append_bits(block, detail::float_bits(part.points[i][k]), 4);
    if (intensity_) detail::append_bits(block, detail::float_bits(part.intensity[i]), 4);
  }
  spill_.write(reinterpret_cast<const char*>(block.data()), static_cast<std::streamsize>(block.size()));
  if (!spill_) throw FileError(file, "", "cannot stage its points in " + scratch_.string() + " (disk full?)");
  points_ += part.size();
}

void CloudStreamWriter::commit() {
  if (committed_) throw std::logic_error("CloudStreamWriter: committed twice");
  committed_ = true;
  spill_.close();
  if (!spill_) throw FileError(outputs_.front().file, "", "cannot stage its points (disk full?)");
  const detail::WrittenChannels channels{intensity_, false, false};
  const std::size_t record = intensity_ ? 16 : 12;
  const std::uint64_t total = std::uint64_t{record} * points_;
  Bytes block;
  for (const Output& o : outputs_) {
    std::ifstream in(scratch_, std::ios::binary);
    if (!in) throw FileError(o.file, "", "cannot read back the points staged in " + scratch_.string());
    AtomicFile atomic(o.file);
    std::ofstream& out = atomic.stream();
    if (o.format == Format::PlyBinary) {
      // The staged records are the PLY body: x y z [intensity] as little-endian floats.
      const std::string header = detail::ply_header(channels, points_, PlyEncoding::BinaryLittleEndian);
      out.write(header.data(), static_cast<std::streamsize>(header.size()));
      for (std::uint64_t at = 0; at < total; at += kBlockBytes) {
        read_block(in, o.file, at, static_cast<std::size_t>(std::min<std::uint64_t>(kBlockBytes, total - at)),
                   block);
        out.write(reinterpret_cast<const char*>(block.data()), static_cast<std::streamsize>(block.size()));
      }
    } else {
      const std::string header =
          detail::pcd_header(channels, points_, 1, points_, PcdEncoding::BinaryCompressed);
      out.write(header.data(), static_cast<std::streamsize>(header.size()));
      detail::write_pcd_compressed_body(
          out, o.file, detail::pcd_field_sizes(channels), points_,
          [&](std::size_t field, std::size_t first, std::size_t count, Bytes& bytes) {
            read_block(in, o.file, std::uint64_t{first} * record, count * record, block);
            for (std::size_t i = 0; i < count; ++i) {
              const std::uint8_t* v = block.data() + i * record + 4 * field;
              bytes.insert(bytes.end(), v, v + 4);
            }
          });
    }
    atomic.commit();
  }
}

}  // namespace arbor::io
