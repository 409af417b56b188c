#pragma once
// The table that maps scene-file keys onto sim::SceneConfig fields, shared by the reader
// (scene_yaml.cpp) and the writer (scene_fields.cpp).
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "arbor/io/detail/yaml_fields.hpp"
#include "arbor/sim/scene.hpp"

namespace arbor::io::detail {

using SceneValue =
    std::variant<float*, int*, bool*, std::uint64_t*, std::string*, std::vector<float>*, sim::SceneKind*>;

/// One key of a scene file bound to the field it sets; sections are one level deep ("vineyard").
using SceneField = BoundField<SceneValue>;

/// Every field of `config`, in file order (top level first, then each section). A field missing
/// here cannot be set from a file, so keep the table complete when SceneConfig grows.
std::vector<SceneField> bind_scene_fields(sim::SceneConfig& config);

}  // namespace arbor::io::detail
