#pragma once
// The parts of the PCD and PLY writers that the whole-cloud writers (write_pcd, write_ply) and the
// streamed one (cloud_stream.hpp) share: the headers and PCD's binary_compressed body.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "arbor/io/pcd.hpp"
#include "arbor/io/ply.hpp"

namespace arbor::io::detail {

/// Which optional channels a written cloud has (x, y, z always).
struct WrittenChannels {
  bool intensity = false, ring = false, time = false;
};

/// A PCD header: FIELDS x y z [intensity] [ring] [time] as F 4 / U 2, `width` x `height`.
std::string pcd_header(const WrittenChannels& c, std::size_t width, std::size_t height, std::size_t points,
                       PcdEncoding encoding);

/// The bytes of one field of a PCD record (4 for x, y, z, intensity, time; 2 for ring), in FIELDS order.
std::vector<std::size_t> pcd_field_sizes(const WrittenChannels& c);

/// Appends the little-endian bytes of field `field` of points [first, first + count) to `bytes`.
using FieldChunk = std::function<void(std::size_t field, std::size_t first, std::size_t count,
                                      std::vector<std::uint8_t>& bytes)>;

/// Writes the binary_compressed body of `points` points (the two sizes, then LZF of the field-major
/// arrays) to `out`, which must be seekable and positioned after the header. The arrays are
/// compressed a chunk at a time (a run of LZF chunks is one LZF stream), so that neither they nor
/// their compressed form is ever held whole. Throws FormatError naming `file` when the data is too
/// large for the format's 32-bit sizes.
void write_pcd_compressed_body(std::ostream& out, const std::filesystem::path& file,
                               const std::vector<std::size_t>& field_sizes, std::size_t points,
                               const FieldChunk& fill);

/// A PLY header for `points` vertices: x y z float, then intensity float, ring ushort, time float.
std::string ply_header(const WrittenChannels& c, std::size_t points, PlyEncoding encoding);

}  // namespace arbor::io::detail
