#pragma once
// The machinery shared by the YAML config readers and writers of io/ (sensor, scene and front-end
// files): strict scalar parsing, "key <name> (line N)" positions, unknown and duplicate keys over
// nested maps, and value text that reads back to the same value.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "arbor/frontend/sensor_config.hpp"

namespace arbor::io::detail {

/// A key of a config file bound to the field it sets.
template <class Value>
struct BoundField {
  std::string section;  ///< dotted path of the map that holds the key ("mapping.lm"); empty at the top
  std::string name;
  Value value;
  std::string key() const { return section.empty() ? name : section + "." + name; }
};

/// "key <key> (line N)", or "key <key>" when the mark is null (the file does not set the key).
std::string where_of(const std::string& key, const YAML::Mark& mark);
/// A node as an error message shows it: "no value", "a list", "a map" or "'text'".
std::string describe(const YAML::Node& node);

/// The document in `file`. Throws FileError ("no such <kind> file", "cannot read the <kind> file")
/// and FormatError (not YAML, with the line when yaml-cpp knows it).
YAML::Node load_yaml_file(const std::filesystem::path& file, const std::string& kind);
/// Throws ConfigError unless the document is a map: `empty_message` for an empty document.
void require_top_map(const std::filesystem::path& file, const YAML::Node& root,
                     const std::string& empty_message);

/// Parses the value of one key strictly (the whole plain scalar, finite numbers) or throws a
/// ConfigError at the key.
class ValueParser {
 public:
  /// `list_example` is shown when a list of numbers is expected ("[0.8, 1.3]").
  ValueParser(std::filesystem::path file, std::string key, const YAML::Mark& mark,
              std::string list_example = "[1, 2, 3]");

  [[noreturn]] void fail(const std::string& message) const;

  void operator()(float* out, const YAML::Node& node) const;
  void operator()(double* out, const YAML::Node& node) const;
  void operator()(int* out, const YAML::Node& node) const;
  void operator()(std::uint64_t* out, const YAML::Node& node) const;
  void operator()(bool* out, const YAML::Node& node) const;
  void operator()(std::string* out, const YAML::Node& node) const;
  void operator()(std::vector<float>* out, const YAML::Node& node) const;
  /// The plain scalar, which must be one of `choices` ("expected a, b or c, got ...").
  std::string choice(const YAML::Node& node, const std::vector<std::string>& choices) const;

 private:
  const std::string& plain(const YAML::Node& node, const std::string& expected) const;
  template <class Real>
  Real real(const YAML::Node& node) const;
  template <class Int>
  Int integer(const YAML::Node& node, const char* expected) const;

  std::filesystem::path file_;
  std::string key_;
  YAML::Mark mark_;
  std::string list_example_;
};

/// Applies the keys of a document to a table of fields: nested maps for the sections of the keys,
/// every key at most once, unknown keys rejected with the list of the keys expected there.
class MapApplier {
 public:
  /// Reads the value of field `index` (an index into `keys`).
  using ReadValue =
      std::function<void(std::size_t index, const ValueParser& parser, const YAML::Node& value)>;

  /// `keys`: the full dotted key of every field. `passthrough`: full keys the caller reads itself
  /// (a preset to start from): accepted and remembered, listed first among the expected keys.
  MapApplier(std::filesystem::path file, std::vector<std::string> keys, std::vector<std::string> passthrough,
             ReadValue read, std::string list_example = "[1, 2, 3]");

  /// Applies the map found at `section` (empty: the document's top level).
  void apply(const YAML::Node& map, const std::string& section);
  /// The mark of a key in the file; null when the file does not set it.
  YAML::Mark mark_of(const std::string& key) const;
  bool has(const std::string& key) const { return marks_.count(key) > 0; }

  /// Turns the std::invalid_argument("<field>: <why>") of a validate() into a ConfigError at the
  /// key `prefix + field` (its line when the file sets it; "a[1]" falls back to a's line).
  [[noreturn]] void rethrow_invalid(const std::invalid_argument& e, const std::string& prefix = "") const;

 private:
  void remember(const std::string& key, const YAML::Mark& mark);
  bool is_section(const std::string& path) const;
  std::string expected_keys(const std::string& section) const;

  std::filesystem::path file_;
  std::vector<std::string> keys_;
  std::vector<std::string> passthrough_;
  ReadValue read_;
  std::string list_example_;
  std::map<std::string, YAML::Mark> marks_;
};

/// A table of BoundField<std::variant<T*...>> as a MapApplier; `read(parser, target, node)` is
/// called with the typed pointer of the field (overload it for enums, forward the rest to parser).
template <class Field, class Read>
MapApplier make_applier(const std::filesystem::path& file, std::vector<Field>& fields,
                        std::vector<std::string> passthrough, Read read,
                        std::string list_example = "[1, 2, 3]") {
  std::vector<std::string> keys;
  for (const Field& f : fields) keys.push_back(f.key());
  return MapApplier(
      file, std::move(keys), std::move(passthrough),
      [&fields, read](std::size_t i, const ValueParser& parser, const YAML::Node& node) {
        std::visit([&](auto* target) { read(parser, target, node); }, fields[i].value);
      },
      std::move(list_example));
}

/// Keys of the fields whose values differ between two bindings of one table (same order).
template <class Field>
std::vector<std::string> differing_keys(const std::vector<Field>& a, const std::vector<Field>& b) {
  std::vector<std::string> keys;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool equal = std::visit(
        [&](auto* pa) {
          using Ptr = decltype(pa);
          return *pa == *std::get<Ptr>(b[i].value);
        },
        a[i].value);
    if (!equal) keys.push_back(a[i].key());
  }
  return keys;
}

/// A value as YAML text that reads back to exactly the value: numbers in their shortest exact
/// form, text double-quoted (backslash escapes, \xXX for control characters), lists inline.
std::string value_text(float v);
std::string value_text(double v);
std::string value_text(int v);
std::string value_text(std::uint64_t v);
std::string value_text(bool v);
std::string value_text(const std::string& v);
std::string value_text(const std::vector<float>& v);

/// One key of a document to write: its dotted section, name and value text.
struct KeyText {
  std::string section;
  std::string name;
  std::string text;
};

/// Each field's value as text by `format` (a visitor of the field's variant), for keys_to_yaml.
template <class Field, class Format>
std::vector<KeyText> key_texts(const std::vector<Field>& fields, Format format) {
  std::vector<KeyText> keys;
  for (const Field& f : fields) keys.push_back({f.section, f.name, std::visit(format, f.value)});
  return keys;
}
/// The keys as YAML, each section a nested map indented by two spaces per level. The keys of a
/// section must be consecutive (a section is not opened twice).
std::string keys_to_yaml(const std::vector<KeyText>& keys);

/// Writes a config file through a temporary file and a rename (FileError on failure).
void write_config_file(const std::filesystem::path& file, const std::string& text);

/// A sensor given as a map (a sensor file's top level at section "", or an inline map in another
/// file at `section`), read as read_sensor_config reads a file; `default_name` names it when it has
/// neither `name` nor `preset`. Implemented in sensor_yaml.cpp.
frontend::SensorConfig read_sensor_map(const std::filesystem::path& file, const YAML::Node& map,
                                       const std::string& section, const std::string& default_name);

}  // namespace arbor::io::detail
