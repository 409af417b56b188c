#include "arbor/io/detail/yaml_fields.hpp"

#include "arbor/io/atomic_file.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include "arbor/io/error.hpp"
#include "arbor/io/text_parse.hpp"

namespace arbor::io::detail {
namespace {

std::string line_of(const YAML::Mark& mark) { return at_line(static_cast<std::size_t>(mark.line) + 1); }

std::string parent_of(const std::string& key) {
  const std::size_t dot = key.rfind('.');
  return dot == std::string::npos ? std::string() : key.substr(0, dot);
}

std::string last_part(const std::string& key) {
  const std::size_t dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

std::string joined(const std::string& section, const std::string& name) {
  return section.empty() ? name : section + "." + name;
}

}  // namespace

std::string where_of(const std::string& key, const YAML::Mark& mark) {
  std::string where = "key " + key;
  if (!mark.is_null() && mark.line >= 0) where += " (" + line_of(mark) + ")";
  return where;
}

std::string describe(const YAML::Node& node) {
  if (node.IsNull()) return "no value";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "'" + node.Scalar() + "'" + (node.Tag() == "!" ? " (quoted)" : "");
}

YAML::Node load_yaml_file(const std::filesystem::path& file, const std::string& kind) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw FileError(file, "",
                    std::filesystem::exists(file, ec) ? "not a regular file" : "no such " + kind + " file");
  }
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw FileError(file, "", "cannot read the " + kind + " file");
  try {
    return YAML::Load(text.str());
  } catch (const YAML::ParserException& e) {
    throw FormatError(file, e.mark.is_null() ? "" : line_of(e.mark), "not valid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw FormatError(file, "", std::string("not valid YAML: ") + e.what());
  }
}

void require_top_map(const std::filesystem::path& file, const YAML::Node& root,
                     const std::string& empty_message) {
  if (root.IsNull()) throw ConfigError(file, "", empty_message);
  if (!root.IsMap())
    throw ConfigError(file, "", "expected a map of keys at the top level, got " + describe(root));
}

// ---- ValueParser ----------------------------------------------------------------------------

ValueParser::ValueParser(std::filesystem::path file, std::string key, const YAML::Mark& mark,
                         std::string list_example)
    : file_(std::move(file)), key_(std::move(key)), mark_(mark), list_example_(std::move(list_example)) {}

void ValueParser::fail(const std::string& message) const {
  throw ConfigError(file_, where_of(key_, mark_), message);
}

const std::string& ValueParser::plain(const YAML::Node& node, const std::string& expected) const {
  if (!node.IsScalar() || node.Tag() == "!") fail("expected " + expected + ", got " + describe(node));
  return node.Scalar();
}

template <class Real>
Real ValueParser::real(const YAML::Node& node) const {
  const std::string& s = plain(node, "a finite number");
  const char* begin = s.data() + (!s.empty() && s[0] == '+' ? 1 : 0);
  Real v = 0;
  const auto res = std::from_chars(begin, s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v))
    fail("expected a finite number, got " + describe(node));
  return v;
}

template <class Int>
Int ValueParser::integer(const YAML::Node& node, const char* expected) const {
  const std::string& s = plain(node, expected);
  Int v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size())
    fail(std::string("expected ") + expected + ", got " + describe(node));
  return v;
}

void ValueParser::operator()(float* out, const YAML::Node& node) const { *out = real<float>(node); }
void ValueParser::operator()(double* out, const YAML::Node& node) const { *out = real<double>(node); }
void ValueParser::operator()(int* out, const YAML::Node& node) const {
  *out = integer<int>(node, "an integer");
}
void ValueParser::operator()(std::uint64_t* out, const YAML::Node& node) const {
  *out = integer<std::uint64_t>(node, "a non-negative integer");
}

void ValueParser::operator()(bool* out, const YAML::Node& node) const {
  const std::string& s = plain(node, "true or false");
  if (s == "true" || s == "True" || s == "TRUE") {
    *out = true;
  } else if (s == "false" || s == "False" || s == "FALSE") {
    *out = false;
  } else {
    fail("expected true or false, got " + describe(node));
  }
}

void ValueParser::operator()(std::string* out, const YAML::Node& node) const {
  if (!node.IsScalar()) fail("expected a text, got " + describe(node));
  *out = node.Scalar();
}

void ValueParser::operator()(std::vector<float>* out, const YAML::Node& node) const {
  if (!node.IsSequence())
    fail("expected a list of numbers like " + list_example_ + ", got " + describe(node));
  std::vector<float> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const ValueParser element(file_, key_ + "[" + std::to_string(i) + "]", node[i].Mark());
    values.push_back(element.real<float>(node[i]));
  }
  *out = std::move(values);
}

std::string ValueParser::choice(const YAML::Node& node, const std::vector<std::string>& choices) const {
  std::string expected;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    expected += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  }
  const std::string& s = plain(node, expected);
  if (std::find(choices.begin(), choices.end(), s) == choices.end())
    fail("expected " + expected + ", got " + describe(node));
  return s;
}

// ---- MapApplier -----------------------------------------------------------------------------

MapApplier::MapApplier(std::filesystem::path file, std::vector<std::string> keys,
                       std::vector<std::string> passthrough, ReadValue read, std::string list_example)
    : file_(std::move(file)),
      keys_(std::move(keys)),
      passthrough_(std::move(passthrough)),
      read_(std::move(read)),
      list_example_(std::move(list_example)) {}

void MapApplier::apply(const YAML::Node& map, const std::string& section) {
  for (const auto& entry : map) {
    const YAML::Node& key_node = entry.first;
    if (!key_node.IsScalar()) {
      throw ConfigError(file_, where_of(joined(section, "?"), key_node.Mark()),
                        "a key must be a plain name, got " + describe(key_node));
    }
    const std::string key = joined(section, key_node.Scalar());
    remember(key, key_node.Mark());
    if (std::find(passthrough_.begin(), passthrough_.end(), key) != passthrough_.end()) continue;
    if (is_section(key)) {
      if (!entry.second.IsMap()) {
        throw ConfigError(file_, where_of(key, key_node.Mark()),
                          "expected a map of keys, got " + describe(entry.second));
      }
      apply(entry.second, key);
      continue;
    }
    const auto field = std::find(keys_.begin(), keys_.end(), key);
    if (field == keys_.end()) {
      throw ConfigError(file_, where_of(key, key_node.Mark()),
                        "unknown key; expected one of: " + expected_keys(section));
    }
    const ValueParser parser(file_, key, key_node.Mark(), list_example_);
    read_(static_cast<std::size_t>(field - keys_.begin()), parser, entry.second);
  }
}

YAML::Mark MapApplier::mark_of(const std::string& key) const {
  const auto it = marks_.find(key);
  return it == marks_.end() ? YAML::Mark::null_mark() : it->second;
}

void MapApplier::rethrow_invalid(const std::invalid_argument& e, const std::string& prefix) const {
  const std::string what = e.what();
  const std::size_t colon = what.find(": ");
  if (colon == std::string::npos) throw ConfigError(file_, "", what);
  const std::string key = prefix + what.substr(0, colon);
  YAML::Mark mark = mark_of(key);
  if (mark.is_null()) mark = mark_of(key.substr(0, key.find('[')));
  throw ConfigError(file_, where_of(key, mark), what.substr(colon + 2));
}

void MapApplier::remember(const std::string& key, const YAML::Mark& mark) {
  const auto [it, inserted] = marks_.emplace(key, mark);
  if (!inserted)
    throw ConfigError(file_, where_of(key, mark), "duplicate key (first on " + line_of(it->second) + ")");
}

bool MapApplier::is_section(const std::string& path) const {
  const std::string prefix = path + ".";
  return std::any_of(keys_.begin(), keys_.end(),
                     [&](const std::string& k) { return k.rfind(prefix, 0) == 0; });
}

std::string MapApplier::expected_keys(const std::string& section) const {
  std::vector<std::string> names;
  for (const std::string& k : passthrough_) {
    if (parent_of(k) == section) names.push_back(last_part(k));
  }
  std::vector<std::string> sections;
  const std::string prefix = section.empty() ? "" : section + ".";
  for (const std::string& k : keys_) {
    if (parent_of(k) == section) {
      names.push_back(last_part(k));
    } else if (k.rfind(prefix, 0) == 0) {
      const std::string child = k.substr(prefix.size(), k.find('.', prefix.size()) - prefix.size());
      if (std::find(sections.begin(), sections.end(), child) == sections.end()) sections.push_back(child);
    }
  }
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  for (const std::string& s : sections) list += (list.empty() ? "" : ", ") + s;
  return list;
}

// ---- writing --------------------------------------------------------------------------------

std::string value_text(float v) {
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), res.ptr);
}

std::string value_text(double v) { return format_round_trip(v); }
std::string value_text(int v) { return std::to_string(v); }
std::string value_text(std::uint64_t v) { return std::to_string(v); }
std::string value_text(bool v) { return v ? "true" : "false"; }

std::string value_text(const std::string& v) {
  std::string out = "\"";
  for (char ch : v) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      std::array<char, 8> buf{};
      std::snprintf(buf.data(), buf.size(), "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(ch)));
      out += buf.data();
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string value_text(const std::vector<float>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + value_text(v[i]);
  return out + "]";
}

std::string keys_to_yaml(const std::vector<KeyText>& keys) {
  std::string out;
  std::vector<std::string> open;  // the sections of the previous key, outermost first
  for (const KeyText& k : keys) {
    std::vector<std::string> parts;
    for (std::size_t begin = 0; !k.section.empty() && begin <= k.section.size();) {
      const std::size_t dot = std::min(k.section.find('.', begin), k.section.size());
      parts.push_back(k.section.substr(begin, dot - begin));
      begin = dot + 1;
    }
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common]) ++common;
    for (std::size_t level = common; level < parts.size(); ++level)
      out += std::string(2 * level, ' ') + parts[level] + ":\n";
    out += std::string(2 * parts.size(), ' ') + k.name + ": " + k.text + "\n";
    open = std::move(parts);
  }
  return out;
}

void write_config_file(const std::filesystem::path& file, const std::string& text) {
  write_file_atomically(file, text);
}

}  // namespace arbor::io::detail
