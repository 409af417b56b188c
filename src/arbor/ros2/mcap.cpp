#include "arbor/ros2/mcap.hpp"

#include <zlib.h>

#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <system_error>

#include "arbor/io/error.hpp"
#include "arbor/ros2/mcap_records.hpp"

namespace arbor::ros2 {
namespace fs = std::filesystem;
using namespace mcap_detail;  // NOLINT(build/namespaces): the record layout, internal to ros2/

struct McapFile::Impl {
  fs::path path;
  std::string profile;
  std::map<std::uint16_t, McapSchema> schemas;
  std::map<std::uint16_t, McapChannel> channels;
  std::vector<McapMessageRef> messages;
  std::vector<std::string> compressions;
  std::uint64_t size = 0;
  mutable std::ifstream in;
  mutable std::mutex mutex;
  mutable std::uint64_t cached_chunk = McapMessageRef::kNoChunk;
  mutable std::vector<std::uint8_t> cached_records;

  [[noreturn]] void fail(std::uint64_t offset, const std::string& message) const {
    throw io::FormatError(path, io::at_byte(offset), message);
  }

  std::vector<std::uint8_t> read_at(std::uint64_t offset, std::uint64_t n) const {
    std::vector<std::uint8_t> bytes(n);
    in.clear();
    in.seekg(static_cast<std::streamoff>(offset));
    if (n > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(n))) {
      throw io::FileError(path, io::at_byte(offset), "cannot read " + std::to_string(n) + " bytes");
    }
    return bytes;
  }

  void add_schema(Cursor& c) {
    McapSchema s;
    s.id = c.u16();
    s.name = c.str();
    s.encoding = c.str();
    s.data = c.str();
    if (s.id == 0) c.fail("a schema with id 0 (reserved for none)");
    schemas[s.id] = std::move(s);
  }

  void add_channel(Cursor& c) {
    McapChannel ch;
    ch.id = c.u16();
    ch.schema_id = c.u16();
    ch.topic = c.str();
    ch.message_encoding = c.str();
    if (ch.schema_id != 0 && schemas.count(ch.schema_id) == 0)
      c.fail("channel " + ch.topic + " names schema " + std::to_string(ch.schema_id) +
             ", which comes nowhere before it");
    channels[ch.id] = std::move(ch);
  }

  // A message record's fields; its data is what follows them.
  McapMessageRef message(Cursor& c) const {
    McapMessageRef m;
    m.channel = c.u16();
    c.u32();  // sequence
    m.log_time_ns = c.u64();
    c.u64();  // publish time
    if (channels.count(m.channel) == 0)
      c.fail("a message on channel " + std::to_string(m.channel) + " before that channel's record");
    m.size = c.left();
    return m;
  }

  // The records of a chunk record's content, decompressed and checked against its CRC.
  std::vector<std::uint8_t> chunk_records(Cursor& c, std::string* compression) const {
    c.u64();  // message start time
    c.u64();  // message end time
    const std::uint64_t uncompressed = c.u64();
    const std::uint32_t crc = c.u32();
    std::string codec_name = c.str();
    const std::uint64_t n = c.u64();
    const std::uint8_t* records = c.take(n, "the chunk's records");
    if (uncompressed > kMaxChunkBytes)
      c.fail("a chunk of " + std::to_string(uncompressed) + " bytes uncompressed");
    const Codec codec = codec_from_name(codec_name, path, c.where());
    std::vector<std::uint8_t> out =
        decompress(codec, records, n, codec == Codec::None ? 0 : uncompressed, path, c.where());
    if (out.size() != uncompressed)
      c.fail("a chunk of " + std::to_string(out.size()) + " bytes, its header says " +
             std::to_string(uncompressed));
    if (crc != 0 && crc32_of(out.data(), out.size()) != crc)
      c.fail("a chunk whose CRC does not match its records (corrupt)");
    if (compression != nullptr) *compression = std::move(codec_name);
    return out;
  }

  void index_chunk(std::uint64_t offset, Cursor& c, const Visitor& visit) {
    std::string codec;
    const std::vector<std::uint8_t> records = chunk_records(c, &codec);
    bool known = false;
    for (const std::string& k : compressions) known = known || k == codec;
    if (!known) compressions.push_back(codec);
    std::uint64_t pos = 0;
    while (pos < records.size()) {
      const std::uint64_t at = offset + pos;  // for messages: an offset inside the chunk
      if (records.size() - pos < 9) fail(offset, "a chunk whose last record is cut");
      Cursor head(records.data() + pos, 9, path, at);
      const std::uint8_t op = head.u8();
      const std::uint64_t len = head.u64();
      if (len > records.size() - pos - 9) fail(offset, "a record inside a chunk runs past the chunk's end");
      Cursor body(records.data() + pos + 9, len, path, at);
      if (op == kSchema) add_schema(body);
      if (op == kChannel) add_channel(body);
      if (op == kMessage) {
        McapMessageRef m = message(body);
        m.chunk_offset = offset;
        m.offset = pos + 9 + kMessageFieldBytes;
        if (visit) visit(m, records.data() + m.offset, m.size);
        messages.push_back(m);
      }
      pos += 9 + len;
    }
  }

  void open(const Visitor& visit) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw io::FileError(path, "", "does not exist or is not a file");
    in.open(path, std::ios::binary);
    if (!in) throw io::FileError(path, "", "cannot be opened");
    size = fs::file_size(path, ec);
    if (ec) throw io::FileError(path, "", "cannot be read: " + ec.message());
    const std::vector<std::uint8_t> start = read_at(0, std::min<std::uint64_t>(size, 8));
    if (start.size() < 8 || std::memcmp(start.data(), kMagic, 8) != 0) fail(0, "not an MCAP file (no magic)");
    if (size < 16 + 9 || std::memcmp(read_at(size - 8, 8).data(), kMagic, 8) != 0)
      fail(size,
           "truncated: the file does not end in MCAP's closing magic (a recording that was not closed?)");
    std::uint64_t pos = 8;
    bool header = false;
    while (true) {
      if (size - 8 - pos < 9) fail(pos, "truncated: the records end without a footer");
      const std::vector<std::uint8_t> head = read_at(pos, 9);
      Cursor h(head.data(), 9, path, pos);
      const std::uint8_t op = h.u8();
      const std::uint64_t len = h.u64();
      if (len > size - 8 - pos - 9)
        fail(pos, "a record (opcode " + std::to_string(op) + ") runs past the file's end: truncated");
      if (!header && op != kHeader) fail(pos, "the first record is not MCAP's header");
      if (op == kFooter) break;
      const bool wanted = op == kHeader || op == kSchema || op == kChannel || op == kChunk || op == kMessage;
      if (wanted) {
        const std::vector<std::uint8_t> content = read_at(pos + 9, len);
        Cursor c(content.data(), content.size(), path, pos);
        if (op == kHeader) {
          profile = c.str();
          header = true;
        } else if (op == kSchema) {
          add_schema(c);
        } else if (op == kChannel) {
          add_channel(c);
        } else if (op == kChunk) {
          index_chunk(pos, c, visit);
        } else {
          McapMessageRef m = message(c);
          m.offset = pos + 9 + kMessageFieldBytes;
          if (visit) visit(m, content.data() + kMessageFieldBytes, m.size);
          messages.push_back(m);
        }
      }
      pos += 9 + len;
    }
  }

  std::vector<std::uint8_t> read(const McapMessageRef& m) const {
    std::lock_guard<std::mutex> lock(mutex);
    if (m.chunk_offset == McapMessageRef::kNoChunk) return read_at(m.offset, m.size);
    if (cached_chunk != m.chunk_offset) {
      const std::vector<std::uint8_t> head = read_at(m.chunk_offset, 9);
      Cursor h(head.data(), 9, path, m.chunk_offset);
      h.u8();
      const std::uint64_t len = h.u64();
      const std::vector<std::uint8_t> content = read_at(m.chunk_offset + 9, len);
      Cursor c(content.data(), content.size(), path, m.chunk_offset);
      cached_records = chunk_records(c, nullptr);
      cached_chunk = m.chunk_offset;
    }
    if (m.offset + m.size > cached_records.size())
      fail(m.chunk_offset, "a message beyond its chunk's records");
    const auto first = cached_records.begin() + static_cast<std::ptrdiff_t>(m.offset);
    return std::vector<std::uint8_t>(first, first + static_cast<std::ptrdiff_t>(m.size));
  }
};

McapFile::McapFile(const fs::path& file, const Visitor& visit) : impl_(std::make_unique<Impl>()) {
  impl_->path = file;
  impl_->open(visit);
}
McapFile::~McapFile() = default;
McapFile::McapFile(McapFile&&) noexcept = default;
McapFile& McapFile::operator=(McapFile&&) noexcept = default;

const fs::path& McapFile::path() const { return impl_->path; }
const std::string& McapFile::profile() const { return impl_->profile; }
const std::map<std::uint16_t, McapSchema>& McapFile::schemas() const { return impl_->schemas; }
const std::map<std::uint16_t, McapChannel>& McapFile::channels() const { return impl_->channels; }
const std::vector<McapMessageRef>& McapFile::messages() const { return impl_->messages; }
const std::vector<std::string>& McapFile::chunk_compressions() const { return impl_->compressions; }
std::vector<std::uint8_t> McapFile::read(const McapMessageRef& message) const { return impl_->read(message); }

}  // namespace arbor::ros2
