#include "arbor/io/scene_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <stdexcept>

#include "arbor/io/detail/scene_fields.hpp"
#include "arbor/io/error.hpp"

namespace arbor::io {
namespace {

/// Reads one value: the scalar types by the shared parser, the scene kind by name.
struct ReadValue {
  template <class T>
  void operator()(const detail::ValueParser& parser, T* target, const YAML::Node& node) const {
    parser(target, node);
  }
  void operator()(const detail::ValueParser& parser, sim::SceneKind* target, const YAML::Node& node) const {
    *target = sim::scene_kind_from_string(parser.choice(node, {"vineyard", "orchard"}));
  }
};

/// The preset named by the file's `kind`.
sim::SceneConfig preset_of(const std::filesystem::path& file, const YAML::Node& root) {
  const YAML::Node kind = root["kind"];
  if (!kind) throw ConfigError(file, "key kind", "missing; expected kind: vineyard or kind: orchard");
  sim::SceneConfig config;
  ReadValue{}(detail::ValueParser(file, "kind", kind.Mark()), &config.kind, kind);
  return sim::scene_preset(sim::to_string(config.kind));
}

}  // namespace

sim::SceneConfig read_scene_config(const std::filesystem::path& file) {
  const YAML::Node root = detail::load_yaml_file(file, "scene");
  detail::require_top_map(file, root, "empty scene file; expected at least 'kind: vineyard|orchard'");
  sim::SceneConfig config = preset_of(file, root);
  std::vector<detail::SceneField> fields = detail::bind_scene_fields(config);
  detail::MapApplier applier = detail::make_applier(file, fields, {}, ReadValue{}, "[0.8, 1.3]");
  applier.apply(root, "");
  try {
    config.validate();
  } catch (const std::invalid_argument& e) {
    applier.rethrow_invalid(e);  // validate() says "<key>: <why>"
  }
  return config;
}

sim::SceneConfig load_scene(const std::string& name_or_path) {
  for (const std::string& preset : sim::scene_preset_names()) {
    if (name_or_path == preset) return sim::scene_preset(preset);
  }
  std::error_code ec;
  if (!std::filesystem::exists(name_or_path, ec)) {
    throw FileError(name_or_path, "", "no such scene file, and not a scene preset (vineyard, orchard)");
  }
  return read_scene_config(name_or_path);
}

}  // namespace arbor::io
