#include "arbor/ros2/bag2.hpp"

#include <yaml-cpp/yaml.h>

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <limits>
#include <map>
#include <system_error>

#include "arbor/io/error.hpp"
#include "arbor/io/natural_sort.hpp"
#include "arbor/ros2/compression.hpp"
#include "arbor/ros2/db3.hpp"
#include "arbor/ros2/mcap.hpp"

namespace arbor::ros2 {
namespace fs = std::filesystem;
namespace {

std::string lower_extension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// ".mcap", ".db3", or those followed by ".zstd" (rosbag2's file compression); "" otherwise.
std::string storage_extension(const fs::path& p) {
  std::string ext = lower_extension(p);
  if (ext == ".zstd") ext = lower_extension(p.stem());
  return ext == ".mcap" || ext == ".db3" ? ext : std::string();
}

struct Metadata {
  std::string storage;             ///< storage_identifier
  std::vector<std::string> files;  ///< relative_file_paths
  std::string compression_format, compression_mode;
};

Metadata read_metadata(const fs::path& file) {
  Metadata m;
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    const YAML::Node info = root["rosbag2_bagfile_information"];
    if (!info || !info.IsMap())
      throw io::FormatError(file, "rosbag2_bagfile_information", "missing: not a rosbag2 metadata.yaml");
    if (info["storage_identifier"]) m.storage = info["storage_identifier"].as<std::string>();
    const YAML::Node paths = info["relative_file_paths"];
    if (!paths || !paths.IsSequence() || paths.size() == 0)
      throw io::FormatError(file, "relative_file_paths", "missing or empty: the bag's files are not listed");
    for (const YAML::Node& p : paths) m.files.push_back(p.as<std::string>());
    if (info["compression_format"]) m.compression_format = info["compression_format"].as<std::string>();
    if (info["compression_mode"]) m.compression_mode = info["compression_mode"].as<std::string>();
  } catch (const YAML::BadFile&) {
    throw io::FileError(file, "", "cannot be read");
  } catch (const YAML::Exception& e) {
    throw io::FormatError(
        file, e.mark.is_null() ? "" : io::at_line(static_cast<std::size_t>(e.mark.line) + 1), e.msg);
  }
  std::transform(m.compression_mode.begin(), m.compression_mode.end(), m.compression_mode.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return m;
}

/// The first bytes of every MCAP message, kept while indexing (the index pass decompresses every
/// chunk anyway): a scan index needs only the header stamp, and reading it later would decompress
/// every chunk a second time.
constexpr std::size_t kHeadBytes = 16;

struct StorageFile {
  fs::path path;  ///< as the user's bag names it (errors name this, not a temporary copy)
  std::unique_ptr<McapFile> mcap;
  std::unique_ptr<Db3File> db3;
  std::vector<std::vector<std::uint8_t>> heads;  ///< MCAP: each message's first kHeadBytes bytes
};

}  // namespace

struct Bag2::Impl {
  fs::path path;
  std::string storage, compression = "none";
  std::vector<fs::path> files;
  std::vector<StorageFile> storage_files;
  bool message_compressed = false;
  fs::path scratch;  ///< decompressed copies of FILE-compressed storage
  std::int64_t first_ns = 0, last_ns = 0;
  std::uint64_t count = 0;

  ~Impl() {
    std::error_code ec;
    if (!scratch.empty()) fs::remove_all(scratch, ec);
  }

  fs::path scratch_copy(const fs::path& compressed) {
    static std::atomic<int> serial{0};
    if (scratch.empty()) {
      scratch = fs::temp_directory_path() /
                ("arbor-bag2-" + std::to_string(::getpid()) + "-" + std::to_string(serial++));
      fs::create_directories(scratch);
    }
    const fs::path out = scratch / compressed.stem().filename();
    decompress_zstd_file(compressed, out);
    return out;
  }

  void open_file(const fs::path& file, bool file_compressed) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      throw io::FileError(file, "", "is listed in the bag's metadata.yaml but does not exist");
    StorageFile s;
    s.path = file;
    const fs::path readable = file_compressed ? scratch_copy(file) : file;
    const std::string ext = storage_extension(file);
    try {
      if (ext == ".mcap") {
        auto& heads = s.heads;
        s.mcap = std::make_unique<McapFile>(
            readable, [&heads](const McapMessageRef&, const std::uint8_t* data, std::size_t size) {
              heads.emplace_back(data, data + std::min(size, kHeadBytes));
            });
      } else {
        s.db3 = std::make_unique<Db3File>(readable);
      }
    } catch (const io::IoError& e) {
      if (!file_compressed) throw;
      throw io::FormatError(file, e.where(), e.message());  // name the user's file, not the copy
    }
    storage_files.push_back(std::move(s));
  }

  void open(const fs::path& p) {
    path = p;
    std::error_code ec;
    if (!fs::exists(p, ec)) throw io::FileError(p, "", "does not exist");
    Metadata meta;
    std::vector<fs::path> listed;
    if (fs::is_directory(p, ec)) {
      if (fs::exists(p / "metadata.yaml", ec)) {
        meta = read_metadata(p / "metadata.yaml");
        for (const std::string& f : meta.files) listed.push_back(p / f);
      } else {
        for (const fs::directory_entry& e : fs::directory_iterator(p)) {
          if (e.is_regular_file() && !storage_extension(e.path()).empty()) listed.push_back(e.path());
        }
        std::sort(listed.begin(), listed.end(), [](const fs::path& a, const fs::path& b) {
          return io::natural_less(a.filename().string(), b.filename().string());
        });
        if (listed.empty())
          throw io::FormatError(p, "", "is a directory with neither a metadata.yaml nor .mcap / .db3 files");
      }
    } else {
      if (storage_extension(p).empty())
        throw io::FormatError(p, "", "is not a ROS 2 bag (.mcap, .db3 or a bag directory)");
      listed.push_back(p);
    }
    const bool file_mode = meta.compression_mode == "FILE";
    message_compressed = meta.compression_mode == "MESSAGE";
    if ((file_mode || message_compressed) && meta.compression_format != "zstd") {
      throw io::ConfigError(
          p / "metadata.yaml", "compression_format",
          "'" + meta.compression_format + "' (rosbag2 compresses with zstd; arbor reads that)");
    }
    if (!meta.compression_mode.empty() && !file_mode && !message_compressed &&
        meta.compression_mode != "NONE") {
      throw io::ConfigError(p / "metadata.yaml", "compression_mode",
                            "'" + meta.compression_mode + "' (FILE, MESSAGE or none)");
    }
    for (const fs::path& f : listed) {
      const bool compressed_name = lower_extension(f) == ".zstd";
      if (storage_extension(f).empty()) throw io::FormatError(f, "", "is not an .mcap or .db3 storage file");
      open_file(f, compressed_name);
      files.push_back(f);
    }
    const std::string ext = storage_extension(files.front());
    storage = ext == ".mcap" ? "mcap" : "sqlite3";
    if (!meta.storage.empty() && meta.storage != storage) {
      throw io::FormatError(p / "metadata.yaml", "storage_identifier",
                            "'" + meta.storage + "', but its files are " + storage);
    }
    describe_compression(file_mode);
    span();
  }

  void describe_compression(bool file_mode) {
    std::vector<std::string> parts;
    for (const StorageFile& s : storage_files) {
      if (!s.mcap) continue;
      for (const std::string& c : s.mcap->chunk_compressions()) {
        const std::string word = (c.empty() ? "uncompressed" : c) + " chunks";
        if (std::find(parts.begin(), parts.end(), word) == parts.end()) parts.push_back(word);
      }
    }
    if (message_compressed) parts.emplace_back("zstd messages");
    if (file_mode) parts.emplace_back("zstd files");
    std::string words;
    for (const std::string& w : parts) words += (words.empty() ? "" : ", ") + w;
    compression = words.empty() || words == "uncompressed chunks" ? "none" : words;
  }

  void span() {
    first_ns = std::numeric_limits<std::int64_t>::max();
    last_ns = std::numeric_limits<std::int64_t>::min();
    for (const StorageFile& s : storage_files) {
      if (s.mcap) {
        for (const McapMessageRef& m : s.mcap->messages()) {
          first_ns = std::min(first_ns, static_cast<std::int64_t>(m.log_time_ns));
          last_ns = std::max(last_ns, static_cast<std::int64_t>(m.log_time_ns));
          ++count;
        }
      } else {
        for (const Db3Topic& t : s.db3->topics()) {
          if (t.messages == 0) continue;
          first_ns = std::min(first_ns, t.first_ns);
          last_ns = std::max(last_ns, t.last_ns);
          count += t.messages;
        }
      }
    }
    if (count == 0) first_ns = last_ns = 0;
  }
};

Bag2::Bag2(const fs::path& path) : impl_(std::make_unique<Impl>()) { impl_->open(path); }
Bag2::~Bag2() = default;
Bag2::Bag2(Bag2&&) noexcept = default;
Bag2& Bag2::operator=(Bag2&&) noexcept = default;

const fs::path& Bag2::path() const { return impl_->path; }
const std::string& Bag2::storage() const { return impl_->storage; }
const std::string& Bag2::compression() const { return impl_->compression; }
const std::vector<fs::path>& Bag2::files() const { return impl_->files; }
double Bag2::start_s() const { return static_cast<double>(impl_->first_ns) * 1e-9; }
double Bag2::end_s() const { return static_cast<double>(impl_->last_ns) * 1e-9; }
std::uint64_t Bag2::message_count() const { return impl_->count; }

std::vector<Bag2Topic> Bag2::topics() const {
  std::map<std::string, Bag2Topic> by_name;
  for (const StorageFile& s : impl_->storage_files) {
    if (s.db3) {
      for (const Db3Topic& t : s.db3->topics()) {
        Bag2Topic& out = by_name[t.name];
        out.name = t.name;
        out.type = t.type;
        out.serialization_format = t.serialization_format;
        out.messages += t.messages;
      }
      continue;
    }
    const auto& channels = s.mcap->channels();
    const auto& schemas = s.mcap->schemas();
    for (const auto& [id, ch] : channels) {
      Bag2Topic& out = by_name[ch.topic];
      out.name = ch.topic;
      const auto schema = schemas.find(ch.schema_id);
      if (schema != schemas.end()) out.type = schema->second.name;
      out.serialization_format = ch.message_encoding;
    }
    for (const McapMessageRef& m : s.mcap->messages()) ++by_name[channels.at(m.channel).topic].messages;
  }
  std::vector<Bag2Topic> out;
  for (auto& [name, t] : by_name) out.push_back(std::move(t));
  return out;
}

std::vector<Bag2MessageRef> Bag2::messages(const std::string& topic) const {
  std::vector<Bag2MessageRef> out;
  for (std::uint32_t f = 0; f < impl_->storage_files.size(); ++f) {
    const StorageFile& s = impl_->storage_files[f];
    if (s.db3) {
      for (const Db3Topic& t : s.db3->topics()) {
        if (t.name != topic) continue;
        for (const Db3MessageRef& m : s.db3->messages(t.id)) out.push_back({f, m.row, m.log_time_ns});
      }
      continue;
    }
    const auto& channels = s.mcap->channels();
    const auto& refs = s.mcap->messages();
    for (std::size_t k = 0; k < refs.size(); ++k) {
      if (channels.at(refs[k].channel).topic == topic)
        out.push_back({f, static_cast<std::int64_t>(k), static_cast<std::int64_t>(refs[k].log_time_ns)});
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Bag2MessageRef& a, const Bag2MessageRef& b) {
    return a.log_time_ns < b.log_time_ns;
  });
  return out;
}

std::vector<std::uint8_t> Bag2::read(const Bag2MessageRef& m) const {
  const StorageFile& s = impl_->storage_files.at(m.file);
  std::vector<std::uint8_t> bytes =
      s.db3 ? s.db3->read(m.key) : s.mcap->read(s.mcap->messages().at(static_cast<std::size_t>(m.key)));
  if (!impl_->message_compressed) return bytes;
  return decompress(Codec::Zstd, bytes.data(), bytes.size(), 0, s.path,
                    "message at " + std::to_string(m.log_time_ns) + " ns");
}

std::vector<std::uint8_t> Bag2::read_head(const Bag2MessageRef& m, std::size_t n) const {
  const StorageFile& s = impl_->storage_files.at(m.file);
  if (s.mcap && !impl_->message_compressed && n <= kHeadBytes) {
    const std::vector<std::uint8_t>& head = s.heads.at(static_cast<std::size_t>(m.key));
    return std::vector<std::uint8_t>(head.begin(),
                                     head.begin() + static_cast<std::ptrdiff_t>(std::min(n, head.size())));
  }
  std::vector<std::uint8_t> bytes = s.db3 && !impl_->message_compressed ? s.db3->read(m.key, n) : read(m);
  if (bytes.size() > n) bytes.resize(n);
  return bytes;
}

const fs::path& Bag2::file_of(const Bag2MessageRef& m) const { return impl_->storage_files.at(m.file).path; }

bool is_bag2(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (fs::exists(path / "metadata.yaml", ec)) return true;
    for (const fs::directory_entry& e : fs::directory_iterator(path, ec)) {
      if (e.is_regular_file() && !storage_extension(e.path()).empty()) return true;
    }
    return false;
  }
  return !storage_extension(path).empty();
}

}  // namespace arbor::ros2
