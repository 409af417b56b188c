#include <algorithm>
#include <map>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "arbor/io/atomic_file.hpp"
#include "arbor/io/error.hpp"
#include "arbor/ros2/mcap.hpp"
#include "arbor/ros2/mcap_records.hpp"

namespace arbor::ros2 {
namespace fs = std::filesystem;
using namespace mcap_detail;  // NOLINT(build/namespaces)

namespace {

struct ChunkIndexEntry {
  std::uint64_t start_ns = 0, end_ns = 0, offset = 0, length = 0;
  std::map<std::uint16_t, std::uint64_t> index_offsets;
  std::uint64_t index_length = 0, compressed = 0, uncompressed = 0;
};

}  // namespace

struct McapWriter::Impl {
  fs::path path;
  McapWriterConfig config;
  io::AtomicFile file;
  std::uint64_t offset = 0;  ///< bytes written so far
  bool closed = false;
  std::vector<Bytes> schema_records, channel_records;
  std::map<std::uint16_t, std::uint64_t> last_time, counts;
  std::uint64_t messages = 0, first_ns = ~std::uint64_t{0}, last_ns = 0;
  // The open chunk: its records, times and each channel's (log time, offset) pairs.
  Bytes chunk;
  std::uint64_t chunk_first = ~std::uint64_t{0}, chunk_last = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index;
  std::vector<ChunkIndexEntry> chunks;

  Impl(const fs::path& p, McapWriterConfig c) : path(p), config(std::move(c)), file(p) {}

  void put(const Bytes& bytes) {
    file.stream().write(reinterpret_cast<const char*>(bytes.b.data()),
                        static_cast<std::streamsize>(bytes.b.size()));
    offset += bytes.b.size();
  }

  void flush_chunk() {
    if (chunk.b.empty()) return;
    const std::vector<std::uint8_t> packed = compress(config.compression, chunk.b.data(), chunk.b.size());
    ChunkIndexEntry entry;
    entry.start_ns = chunk_first == ~std::uint64_t{0} ? 0 : chunk_first;
    entry.end_ns = chunk_last;
    entry.offset = offset;
    entry.compressed = packed.size();
    entry.uncompressed = chunk.b.size();
    Bytes c;
    c.u64(entry.start_ns);
    c.u64(entry.end_ns);
    c.u64(chunk.b.size());
    c.u32(crc32_of(chunk.b.data(), chunk.b.size()));
    c.str(config.compression == Codec::Zstd ? "zstd" : config.compression == Codec::Lz4 ? "lz4" : "");
    c.u64(packed.size());
    c.raw(packed.data(), packed.size());
    Bytes record;
    record.record(kChunk, c);
    put(record);
    entry.length = record.b.size();
    const std::uint64_t index_start = offset;
    for (const auto& [channel, pairs] : chunk_index) {
      Bytes m;
      m.u16(channel);
      m.u32(static_cast<std::uint32_t>(pairs.size() * 16));
      for (const auto& [t, at] : pairs) {
        m.u64(t);
        m.u64(at);
      }
      entry.index_offsets[channel] = offset;
      Bytes r;
      r.record(kMessageIndex, m);
      put(r);
    }
    entry.index_length = offset - index_start;
    chunks.push_back(std::move(entry));
    chunk.b.clear();
    chunk_index.clear();
    chunk_first = ~std::uint64_t{0};
    chunk_last = 0;
  }

  void write_summary() {
    Bytes data_end;
    data_end.u32(0);  // no data-section CRC
    Bytes r;
    r.record(kDataEnd, data_end);
    put(r);
    const std::uint64_t summary_start = offset;
    std::vector<std::tuple<std::uint8_t, std::uint64_t, std::uint64_t>> groups;
    auto group = [&](std::uint8_t op, const std::vector<Bytes>& contents) {
      if (contents.empty()) return;
      const std::uint64_t start = offset;
      for (const Bytes& content : contents) {
        Bytes rec;
        rec.record(op, content);
        put(rec);
      }
      groups.emplace_back(op, start, offset - start);
    };
    group(kSchema, schema_records);
    group(kChannel, channel_records);
    Bytes stats;
    stats.u64(messages);
    stats.u16(static_cast<std::uint16_t>(schema_records.size()));
    stats.u32(static_cast<std::uint32_t>(channel_records.size()));
    stats.u32(0);  // attachments
    stats.u32(0);  // metadata
    stats.u32(static_cast<std::uint32_t>(chunks.size()));
    stats.u64(messages > 0 ? first_ns : 0);
    stats.u64(last_ns);
    stats.u32(static_cast<std::uint32_t>(counts.size() * 10));
    for (const auto& [channel, n] : counts) {
      stats.u16(channel);
      stats.u64(n);
    }
    group(kStatistics, {stats});
    std::vector<Bytes> indexes;
    for (const ChunkIndexEntry& e : chunks) {
      Bytes c;
      c.u64(e.start_ns);
      c.u64(e.end_ns);
      c.u64(e.offset);
      c.u64(e.length);
      c.u32(static_cast<std::uint32_t>(e.index_offsets.size() * 10));
      for (const auto& [channel, at] : e.index_offsets) {
        c.u16(channel);
        c.u64(at);
      }
      c.u64(e.index_length);
      c.str(config.compression == Codec::Zstd ? "zstd" : config.compression == Codec::Lz4 ? "lz4" : "");
      c.u64(e.compressed);
      c.u64(e.uncompressed);
      indexes.push_back(std::move(c));
    }
    group(kChunkIndex, indexes);
    const std::uint64_t offsets_start = offset;
    for (const auto& [op, start, length] : groups) {
      Bytes so;
      so.u8(op);
      so.u64(start);
      so.u64(length);
      Bytes rec;
      rec.record(kSummaryOffset, so);
      put(rec);
    }
    Bytes footer;
    footer.u64(summary_start);
    footer.u64(offsets_start);
    footer.u32(0);  // no summary CRC
    Bytes f;
    f.record(kFooter, footer);
    put(f);
    Bytes magic;
    magic.raw(kMagic, 8);
    put(magic);
  }
};

McapWriter::McapWriter(const fs::path& file, McapWriterConfig config)
    : impl_(std::make_unique<Impl>(file, std::move(config))) {
  Bytes start;
  start.raw(kMagic, 8);
  Bytes header;
  header.str(impl_->config.profile);
  header.str(impl_->config.library);
  start.record(kHeader, header);
  impl_->put(start);
}

McapWriter::~McapWriter() = default;

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  const auto id = static_cast<std::uint16_t>(impl_->schema_records.size() + 1);
  Bytes s;
  s.u16(id);
  s.str(name);
  s.str(encoding);
  s.str(data);
  impl_->chunk.record(kSchema, s);
  impl_->schema_records.push_back(std::move(s));
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding) {
  if (schema_id == 0 || schema_id > impl_->schema_records.size())
    throw std::invalid_argument("McapWriter: channel " + topic + " names no schema added before it");
  const auto id = static_cast<std::uint16_t>(impl_->channel_records.size() + 1);
  Bytes c;
  c.u16(id);
  c.u16(schema_id);
  c.str(topic);
  c.str(message_encoding);
  c.u32(0);  // no metadata
  impl_->chunk.record(kChannel, c);
  impl_->channel_records.push_back(std::move(c));
  return id;
}

void McapWriter::write(std::uint16_t channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                       const std::vector<std::uint8_t>& data) {
  Impl& w = *impl_;
  if (channel == 0 || channel > w.channel_records.size())
    throw std::invalid_argument("McapWriter: message on channel " + std::to_string(channel) +
                                ", never added");
  auto last = w.last_time.find(channel);
  if (last != w.last_time.end() && log_time_ns < last->second)
    throw std::invalid_argument("McapWriter: log times go backwards on channel " + std::to_string(channel));
  w.last_time[channel] = log_time_ns;
  Bytes m;
  m.u16(channel);
  m.u32(static_cast<std::uint32_t>(w.counts[channel]));
  m.u64(log_time_ns);
  m.u64(publish_time_ns);
  m.raw(data.data(), data.size());
  w.chunk_index[channel].emplace_back(log_time_ns, w.chunk.b.size());
  w.chunk.record(kMessage, m);
  ++w.counts[channel];
  ++w.messages;
  w.first_ns = std::min(w.first_ns, log_time_ns);
  w.last_ns = std::max(w.last_ns, log_time_ns);
  w.chunk_first = std::min(w.chunk_first, log_time_ns);
  w.chunk_last = std::max(w.chunk_last, log_time_ns);
  if (w.chunk.b.size() >= w.config.chunk_bytes) w.flush_chunk();
}

void McapWriter::close() {
  if (impl_->closed) return;
  impl_->flush_chunk();
  impl_->write_summary();
  impl_->file.commit();
  impl_->closed = true;
}

}  // namespace arbor::ros2
