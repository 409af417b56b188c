#pragma once
// The compressions ROS 2 bags use: zstd (MCAP chunks; rosbag2's file and message compression) and
// LZ4 frames (MCAP chunks), through Debian's libzstd and liblz4. Errors are io::FormatError naming
// the file and where in it.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace arbor::ros2 {

enum class Codec { None, Zstd, Lz4 };

/// "" -> None, "zstd", "lz4"; anything else throws io::FormatError(file, where).
Codec codec_from_name(const std::string& name, const std::filesystem::path& file, const std::string& where);

/// Decompresses `size` bytes. `expected_size` (0 = unknown) is what the container says the result
/// holds: a result of another size is an error. `limit` bounds what an unknown size may grow to.
std::vector<std::uint8_t> decompress(Codec codec, const std::uint8_t* data, std::size_t size,
                                     std::size_t expected_size, const std::filesystem::path& file,
                                     const std::string& where, std::size_t limit = std::size_t{1} << 34);

/// Decompresses the zstd file `in` into `out` (created), streaming. Throws io::FileError,
/// io::FormatError naming `in`.
void decompress_zstd_file(const std::filesystem::path& in, const std::filesystem::path& out);

/// Compresses with the codec's default level (zstd 3, LZ4 frame defaults).
std::vector<std::uint8_t> compress(Codec codec, const std::uint8_t* data, std::size_t size);

}  // namespace arbor::ros2
