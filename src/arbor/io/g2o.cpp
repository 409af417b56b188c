#include "arbor/io/g2o.hpp"
#include "arbor/io/atomic_file.hpp"

#include <unistd.h>

#include <charconv>
#include <fstream>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/text_parse.hpp"

namespace arbor::io {
namespace {

constexpr std::string_view kVertexTag = "VERTEX_SE3:QUAT";
constexpr std::string_view kEdgeTag = "EDGE_SE3:QUAT";
constexpr std::string_view kFixTag = "FIX";
constexpr std::size_t kVertexFields = 8;         // id x y z qx qy qz qw
constexpr std::size_t kEdgeFields = 2 + 7 + 21;  // from to x y z qx qy qz qw + upper triangle

// The graph is assembled only after the whole file is parsed, because g2o allows an edge or FIX line
// before the vertex it names; each record keeps its line for the errors found at that stage.
struct VertexRecord {
  std::size_t id;
  Eigen::Isometry3d pose;
  std::size_t line;
};
struct EdgeRecord {
  backend::PoseEdge edge;
  std::size_t line;
};
struct FixRecord {
  std::size_t id;
  std::size_t line;
};
struct G2oRecords {
  std::vector<VertexRecord> vertices;
  std::vector<EdgeRecord> edges;
  std::vector<FixRecord> fixes;
};

std::size_t parse_id(std::string_view token, const std::filesystem::path& file, std::size_t line) {
  std::size_t id = 0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, id);
  if (token.empty() || ec != std::errc() || ptr != end) {
    throw FormatError(file, at_line(line),
                      "expected a non-negative integer id, found '" + std::string(token.substr(0, 40)) + "'");
  }
  return id;
}

void require_fields(const std::vector<std::string_view>& tokens, std::size_t expected,
                    std::string_view layout, const std::filesystem::path& file, std::size_t line) {
  if (tokens.size() - 1 != expected) {
    throw FormatError(file, at_line(line),
                      std::string(tokens[0]) + " expects " + std::to_string(expected) + " fields (" +
                          std::string(layout) + "), found " + std::to_string(tokens.size() - 1));
  }
}

// Seven tokens x y z qx qy qz qw starting at tokens[first].
Eigen::Isometry3d parse_pose(const std::vector<std::string_view>& tokens, std::size_t first,
                             const std::filesystem::path& file, std::size_t line) {
  static constexpr const char* kNames[7] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
  double v[7];
  for (std::size_t i = 0; i < 7; ++i) v[i] = parse_finite_double(tokens[first + i], file, line, kNames[i]);
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (!(q.norm() > 1e-12)) {
    throw FormatError(file, at_line(line), "quaternion has zero norm, expected a unit quaternion");
  }
  return isometry_from_tq(Eigen::Vector3d(v[0], v[1], v[2]), q.normalized());
}

VertexRecord parse_vertex(const std::vector<std::string_view>& tokens, const std::filesystem::path& file,
                          std::size_t line) {
  require_fields(tokens, kVertexFields, "id x y z qx qy qz qw", file, line);
  return VertexRecord{parse_id(tokens[1], file, line), parse_pose(tokens, 2, file, line), line};
}

EdgeRecord parse_edge(const std::vector<std::string_view>& tokens, const std::filesystem::path& file,
                      std::size_t line) {
  require_fields(tokens, kEdgeFields, "from to x y z qx qy qz qw and 21 information entries", file, line);
  backend::PoseEdge edge;
  edge.from = parse_id(tokens[1], file, line);
  edge.to = parse_id(tokens[2], file, line);
  edge.T_from_to = parse_pose(tokens, 3, file, line);
  std::size_t k = 10;
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) {
      const double value = parse_finite_double(tokens[k++], file, line, "information entry");
      edge.information(r, c) = value;
      edge.information(c, r) = value;
    }
  }
  edge.kind = edge.to == edge.from + 1 ? backend::EdgeKind::Odometry : backend::EdgeKind::Loop;
  return EdgeRecord{edge, line};
}

G2oRecords parse_records(const std::filesystem::path& file) {
  LineReader reader(file);
  G2oRecords records;
  std::string_view text;
  while (reader.next(text)) {
    if (is_blank(text) || is_comment(text)) continue;
    const std::size_t line = reader.line_number();
    const std::vector<std::string_view> tokens = split_whitespace(text);
    if (tokens[0] == kVertexTag) {
      records.vertices.push_back(parse_vertex(tokens, file, line));
    } else if (tokens[0] == kEdgeTag) {
      records.edges.push_back(parse_edge(tokens, file, line));
    } else if (tokens[0] == kFixTag) {
      if (tokens.size() < 2) throw FormatError(file, at_line(line), "FIX expects at least one vertex id");
      for (std::size_t i = 1; i < tokens.size(); ++i)
        records.fixes.push_back({parse_id(tokens[i], file, line), line});
    } else {
      throw FormatError(file, at_line(line),
                        "unknown tag '" + std::string(tokens[0].substr(0, 40)) + "', expected " +
                            std::string(kVertexTag) + ", " + std::string(kEdgeTag) + " or " +
                            std::string(kFixTag));
    }
  }
  return records;
}

backend::PoseGraph build_graph(const G2oRecords& records, const std::filesystem::path& file) {
  if (records.vertices.empty()) {
    throw FormatError(file, "", "no vertices, expected lines 'VERTEX_SE3:QUAT id x y z qx qy qz qw'");
  }
  backend::PoseGraph graph;
  // The graph's checks (duplicate id, unknown vertex, bad information) become format errors at the
  // line of the offending record.
  for (const VertexRecord& v : records.vertices) {
    try {
      graph.add_node(v.id, v.pose);
    } catch (const std::invalid_argument& e) {
      throw FormatError(file, at_line(v.line), std::string("vertex: ") + e.what());
    }
  }
  for (const EdgeRecord& e : records.edges) {
    try {
      graph.add_edge(e.edge);
    } catch (const std::invalid_argument& error) {
      throw FormatError(file, at_line(e.line), error.what());
    }
  }
  for (const FixRecord& f : records.fixes) {
    try {
      graph.set_fixed(f.id, true);
    } catch (const std::invalid_argument& e) {
      throw FormatError(file, at_line(f.line), std::string("FIX: ") + e.what());
    }
  }
  return graph;
}

void append_numbers(std::string& out, std::initializer_list<double> values) {
  for (const double value : values) {
    out += ' ';
    out += format_round_trip(value);
  }
}

std::string g2o_text(const backend::PoseGraph& graph) {
  std::string out;
  out.reserve(graph.size() * 160 + graph.edges().size() * 520);
  const auto append_pose = [&out](const Eigen::Isometry3d& T) {
    Eigen::Quaterniond q(T.rotation());
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // q and -q are one rotation; one sign keeps files diffable
    const Eigen::Vector3d t = T.translation();
    append_numbers(out, {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
  };
  for (const backend::PoseNode& node : graph.nodes()) {
    out += std::string(kVertexTag) + ' ' + std::to_string(node.id);
    append_pose(node.pose);
    out += '\n';
  }
  for (const backend::PoseEdge& edge : graph.edges()) {
    out += std::string(kEdgeTag) + ' ' + std::to_string(edge.from) + ' ' + std::to_string(edge.to);
    append_pose(edge.T_from_to);
    for (int r = 0; r < 6; ++r) {
      for (int c = r; c < 6; ++c) append_numbers(out, {edge.information(r, c)});
    }
    out += '\n';
  }
  std::string fixed;
  for (const backend::PoseNode& node : graph.nodes()) {
    if (node.fixed) fixed += ' ' + std::to_string(node.id);
  }
  if (!fixed.empty()) out += std::string(kFixTag) + fixed + '\n';
  return out;
}

}  // namespace

backend::PoseGraph read_g2o(const std::filesystem::path& file) {
  return build_graph(parse_records(file), file);
}

void write_g2o(const std::filesystem::path& file, const backend::PoseGraph& graph) {
  const std::string text = g2o_text(graph);
  write_file_atomically(file, text);
}

}  // namespace arbor::io
