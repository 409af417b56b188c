#include "arbor/ros2/compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <fstream>
#include <memory>
#include <stdexcept>

#include "arbor/io/error.hpp"

namespace arbor::ros2 {
namespace {

std::vector<std::uint8_t> unzstd(const std::uint8_t* data, std::size_t size, std::size_t expected,
                                 const std::filesystem::path& file, const std::string& where,
                                 std::size_t limit) {
  const unsigned long long declared = ZSTD_getFrameContentSize(data, size);
  if (declared == ZSTD_CONTENTSIZE_ERROR)
    throw io::FormatError(file, where, "not zstd data (no zstd frame header)");
  if (expected > 0 && declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != expected) {
    throw io::FormatError(file, where,
                          "zstd data of " + std::to_string(declared) + " bytes, the container says " +
                              std::to_string(expected));
  }
  std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> ctx(ZSTD_createDCtx(), &ZSTD_freeDCtx);
  if (!ctx) throw std::bad_alloc();
  // One byte more than expected: a stream that fills it is longer than its container says.
  std::vector<std::uint8_t> out(expected > 0 ? expected + 1 : std::min<std::size_t>(limit, 4 * size + 1024));
  ZSTD_inBuffer in{data, size, 0};
  std::size_t produced = 0;
  while (true) {
    if (produced == out.size()) {
      if (expected > 0 || out.size() >= limit)
        throw io::FormatError(
            file, where, "zstd data grows beyond the " + std::to_string(out.size() - 1) + " bytes expected");
      out.resize(std::min(limit, 2 * out.size()));
    }
    ZSTD_outBuffer o{out.data() + produced, out.size() - produced, 0};
    const std::size_t ret = ZSTD_decompressStream(ctx.get(), &o, &in);
    if (ZSTD_isError(ret))
      throw io::FormatError(file, where, std::string("corrupt zstd data: ") + ZSTD_getErrorName(ret));
    produced += o.pos;
    if (in.pos == in.size && ret == 0) break;  // the last frame ended with the input
    if (in.pos == in.size && o.pos < o.size) throw io::FormatError(file, where, "zstd data is cut short");
  }
  out.resize(produced);
  return out;
}

std::vector<std::uint8_t> unlz4(const std::uint8_t* data, std::size_t size, std::size_t expected,
                                const std::filesystem::path& file, const std::string& where,
                                std::size_t limit) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) throw std::bad_alloc();
  std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(raw,
                                                                           &LZ4F_freeDecompressionContext);
  std::vector<std::uint8_t> out(expected > 0 ? expected + 1 : std::min<std::size_t>(limit, 4 * size + 1024));
  std::size_t consumed = 0, produced = 0, hint = 1;
  while (consumed < size) {
    if (produced == out.size()) {
      if (expected > 0 || out.size() >= limit)
        throw io::FormatError(
            file, where, "lz4 data grows beyond the " + std::to_string(out.size() - 1) + " bytes expected");
      out.resize(std::min(limit, 2 * out.size()));
    }
    std::size_t dst = out.size() - produced, src = size - consumed;
    hint = LZ4F_decompress(ctx.get(), out.data() + produced, &dst, data + consumed, &src, nullptr);
    if (LZ4F_isError(hint))
      throw io::FormatError(file, where, std::string("corrupt lz4 data: ") + LZ4F_getErrorName(hint));
    consumed += src;
    produced += dst;
    if (src == 0 && dst == 0) break;
  }
  if (hint != 0) throw io::FormatError(file, where, "lz4 data is cut short");
  out.resize(produced);
  return out;
}

}  // namespace

Codec codec_from_name(const std::string& name, const std::filesystem::path& file, const std::string& where) {
  if (name.empty() || name == "none") return Codec::None;
  if (name == "zstd") return Codec::Zstd;
  if (name == "lz4") return Codec::Lz4;
  throw io::FormatError(file, where, "compression '" + name + "' (arbor reads zstd and lz4)");
}

std::vector<std::uint8_t> decompress(Codec codec, const std::uint8_t* data, std::size_t size,
                                     std::size_t expected_size, const std::filesystem::path& file,
                                     const std::string& where, std::size_t limit) {
  std::vector<std::uint8_t> out;
  switch (codec) {
    case Codec::None:
      out.assign(data, data + size);
      break;
    case Codec::Zstd:
      out = unzstd(data, size, expected_size, file, where, limit);
      break;
    case Codec::Lz4:
      out = unlz4(data, size, expected_size, file, where, limit);
      break;
  }
  if (expected_size > 0 && out.size() != expected_size) {
    throw io::FormatError(file, where,
                          "decompressed to " + std::to_string(out.size()) + " bytes, the container says " +
                              std::to_string(expected_size));
  }
  return out;
}

void decompress_zstd_file(const std::filesystem::path& in, const std::filesystem::path& out) {
  std::ifstream src(in, std::ios::binary);
  if (!src) throw io::FileError(in, "", "cannot be opened");
  std::ofstream dst(out, std::ios::binary);
  if (!dst) throw io::FileError(out, "", "cannot be created");
  std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> ctx(ZSTD_createDCtx(), &ZSTD_freeDCtx);
  if (!ctx) throw std::bad_alloc();
  std::vector<char> ibuf(ZSTD_DStreamInSize()), obuf(ZSTD_DStreamOutSize());
  std::size_t ret = 0;
  bool any = false;
  while (src.read(ibuf.data(), static_cast<std::streamsize>(ibuf.size())) || src.gcount() > 0) {
    any = true;
    ZSTD_inBuffer input{ibuf.data(), static_cast<std::size_t>(src.gcount()), 0};
    while (input.pos < input.size) {
      ZSTD_outBuffer output{obuf.data(), obuf.size(), 0};
      ret = ZSTD_decompressStream(ctx.get(), &output, &input);
      if (ZSTD_isError(ret))
        throw io::FormatError(in, "", std::string("corrupt zstd data: ") + ZSTD_getErrorName(ret));
      dst.write(obuf.data(), static_cast<std::streamsize>(output.pos));
    }
  }
  // Output the decoder still holds once the input is all in.
  while (ret != 0) {
    ZSTD_inBuffer input{ibuf.data(), 0, 0};
    ZSTD_outBuffer output{obuf.data(), obuf.size(), 0};
    ret = ZSTD_decompressStream(ctx.get(), &output, &input);
    if (ZSTD_isError(ret))
      throw io::FormatError(in, "", std::string("corrupt zstd data: ") + ZSTD_getErrorName(ret));
    if (output.pos == 0) break;
    dst.write(obuf.data(), static_cast<std::streamsize>(output.pos));
  }
  if (!any) throw io::FormatError(in, "", "an empty zstd file");
  if (ret != 0) throw io::FormatError(in, "", "zstd data is cut short");
  if (!dst.flush()) throw io::FileError(out, "", "cannot be written (disk full?)");
}

std::vector<std::uint8_t> compress(Codec codec, const std::uint8_t* data, std::size_t size) {
  if (codec == Codec::None) return std::vector<std::uint8_t>(data, data + size);
  if (codec == Codec::Zstd) {
    std::vector<std::uint8_t> out(ZSTD_compressBound(size));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), data, size, 3);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
    return out;
  }
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.contentSize = size;
  std::vector<std::uint8_t> out(LZ4F_compressFrameBound(size, &prefs));
  const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), data, size, &prefs);
  if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
  out.resize(n);
  return out;
}

}  // namespace arbor::ros2
