// SceneConfig::validate and the built-in presets (which config/scenes/*.yaml repeat).
#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "arbor/sim/scene.hpp"
#include "arbor/sim/scene_detail.hpp"

namespace arbor::sim {
namespace {

/// Upper bounds on generated elements: far above the presets (about 1 M leaves, 0.1 M tufts) but
/// low enough that a typo in a density cannot exhaust memory.
constexpr double kMaxLeaves = 20e6;
constexpr double kMaxTufts = 5e6;

std::string number(float v) {
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), res.ptr);
}

/// Range checks that throw std::invalid_argument("<section>.<field>: <why>").
class Check {
 public:
  explicit Check(const std::string& section) : prefix_(section.empty() ? "" : section + ".") {}

  [[noreturn]] void fail(const std::string& field, const std::string& why) const {
    throw std::invalid_argument(prefix_ + field + ": " + why);
  }
  /// 0 < v <= max.
  void positive(const char* field, float v, float max) const {
    if (!(v > 0.0f)) fail(field, "must be > 0, got " + number(v));
    if (!(v <= max)) fail(field, "must be <= " + number(max) + ", got " + number(v));
  }
  /// lo <= v <= hi.
  void range(const char* field, float v, float lo, float hi) const {
    if (!(v >= lo && v <= hi))
      fail(field, "must be in [" + number(lo) + ", " + number(hi) + "], got " + number(v));
  }
  void probability(const char* field, float v) const { range(field, v, 0.0f, 1.0f); }
  /// v >= other (named), e.g. a maximum against its minimum.
  void at_least(const char* field, float v, const char* other, float other_value) const {
    if (!(v >= other_value))
      fail(field, std::string("must be >= ") + other + " (" + number(other_value) + "), got " + number(v));
  }
  void greater(const char* field, float v, const std::string& other, float other_value) const {
    if (!(v > other_value))
      fail(field, "must be > " + other + " (" + number(other_value) + "), got " + number(v));
  }
  void count_limit(const char* field, double estimate, double limit, const char* what) const {
    if (estimate > limit) {
      fail(field, "would make about " + std::to_string(static_cast<long long>(estimate)) + " " + what +
                      " (more than " + std::to_string(static_cast<long long>(limit)) + ")");
    }
  }

 private:
  std::string prefix_;
};

void validate_vineyard_trellis(const VineyardConfig& v, const Check& c) {
  c.positive("plot_width_m", v.plot_width_m, 2000.0f);
  c.positive("plot_length_m", v.plot_length_m, 2000.0f);
  c.positive("row_spacing_m", v.row_spacing_m, v.plot_width_m);
  c.positive("post_spacing_min_m", v.post_spacing_min_m, 100.0f);
  c.at_least("post_spacing_max_m", v.post_spacing_max_m, "post_spacing_min_m", v.post_spacing_min_m);
  c.positive("post_spacing_max_m", v.post_spacing_max_m, 100.0f);
  c.positive("post_height_m", v.post_height_m, 5.0f);
  c.positive("post_radius_m", v.post_radius_m, 0.5f);
  if (v.wire_heights_m.empty() || v.wire_heights_m.size() > 4)
    c.fail("wire_heights_m", "must list 1 to 4 heights, got " + std::to_string(v.wire_heights_m.size()));
  for (std::size_t i = 0; i < v.wire_heights_m.size(); ++i) {
    const std::string field = "wire_heights_m[" + std::to_string(i) + "]";
    const float h = v.wire_heights_m[i];
    if (!(h > 0.0f && h <= v.post_height_m))
      c.fail(field, "must be in (0, post_height_m = " + number(v.post_height_m) + "], got " + number(h));
  }
  c.positive("wire_radius_m", v.wire_radius_m, 0.1f);
  c.range("vine_spacing_m", v.vine_spacing_m, 0.2f, 20.0f);
  c.positive("trunk_radius_m", v.trunk_radius_m, 0.5f);
  c.positive("trunk_height_m", v.trunk_height_m, 5.0f);
  c.range("headland_m", v.headland_m, 2.0f, 200.0f);  // routes turn there
}

void validate_vineyard_cover(const VineyardConfig& v, const Check& c) {
  c.range("canopy_bottom_m", v.canopy_bottom_m, 0.0f, 5.0f);
  c.greater("canopy_top_m", v.canopy_top_m, "canopy_bottom_m", v.canopy_bottom_m);
  c.range("canopy_top_m", v.canopy_top_m, 0.0f, 6.0f);
  c.positive("canopy_half_width_m", v.canopy_half_width_m, 3.0f);
  c.greater("row_spacing_m", v.row_spacing_m, "2 * canopy_half_width_m", 2.0f * v.canopy_half_width_m);
  c.positive("leaf_radius_m", v.leaf_radius_m, 0.5f);
  c.range("leaf_density_per_m3", v.leaf_density_per_m3, 0.0f, 5000.0f);
  c.probability("missing_plant_probability", v.missing_plant_probability);
  c.probability("canopy_gap_probability", v.canopy_gap_probability);
  c.range("grass_density_per_m2", v.grass_density_per_m2, 0.0f, 50.0f);
  c.range("weed_density_per_m2", v.weed_density_per_m2, 0.0f, 50.0f);
  c.positive("grass_tuft_radius_m", v.grass_tuft_radius_m, 0.5f);
  const double rows = std::floor(v.plot_width_m / v.row_spacing_m + 1e-4);
  const double canopy_m3 = rows * v.plot_length_m * 2.0 * v.canopy_half_width_m *
                           (static_cast<double>(v.canopy_top_m) - v.canopy_bottom_m) *
                           detail::kSuperellipseFill;
  c.count_limit("leaf_density_per_m3", canopy_m3 * v.leaf_density_per_m3 * 1.4, kMaxLeaves, "leaf spheres");
  const double area = (static_cast<double>(v.plot_width_m) + 2.0 * v.headland_m) *
                      (static_cast<double>(v.plot_length_m) + 2.0 * v.headland_m);
  c.count_limit("grass_density_per_m2", area * v.grass_density_per_m2, kMaxTufts, "grass tufts");
  const double strips = rows * v.plot_length_m * 2.0 * v.canopy_half_width_m;
  c.count_limit("weed_density_per_m2", strips * v.weed_density_per_m2, kMaxTufts, "weed tufts");
}

void validate_orchard(const OrchardConfig& o, const Check& c) {
  c.positive("plot_width_m", o.plot_width_m, 2000.0f);
  c.positive("plot_length_m", o.plot_length_m, 2000.0f);
  c.positive("row_spacing_m", o.row_spacing_m, o.plot_width_m);
  c.positive("tree_spacing_min_m", o.tree_spacing_min_m, 100.0f);
  c.at_least("tree_spacing_max_m", o.tree_spacing_max_m, "tree_spacing_min_m", o.tree_spacing_min_m);
  c.positive("tree_spacing_max_m", o.tree_spacing_max_m, 100.0f);
  c.positive("trunk_radius_m", o.trunk_radius_m, 1.0f);
  c.positive("trunk_height_m", o.trunk_height_m, 5.0f);
  c.positive("canopy_radius_min_m", o.canopy_radius_min_m, 10.0f);
  c.at_least("canopy_radius_max_m", o.canopy_radius_max_m, "canopy_radius_min_m", o.canopy_radius_min_m);
  c.positive("canopy_radius_max_m", o.canopy_radius_max_m, 10.0f);
  c.greater("row_spacing_m", o.row_spacing_m, "canopy_radius_max_m", o.canopy_radius_max_m);
  c.positive("leaf_radius_m", o.leaf_radius_m, 0.5f);
  c.range("leaf_density_per_m3", o.leaf_density_per_m3, 0.0f, 5000.0f);
  c.probability("missing_tree_probability", o.missing_tree_probability);
  c.range("grass_density_per_m2", o.grass_density_per_m2, 0.0f, 50.0f);
  c.positive("grass_tuft_radius_m", o.grass_tuft_radius_m, 0.5f);
  c.range("headland_m", o.headland_m, 2.0f, 200.0f);
  const double rows = std::floor(o.plot_width_m / o.row_spacing_m + 1e-4);
  const double trees = rows * (o.plot_length_m / o.tree_spacing_min_m + 1.0);
  const double crown_m3 = 4.18879 * std::pow(static_cast<double>(o.canopy_radius_max_m), 3.0);
  c.count_limit("leaf_density_per_m3", trees * crown_m3 * o.leaf_density_per_m3, kMaxLeaves, "leaf spheres");
  const double area = (static_cast<double>(o.plot_width_m) + 2.0 * o.headland_m) *
                      (static_cast<double>(o.plot_length_m) + 2.0 * o.headland_m);
  c.count_limit("grass_density_per_m2", area * o.grass_density_per_m2, kMaxTufts, "grass tufts");
}

void validate_terrain(const TerrainConfig& terrain) {
  try {
    terrain.validate();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind("terrain.", 0) == 0) throw;
    throw std::invalid_argument("terrain." + what);
  }
}

}  // namespace

void SceneConfig::validate() const {
  const Check top("");
  if (name.empty()) top.fail("name", "must not be empty");
  for (char ch : name) {
    if (static_cast<unsigned char>(ch) < 0x20) top.fail("name", "must not contain control characters");
  }
  if (kind != SceneKind::Vineyard && kind != SceneKind::Orchard)
    top.fail("kind", "must be vineyard or orchard");
  top.range("grid_cell_m", grid_cell_m, 0.05f, 10.0f);
  top.range("clear_half_width_m", clear_half_width_m, 0.0f, 50.0f);
  for (const Eigen::Vector2f& p : clear_path)
    if (!p.allFinite()) top.fail("clear_path", "must be finite");
  const Check vineyard_check("vineyard");
  validate_vineyard_trellis(vineyard, vineyard_check);
  validate_vineyard_cover(vineyard, vineyard_check);
  validate_orchard(orchard, Check("orchard"));
  validate_terrain(terrain);
}

SceneConfig scene_preset(const std::string& name) {
  if (name == "vineyard") return SceneConfig{};
  if (name == "orchard") {
    SceneConfig c;
    c.name = "orchard";
    c.kind = SceneKind::Orchard;
    // Tree rows stand on low, broad berms.
    c.terrain.ridge_height_m = 0.1f;
    c.terrain.ridge_width_m = 1.6f;
    return c;
  }
  throw std::invalid_argument("unknown scene preset '" + name + "', expected one of: vineyard, orchard");
}

std::vector<std::string> scene_preset_names() { return {"vineyard", "orchard"}; }

}  // namespace arbor::sim
