#include "arbor/io/map_bundle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "arbor/io/atomic_file.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/g2o.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/text_parse.hpp"

namespace arbor::io {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "arbor-map";
constexpr char kContextMagic[4] = {'A', 'R', 'S', 'C'};

fs::path keyframe_file(const fs::path& dir, std::size_t id) {
  return dir / "keyframes" / fmt::format("{:06d}.pcd", id);
}

std::string read_whole(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(file, "", "cannot open the file (a map bundle needs it)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}
void put_floats(std::string& out, const float* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, &v[i], 4);
    put_u32(out, bits);
  }
}

// The descriptors, little-endian: "ARSC", u32 version 1, u32 count, u32 rings, u32 sectors, then
// per keyframe the descriptor (row-major, rings x sectors), the ring key and the sector key, float32.
std::string encode_contexts(const MapBundle& b) {
  const auto rings = static_cast<std::uint32_t>(b.scan_context.rings);
  const auto sectors = static_cast<std::uint32_t>(b.scan_context.sectors);
  std::string out(kContextMagic, 4);
  put_u32(out, 1);
  put_u32(out, static_cast<std::uint32_t>(b.keyframes.size()));
  put_u32(out, rings);
  put_u32(out, sectors);
  for (const BundleKeyframe& k : b.keyframes) {
    const loop::ScanContext& c = k.context;
    if (c.descriptor.rows() != b.scan_context.rings || c.descriptor.cols() != b.scan_context.sectors ||
        c.ring_key.size() != b.scan_context.rings || c.sector_key.size() != b.scan_context.sectors)
      throw std::invalid_argument("write_map_bundle: a keyframe's descriptor does not match scan_context");
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = c.descriptor;
    put_floats(out, rows.data(), static_cast<std::size_t>(rows.size()));
    put_floats(out, c.ring_key.data(), static_cast<std::size_t>(c.ring_key.size()));
    put_floats(out, c.sector_key.data(), static_cast<std::size_t>(c.sector_key.size()));
  }
  return out;
}

class ByteReader {
 public:
  ByteReader(const fs::path& file, std::string bytes) : file_(file), bytes_(std::move(bytes)) {}
  std::uint32_t u32() {
    need(4);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes_[at_ + i])) << (8 * i);
    at_ += 4;
    return v;
  }
  float f32() {
    const std::uint32_t bits = u32();
    float v;
    std::memcpy(&v, &bits, 4);
    if (!std::isfinite(v)) throw FormatError(file_, at_byte(at_ - 4), "a descriptor value is not finite");
    return v;
  }
  void need(std::size_t n) const {
    if (bytes_.size() - at_ < n) throw FormatError(file_, at_byte(at_), "truncated (the file ends early)");
  }
  bool done() const { return at_ == bytes_.size(); }
  std::size_t at() const { return at_; }

 private:
  fs::path file_;
  std::string bytes_;
  std::size_t at_ = 0;
};

std::vector<loop::ScanContext> decode_contexts(const fs::path& file, std::size_t count, int rings,
                                               int sectors) {
  ByteReader r(file, read_whole(file));
  r.need(4);
  if (read_whole(file).compare(0, 4, kContextMagic, 4) != 0)
    throw FormatError(file, at_byte(0), "not a Scan Context file (no ARSC magic)");
  r.u32();
  if (const std::uint32_t v = r.u32(); v != 1)
    throw FormatError(file, at_byte(4), fmt::format("descriptor file version {} (this arbor reads 1)", v));
  const std::uint32_t n = r.u32(), nr = r.u32(), ns = r.u32();
  if (n != count)
    throw FormatError(file, at_byte(8),
                      fmt::format("{} descriptors, the manifest says {} keyframes", n, count));
  if (static_cast<int>(nr) != rings || static_cast<int>(ns) != sectors)
    throw FormatError(file, at_byte(12),
                      fmt::format("{} x {} descriptors, the manifest says {} x {}", nr, ns, rings, sectors));
  std::vector<loop::ScanContext> out(n);
  for (loop::ScanContext& c : out) {
    r.need((static_cast<std::size_t>(nr) * ns + nr + ns) * 4);
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows(nr, ns);
    for (Eigen::Index i = 0; i < rows.size(); ++i) rows.data()[i] = r.f32();
    c.descriptor = rows;
    c.ring_key.resize(nr);
    for (std::uint32_t i = 0; i < nr; ++i) c.ring_key[i] = r.f32();
    c.sector_key.resize(ns);
    for (std::uint32_t i = 0; i < ns; ++i) c.sector_key[i] = r.f32();
  }
  if (!r.done()) throw FormatError(file, at_byte(r.at()), "bytes after the last descriptor");
  return out;
}

std::string pose_text(const Eigen::Isometry3d& T) {
  std::string s;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) s += " " + format_round_trip(T.matrix()(r, c));
  return s;
}

json manifest_json(const MapBundle& b, std::size_t map_points) {
  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {-lo[0], -lo[1]};
  double path_m = 0.0;
  for (std::size_t i = 0; i < b.keyframes.size(); ++i) {
    const Eigen::Vector3d p = b.keyframes[i].T_map_lidar.translation();
    for (int a = 0; a < 2; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
    if (i > 0 && b.keyframes[i].session == b.keyframes[i - 1].session)
      path_m += (p - b.keyframes[i - 1].T_map_lidar.translation()).norm();
  }
  const bool any = !b.keyframes.empty();
  return {{"format", kFormat},
          {"version", kMapBundleVersion},
          {"written_by", b.written_by},
          {"frame", "map: the LiDAR frame of the first session's first scan"},
          {"sessions", b.sessions},
          {"keyframes", b.keyframes.size()},
          {"map_points", map_points},
          {"extent_m", {any ? hi[0] - lo[0] : 0.0, any ? hi[1] - lo[1] : 0.0}},
          {"path_m", path_m},
          {"keyframe_leaf_m", b.keyframe_leaf_m},
          {"scan_context",
           {{"rings", b.scan_context.rings},
            {"sectors", b.scan_context.sectors},
            {"max_range_m", b.scan_context.max_range_m},
            {"sensor_height_m", b.scan_context.sensor_height_m}}},
          {"files",
           {{"keyframes", "keyframes.txt"},
            {"clouds", "keyframes/NNNNNN.pcd"},
            {"scan_context", "scan_context.bin"},
            {"graph", "graph.g2o"},
            {"config", "config.yaml"},
            {"map", "map.pcd"}}}};
}

json parse_manifest(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  if (!fs::is_regular_file(file))
    throw FileError(file, "", "no manifest.json: not a map bundle, or its save did not finish");
  json m;
  try {
    m = json::parse(read_whole(file));
  } catch (const json::exception& e) {
    throw FormatError(file, "", std::string("not valid JSON: ") + e.what());
  }
  if (!m.is_object() || !m.contains("format") || m["format"] != kFormat)
    throw FormatError(file, "format", "not an arbor map bundle (\"format\" is not \"arbor-map\")");
  if (!m.contains("version") || !m["version"].is_number_integer())
    throw FormatError(file, "version", "no integer format version");
  const int v = m["version"].get<int>();
  if (v > kMapBundleVersion)
    throw FormatError(
        file, "version",
        fmt::format("format version {} was written by a newer arbor ({}); this one reads versions "
                    "up to {}: use a newer arbor",
                    v, m.value("written_by", std::string("unknown")), kMapBundleVersion));
  if (v < 1) throw FormatError(file, "version", fmt::format("format version {} does not exist", v));
  return m;
}

template <typename T>
T manifest_field(const json& m, const fs::path& file, const char* key) {
  try {
    return m.at(key).get<T>();
  } catch (const json::exception&) {
    throw FormatError(file, key, "missing or of the wrong type");
  }
}

}  // namespace

bool is_map_bundle(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && fs::is_regular_file(dir / "manifest.json", ec);
}

void write_map_bundle(const fs::path& dir, const MapBundle& b,
                      const std::function<void(const fs::path& map_pcd)>& write_map) {
  std::error_code failed;
  fs::create_directories(dir / "keyframes", failed);
  if (failed) throw FileError(dir, "", "cannot create the map bundle's folder: " + failed.message());
  // A bundle being replaced stops being one until its new manifest is written.
  fs::remove(dir / "manifest.json", failed);
  std::string index = "# id session stamp_s T_map_lidar (3x4 row-major)\n";
  for (std::size_t i = 0; i < b.keyframes.size(); ++i) {
    const BundleKeyframe& k = b.keyframes[i];
    write_pcd(keyframe_file(dir, i), k.cloud, PcdEncoding::Binary);
    index +=
        fmt::format("{} {} {}{}\n", i, k.session, format_round_trip(k.stamp_s), pose_text(k.T_map_lidar));
  }
  // Keyframe clouds of an older, longer bundle in the same folder.
  for (std::size_t i = b.keyframes.size(); fs::exists(keyframe_file(dir, i)); ++i)
    fs::remove(keyframe_file(dir, i));
  write_file_atomically(dir / "keyframes.txt", index);
  write_file_atomically(dir / "scan_context.bin", encode_contexts(b));
  write_g2o(dir / "graph.g2o", b.graph);
  write_file_atomically(dir / "config.yaml", b.frontend_yaml);
  write_map(dir / "map.pcd");
  std::size_t map_points = 0;
  if (fs::is_regular_file(dir / "map.pcd")) {
    // The point count from the header (the map is not read back whole).
    std::ifstream in(dir / "map.pcd");
    for (std::string line; std::getline(in, line) && line.rfind("DATA", 0) != 0;)
      if (line.rfind("POINTS ", 0) == 0) map_points = std::stoull(line.substr(7));
  }
  write_file_atomically(dir / "manifest.json", manifest_json(b, map_points).dump(2) + "\n");
}

MapManifest read_map_manifest(const fs::path& dir) {
  const json m = parse_manifest(dir);
  const fs::path file = dir / "manifest.json";
  MapManifest out;
  out.version = m["version"].get<int>();
  out.written_by = m.value("written_by", std::string());
  out.sessions = manifest_field<int>(m, file, "sessions");
  out.keyframes = manifest_field<std::size_t>(m, file, "keyframes");
  out.map_points = m.value("map_points", std::size_t{0});
  if (m.contains("extent_m") && m["extent_m"].is_array() && m["extent_m"].size() == 2) {
    out.extent_m[0] = m["extent_m"][0].get<double>();
    out.extent_m[1] = m["extent_m"][1].get<double>();
  }
  out.path_m = m.value("path_m", 0.0);
  return out;
}

MapBundle read_map_bundle(const fs::path& dir) {
  const json m = parse_manifest(dir);
  const fs::path manifest = dir / "manifest.json";
  MapBundle b;
  b.version = m["version"].get<int>();
  b.written_by = m.value("written_by", std::string());
  b.sessions = manifest_field<int>(m, manifest, "sessions");
  b.keyframe_leaf_m = manifest_field<double>(m, manifest, "keyframe_leaf_m");
  const std::size_t count = manifest_field<std::size_t>(m, manifest, "keyframes");
  if (!m.contains("scan_context") || !m["scan_context"].is_object())
    throw FormatError(manifest, "scan_context", "missing");
  const json& sc = m["scan_context"];
  b.scan_context.rings = manifest_field<int>(sc, manifest, "rings");
  b.scan_context.sectors = manifest_field<int>(sc, manifest, "sectors");
  b.scan_context.max_range_m = manifest_field<double>(sc, manifest, "max_range_m");
  b.scan_context.sensor_height_m = manifest_field<double>(sc, manifest, "sensor_height_m");
  try {
    b.scan_context.validate();
  } catch (const std::invalid_argument& e) {
    throw FormatError(manifest, "scan_context", e.what());
  }
  if (b.sessions < 1) throw FormatError(manifest, "sessions", "must be at least 1");

  const fs::path index = dir / "keyframes.txt";
  std::istringstream lines(read_whole(index));
  std::size_t line_number = 0;
  for (std::string line; std::getline(lines, line);) {
    ++line_number;
    if (is_blank(line) || is_comment(line)) continue;
    const std::vector<double> v = parse_numbers_exact(line, 15, index, line_number);
    if (v[0] != static_cast<double>(b.keyframes.size()))
      throw FormatError(index, at_line(line_number), fmt::format("keyframe id {} out of order", v[0]));
    if (v[1] < 1 || v[1] > b.sessions || v[1] != std::floor(v[1]))
      throw FormatError(index, at_line(line_number),
                        fmt::format("session {} is not 1..{}", v[1], b.sessions));
    BundleKeyframe k;
    k.session = static_cast<int>(v[1]);
    k.stamp_s = v[2];
    k.T_map_lidar = checked_isometry_from_3x4(v.data() + 3, index, line_number);
    b.keyframes.push_back(std::move(k));
  }
  if (b.keyframes.size() != count)
    throw FormatError(index, "",
                      fmt::format("{} keyframes, the manifest says {}", b.keyframes.size(), count));
  std::vector<loop::ScanContext> contexts =
      decode_contexts(dir / "scan_context.bin", count, b.scan_context.rings, b.scan_context.sectors);
  for (std::size_t i = 0; i < count; ++i) {
    b.keyframes[i].context = std::move(contexts[i]);
    b.keyframes[i].cloud = read_pcd(keyframe_file(dir, i));
  }
  b.graph = read_g2o(dir / "graph.g2o");
  if (b.graph.nodes().size() != count)
    throw FormatError(dir / "graph.g2o", "",
                      fmt::format("{} nodes, the manifest says {} keyframes", b.graph.nodes().size(), count));
  b.frontend_yaml = read_whole(dir / "config.yaml");
  return b;
}

}  // namespace arbor::io
