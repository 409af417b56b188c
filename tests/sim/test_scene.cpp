// Procedural scenes: layout, trellis, canopy, ground cover, border objects, determinism.
#include <gtest/gtest.h>

#include <limits>

#include <algorithm>
#include <cmath>
#include <string>

#include "arbor/sim/rng.hpp"
#include "arbor/sim/scene.hpp"

namespace arbor::sim {
namespace {

/// A few short rows: fast, but every generator path runs.
SceneConfig small_vineyard(std::uint64_t seed = 1) {
  SceneConfig c = scene_preset("vineyard");
  c.seed = seed;
  c.vineyard.plot_width_m = 12.0f;
  c.vineyard.plot_length_m = 40.0f;
  return c;
}

SceneConfig small_orchard(std::uint64_t seed = 1) {
  SceneConfig c = scene_preset("orchard");
  c.seed = seed;
  c.orchard.plot_width_m = 20.0f;
  c.orchard.plot_length_m = 40.0f;
  return c;
}

bool same(const VerticalCylinder& a, const VerticalCylinder& b) {
  return a.base == b.base && a.radius_m == b.radius_m && a.height_m == b.height_m && a.material == b.material;
}
bool same(const Capsule& a, const Capsule& b) {
  return a.a == b.a && a.b == b.b && a.radius_m == b.radius_m && a.material == b.material;
}
bool same(const Sphere& a, const Sphere& b) {
  return a.centre == b.centre && a.radius_m == b.radius_m && a.material == b.material;
}
bool same(const Box& a, const Box& b) {
  return a.centre == b.centre && a.half_extent_m == b.half_extent_m && a.yaw_rad == b.yaw_rad &&
         a.material == b.material;
}

/// True when `prefix` equals the first prefix.size() elements of `all`.
template <class T>
bool starts_with(const std::vector<T>& all, const std::vector<T>& prefix) {
  if (prefix.size() > all.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    if (!same(all[i], prefix[i])) return false;
  }
  return true;
}

template <class T>
bool same_list(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && starts_with(a, b);
}

bool same_solids(const Solids& a, const Solids& b) {
  return same_list(a.cylinders, b.cylinders) && same_list(a.capsules, b.capsules) &&
         same_list(a.spheres, b.spheres) && same_list(a.boxes, b.boxes);
}

std::size_t count_material(const std::vector<Sphere>& spheres, Material m) {
  return static_cast<std::size_t>(
      std::count_if(spheres.begin(), spheres.end(), [m](const Sphere& s) { return s.material == m; }));
}

TEST(SceneConfig, PresetsAreValidAndDistinct) {
  EXPECT_NO_THROW(scene_preset("vineyard").validate());
  EXPECT_NO_THROW(scene_preset("orchard").validate());
  EXPECT_EQ(scene_preset("vineyard").kind, SceneKind::Vineyard);
  EXPECT_EQ(scene_preset("orchard").kind, SceneKind::Orchard);
  EXPECT_EQ(scene_preset("orchard").name, "orchard");
  EXPECT_THROW(scene_preset("forest"), std::invalid_argument);
  EXPECT_THROW(scene_kind_from_string("forest"), std::invalid_argument);
  EXPECT_EQ(scene_kind_from_string(to_string(SceneKind::Orchard)), SceneKind::Orchard);
}

std::string validation_message(const SceneConfig& c) {
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SceneConfig, ValidateNamesSectionAndField) {
  SceneConfig c = scene_preset("vineyard");
  c.vineyard.row_spacing_m = -3.0f;
  EXPECT_EQ(validation_message(c), "vineyard.row_spacing_m: must be > 0, got -3");

  c = scene_preset("vineyard");
  c.vineyard.post_spacing_max_m = 4.0f;
  EXPECT_EQ(validation_message(c), "vineyard.post_spacing_max_m: must be >= post_spacing_min_m (5), got 4");

  c = scene_preset("vineyard");
  c.vineyard.wire_heights_m = {0.8f, 2.5f};
  EXPECT_EQ(validation_message(c).rfind("vineyard.wire_heights_m[1]: ", 0), 0u) << validation_message(c);
  c.vineyard.wire_heights_m.clear();
  EXPECT_EQ(validation_message(c).rfind("vineyard.wire_heights_m: ", 0), 0u);

  c = scene_preset("vineyard");
  c.vineyard.canopy_gap_probability = 1.5f;
  EXPECT_EQ(validation_message(c), "vineyard.canopy_gap_probability: must be in [0, 1], got 1.5");

  c = scene_preset("vineyard");
  c.vineyard.canopy_top_m = 0.5f;
  EXPECT_EQ(validation_message(c).rfind("vineyard.canopy_top_m: ", 0), 0u);

  c = scene_preset("vineyard");
  c.vineyard.leaf_density_per_m3 = 4000.0f;  // in range, but ~14 M leaves
  EXPECT_EQ(validation_message(c).rfind("vineyard.leaf_density_per_m3: would make about", 0), 0u);

  c = scene_preset("orchard");
  c.orchard.tree_spacing_min_m = std::nanf("");
  EXPECT_EQ(validation_message(c), "orchard.tree_spacing_min_m: must be > 0, got nan");

  c = scene_preset("vineyard");
  c.grid_cell_m = 0.0f;
  EXPECT_EQ(validation_message(c), "grid_cell_m: must be in [0.05, 10], got 0");

  c = scene_preset("vineyard");
  c.terrain.amplitude_m = -1.0f;
  EXPECT_EQ(validation_message(c).rfind("terrain.amplitude_m: ", 0), 0u) << validation_message(c);
  EXPECT_THROW(generate_scene_parts(c), std::invalid_argument);
}

TEST(Vineyard, PaperPlotRowsThreeMetresApart) {
  const SceneParts parts = generate_vineyard(scene_preset("vineyard"));
  const SceneLayout& layout = parts.layout;
  EXPECT_EQ(layout.kind, SceneKind::Vineyard);
  EXPECT_FLOAT_EQ(layout.plot.sizes().x(), 132.0f);
  EXPECT_FLOAT_EQ(layout.plot.sizes().y(), 144.0f);
  ASSERT_EQ(layout.row_x_m.size(), 44u);
  for (std::size_t i = 1; i < layout.row_x_m.size(); ++i)
    EXPECT_NEAR(layout.row_x_m[i] - layout.row_x_m[i - 1], 3.0f, 1e-4f);
  EXPECT_NEAR(layout.row_x_m.front() - layout.plot.min().x(), 1.5f, 1e-4f);
  EXPECT_NEAR(layout.plot.max().x() - layout.row_x_m.back(), 1.5f, 1e-4f);
  EXPECT_FLOAT_EQ(layout.row_y1_m - layout.row_y0_m, 144.0f);
  const std::vector<float> alleys = layout.alley_x_m();
  ASSERT_EQ(alleys.size(), 43u);
  EXPECT_NEAR(alleys[0], 3.0f, 1e-4f);
  EXPECT_FLOAT_EQ(layout.headland_m, 8.0f);
  ASSERT_EQ(parts.terrain.ridges().size(), 44u);
  EXPECT_FLOAT_EQ(parts.terrain.ridges()[7].x_m, layout.row_x_m[7]);
  // The terrain covers the plot, the headlands and the border objects.
  for (const Landmark& l : layout.landmarks)
    EXPECT_TRUE(parts.terrain.extent().contains(l.footprint)) << l.name;

  // Leaf budget (config/scenes/vineyard.yaml explains it): ~1 M leaves, well under 1.5 M.
  const std::size_t leaves = count_material(parts.solids.spheres, Material::Leaf);
  EXPECT_GT(leaves, 800000u);
  EXPECT_LT(leaves, 1300000u);
  const std::size_t grass = count_material(parts.solids.spheres, Material::Grass);
  EXPECT_GT(grass, 50000u);
  EXPECT_LT(grass, 200000u);
}

TEST(Vineyard, SameSeedSameSolidsOtherSeedOther) {
  const SceneParts a = generate_vineyard(small_vineyard(5));
  const SceneParts b = generate_vineyard(small_vineyard(5));
  const SceneParts c = generate_vineyard(small_vineyard(6));
  EXPECT_TRUE(same_solids(a.solids, b.solids));
  EXPECT_FALSE(same_solids(a.solids, c.solids));
  ASSERT_FALSE(a.solids.cylinders.empty());
  ASSERT_GT(a.solids.spheres.size(), 1000u);
  // A different seed moves the posts and leaves, not just one element.
  EXPECT_NE(a.solids.cylinders[1].base.y(), c.solids.cylinders[1].base.y());
  EXPECT_NE(a.solids.spheres[100].centre.x(), c.solids.spheres[100].centre.x());
}

TEST(Vineyard, PostsAndTrunksStandOnTheTerrain) {
  for (const SceneConfig& config : {small_vineyard(), small_orchard()}) {
    const SceneParts parts = generate_scene_parts(config);
    const Terrain& t = parts.terrain;
    ASSERT_FALSE(parts.solids.cylinders.empty());
    for (const VerticalCylinder& c : parts.solids.cylinders) {
      const float ground = t.height(c.base.x(), c.base.y());
      if (c.radius_m < 0.5f) {
        EXPECT_NEAR(c.base.z(), ground, 0.01f) << c.base.transpose();
      } else {  // the tank stands on the lowest ground under it
        EXPECT_LE(c.base.z(), ground + 0.01f);
        EXPECT_GT(c.base.z(), ground - 0.3f);
      }
    }
    // Boxes: the shed walls and the lowest vehicle part (its wheels) touch the lowest ground under them.
    float vehicle_clearance = 1e9f;
    for (const Box& b : parts.solids.boxes) {
      const float above = b.centre.z() - b.half_extent_m.z() - t.height(b.centre.x(), b.centre.y());
      if (b.material == Material::Vehicle) vehicle_clearance = std::min(vehicle_clearance, above);
      if (b.material != Material::Concrete) continue;
      EXPECT_LE(above, 0.01f);
      EXPECT_GT(above, -0.3f);
    }
    EXPECT_LE(vehicle_clearance, 0.01f);
    EXPECT_GT(vehicle_clearance, -0.3f);
  }
}

TEST(Vineyard, TrellisPostsEveryFiveToSixMetresWithWires) {
  const SceneConfig config = small_vineyard(3);
  const SceneParts parts = generate_vineyard(config);
  const VineyardConfig& v = config.vineyard;
  std::size_t rows_checked = 0;
  for (float x : parts.layout.row_x_m) {
    std::vector<const VerticalCylinder*> posts;
    for (const VerticalCylinder& c : parts.solids.cylinders) {
      if (c.base.x() == x && c.radius_m == v.post_radius_m && c.height_m == v.post_height_m)
        posts.push_back(&c);
    }
    ASSERT_GE(posts.size(), 2u);
    EXPECT_FLOAT_EQ(posts.front()->base.y(), parts.layout.row_y0_m);
    EXPECT_FLOAT_EQ(posts.back()->base.y(), parts.layout.row_y1_m);
    for (std::size_t i = 1; i < posts.size(); ++i) {
      const float gap = posts[i]->base.y() - posts[i - 1]->base.y();
      EXPECT_GE(gap, v.post_spacing_min_m - 1e-3f);
      EXPECT_LE(gap, v.post_spacing_max_m + 1e-3f);
    }
    std::size_t wires = 0;
    for (const Capsule& w : parts.solids.capsules) {
      if (w.material != Material::Wire || w.a.x() != x) continue;
      ++wires;
      EXPECT_GE(w.b.y() - w.a.y(), v.post_spacing_min_m - 1e-3f);
      EXPECT_LE(w.b.y() - w.a.y(), v.post_spacing_max_m + 1e-3f);
      const float above_post = w.a.z() - parts.terrain.height(x, w.a.y());
      float nearest = 1e9f;
      for (float h : v.wire_heights_m) nearest = std::min(nearest, std::abs(above_post - h));
      EXPECT_LT(nearest, 1e-4f);
    }
    EXPECT_EQ(wires, (posts.size() - 1) * v.wire_heights_m.size());
    // One trunk per vine (33 vines of 1.2 m in a 40 m row), a few missing.
    const auto trunks = std::count_if(
        parts.solids.cylinders.begin(), parts.solids.cylinders.end(), [&](const VerticalCylinder& c) {
          return std::abs(c.base.x() - x) < 0.05f && c.radius_m < v.post_radius_m;
        });
    EXPECT_GE(trunks, 28);
    EXPECT_LE(trunks, 33);
    ++rows_checked;
  }
  EXPECT_EQ(rows_checked, 4u);
}

TEST(Vineyard, CanopyIsLeavesInTheBandWithVariationAndGaps) {
  const SceneConfig config = small_vineyard(9);
  const SceneParts parts = generate_vineyard(config);
  const VineyardConfig& v = config.vineyard;
  const float x = parts.layout.row_x_m[1];
  std::vector<int> per_metre(static_cast<std::size_t>(v.plot_length_m), 0);
  for (const Sphere& s : parts.solids.spheres) {
    if (s.material != Material::Leaf || std::abs(s.centre.x() - x) > 1.0f) continue;
    const float above = s.centre.z() - parts.terrain.height(x, s.centre.y());
    EXPECT_GE(above, v.canopy_bottom_m - 0.06f);
    EXPECT_LE(above, v.canopy_top_m + 0.11f);
    EXPECT_LE(std::abs(s.centre.x() - x), 1.25f * v.canopy_half_width_m + 0.05f);
    EXPECT_GE(s.radius_m, 0.7f * v.leaf_radius_m - 1e-6f);
    EXPECT_LE(s.radius_m, 1.3f * v.leaf_radius_m + 1e-6f);
    ++per_metre[std::min(per_metre.size() - 1, static_cast<std::size_t>(s.centre.y()))];
  }
  const auto [lo, hi] = std::minmax_element(per_metre.begin(), per_metre.end());
  EXPECT_GT(*hi, 100);      // a full metre of canopy has ~180 leaves
  EXPECT_LT(*lo, *hi / 2);  // per-plant density varies, and stretches are bare or missing
}

/// A beam through the canopy, brute force over the leaves: each leaf met returns the beam with
/// probability 0.55 (LidarModel::leaf_return_probability), as the ray caster's pass filter does.
TEST(Vineyard, CanopyIsSemiOpaque) {
  SceneConfig config = small_vineyard(11);
  config.vineyard.canopy_gap_probability = 0.0f;
  config.vineyard.missing_plant_probability = 0.0f;
  const SceneParts parts = generate_vineyard(config);
  const float row_x = parts.layout.row_x_m[1];
  std::vector<Sphere> leaves;
  for (const Sphere& s : parts.solids.spheres) {
    if (s.material == Material::Leaf && std::abs(s.centre.x() - row_x) < 1.0f) leaves.push_back(s);
  }
  CounterRng rng(42);
  int met = 0, returned = 0, shallow = 0;
  for (int ray = 0; ray < 3000; ++ray) {
    const float y = rng.uniform(5.0f, 35.0f);
    const float z = parts.terrain.height(row_x, y) + rng.uniform(1.1f, 1.7f);
    // Ray along +x from the alley at (row_x - 1.5, y, z): hits are where |(y, z) - leaf| < r.
    std::vector<std::pair<float, std::size_t>> hits;
    for (std::size_t i = 0; i < leaves.size(); ++i) {
      const Sphere& s = leaves[i];
      const float dy = y - s.centre.y(), dz = z - s.centre.z();
      const float h2 = s.radius_m * s.radius_m - dy * dy - dz * dz;
      if (h2 > 0.0f) hits.emplace_back(s.centre.x() - std::sqrt(h2), i);
    }
    if (hits.empty()) continue;
    std::sort(hits.begin(), hits.end());
    ++met;
    for (const auto& [entry_x, id] : hits) {
      if (to_unit(hash_key(7, static_cast<std::uint64_t>(ray), id)) < 0.55) {
        ++returned;
        if (entry_x - hits.front().first <= 0.5f) ++shallow;
        break;
      }
    }
  }
  ASSERT_GT(met, 2000);  // inside the band nearly every beam meets leaves
  const double pass_through = 1.0 - static_cast<double>(returned) / met;
  EXPECT_GT(static_cast<double>(shallow) / returned, 0.7) << "returns within 0.5 m of the first leaf";
  EXPECT_GT(pass_through, 0.03) << "some beams pass through the canopy";
  EXPECT_LT(pass_through, 0.3);
}

TEST(Vineyard, GrassSitsLowAndInsidePlotAndHeadlands) {
  const SceneParts parts = generate_vineyard(small_vineyard(4));
  const Eigen::AlignedBox2f area = parts.layout.plot_with_headland();
  std::size_t in_headland = 0, in_alley = 0;
  for (const Sphere& s : parts.solids.spheres) {
    if (s.material != Material::Grass) continue;
    const float ground = parts.terrain.height(s.centre.x(), s.centre.y());
    EXPECT_LE(s.centre.z() + s.radius_m, ground + 0.35f);
    EXPECT_GE(s.centre.z(), ground - s.radius_m);
    EXPECT_TRUE(area.exteriorDistance(Eigen::Vector2f(s.centre.head<2>())) < 0.2f);
    if (s.centre.y() < parts.layout.row_y0_m || s.centre.y() > parts.layout.row_y1_m) ++in_headland;
    if (std::abs(s.centre.x() - parts.layout.alley_x_m()[0]) < 0.5f) ++in_alley;
  }
  EXPECT_GT(in_headland, 100u);
  EXPECT_GT(in_alley, 20u);
}

/// Border objects are generated last from their own streams: switching them off removes exactly
/// the tail of each list, and that tail lies outside plot + headland.
void expect_border_outside(const SceneConfig& with_border) {
  SceneConfig without = with_border;
  without.border = BorderConfig{false, false, false, false};
  const SceneParts on = generate_scene_parts(with_border);
  const SceneParts off = generate_scene_parts(without);
  const Eigen::AlignedBox2f keep = on.layout.plot_with_headland();
  const auto check_tail = [&](const auto& all, const auto& inner, auto footprint) {
    ASSERT_GT(all.size(), inner.size());
    ASSERT_TRUE(starts_with(all, inner));
    for (std::size_t i = inner.size(); i < all.size(); ++i) {
      const Eigen::AlignedBox2f f = footprint(all[i]);
      EXPECT_TRUE(f.intersection(keep).isEmpty()) << f.min().transpose() << " " << f.max().transpose();
    }
  };
  const auto disc = [](const Eigen::Vector3f& c, float r) {
    return Eigen::AlignedBox2f(c.head<2>() - Eigen::Vector2f::Constant(r),
                               c.head<2>() + Eigen::Vector2f::Constant(r));
  };
  check_tail(on.solids.cylinders, off.solids.cylinders,
             [&](const VerticalCylinder& c) { return disc(c.base, c.radius_m); });
  EXPECT_TRUE(same_list(on.solids.capsules, off.solids.capsules));
  check_tail(on.solids.spheres, off.solids.spheres,
             [&](const Sphere& s) { return disc(s.centre, s.radius_m); });
  check_tail(on.solids.boxes, off.solids.boxes,
             [&](const Box& b) { return disc(b.centre, b.half_extent_m.head<2>().norm()); });
  ASSERT_EQ(on.layout.landmarks.size(), 4u);
  for (const Landmark& l : on.layout.landmarks)
    EXPECT_TRUE(l.footprint.intersection(keep).isEmpty()) << l.name;
  EXPECT_TRUE(off.layout.landmarks.empty());
}

TEST(Vineyard, BorderObjectsOutsidePlotAndHeadland) { expect_border_outside(small_vineyard(2)); }
TEST(Orchard, BorderObjectsOutsidePlotAndHeadland) { expect_border_outside(small_orchard(2)); }

TEST(Orchard, TreesFourToFiveMetresApartInRows) {
  const SceneConfig config = small_orchard(8);
  const SceneParts parts = generate_orchard(config);
  ASSERT_EQ(parts.layout.row_x_m.size(), 4u);
  EXPECT_NEAR(parts.layout.row_x_m[1] - parts.layout.row_x_m[0], config.orchard.row_spacing_m, 1e-4f);
  std::vector<float> trunk_y;
  for (const VerticalCylinder& c : parts.solids.cylinders) {
    if (std::abs(c.base.x() - parts.layout.row_x_m[0]) < 0.2f) trunk_y.push_back(c.base.y());
  }
  ASSERT_GE(trunk_y.size(), 6u);
  for (std::size_t i = 1; i < trunk_y.size(); ++i) {
    const float gap = trunk_y[i] - trunk_y[i - 1];
    if (gap > 6.0f) continue;  // a missing tree
    EXPECT_GT(gap, 4.0f - 0.21f);
    EXPECT_LT(gap, 5.0f + 0.21f);
  }
  SceneConfig bare = config;
  bare.border = BorderConfig{false, false, false, false};
  const SceneParts trees_only = generate_orchard(bare);
  const std::size_t leaves = count_material(trees_only.solids.spheres, Material::Leaf);
  EXPECT_GT(leaves, trees_only.solids.cylinders.size() * 500);
  // Crowns stay inside the plot: the headlands are free for turning.
  for (const Sphere& s : trees_only.solids.spheres) {
    if (s.material == Material::Leaf) {
      EXPECT_LT(trees_only.layout.plot.exteriorDistance(Eigen::Vector2f(s.centre.head<2>())), 0.3f);
    }
  }
}

TEST(Orchard, DefaultLeafBudget) {
  const SceneParts parts = generate_orchard(scene_preset("orchard"));
  const std::size_t leaves = count_material(parts.solids.spheres, Material::Leaf);
  // config/scenes/orchard.yaml: ~0.6 M leaves.
  EXPECT_GT(leaves, 450000u);
  EXPECT_LT(leaves, 900000u);
}

TEST(Scene, BuildSceneWrapsTheGeneratedParts) {
  const SceneConfig config = small_vineyard(12);
  const SceneParts parts = generate_scene_parts(config);
  const Scene scene = build_scene(config);
  EXPECT_EQ(scene.world.solids().size(), parts.solids.size());
  EXPECT_EQ(scene.layout.row_x_m, parts.layout.row_x_m);
  EXPECT_FLOAT_EQ(scene.world.terrain().height(3.0f, 7.0f), parts.terrain.height(3.0f, 7.0f));
}

// A road cleared across the rows of an orchard: nothing reaches within its half width (a solid's
// footprint: trunk or leaf disc, a capsule anywhere along it); what stood beyond stays, unchanged.
TEST(Scene, ClearAlongLeavesARoadAndKeepsTheRest) {
  const SceneConfig config = small_orchard(4);
  const SceneParts parts = generate_scene_parts(config);
  const std::vector<Eigen::Vector2f> road{{-5.0f, 12.0f}, {25.0f, 12.0f}, {25.0f, 30.0f}};
  const float half = 2.0f;
  Solids cleared = parts.solids;
  clear_along(cleared, road, half);
  const auto distance = [&](const Eigen::Vector2f& p) {
    float d = std::numeric_limits<float>::max();
    for (std::size_t i = 0; i + 1 < road.size(); ++i) {
      const Eigen::Vector2f ab = road[i + 1] - road[i];
      const float u = std::clamp((p - road[i]).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f);
      d = std::min(d, (road[i] + u * ab - p).norm());
    }
    return d;
  };
  std::size_t kept = 0, far_before = 0;
  for (const Sphere& s : cleared.spheres) EXPECT_GT(distance(s.centre.head<2>()) + 1e-4f, half + s.radius_m);
  for (const VerticalCylinder& c : cleared.cylinders)
    EXPECT_GT(distance(c.base.head<2>()), half + c.radius_m);
  for (const Capsule& c : cleared.capsules)
    for (float u = 0.0f; u <= 1.0f; u += 0.05f) EXPECT_GT(distance((c.a + u * (c.b - c.a)).head<2>()), half);
  // Solids more than a metre beyond the road (and its 0.5 m cells) are all still there.
  for (const Sphere& s : parts.solids.spheres)
    far_before += distance(s.centre.head<2>()) > half + s.radius_m + 1.0f;
  for (const Sphere& s : cleared.spheres) kept += distance(s.centre.head<2>()) > half + s.radius_m + 1.0f;
  EXPECT_EQ(kept, far_before);
  EXPECT_LT(cleared.spheres.size(), parts.solids.spheres.size());
  EXPECT_LT(cleared.cylinders.size(), parts.solids.cylinders.size());
  // build_scene clears the config's path.
  SceneConfig with_road = config;
  with_road.clear_path = road;
  with_road.clear_half_width_m = half;
  EXPECT_EQ(build_scene(with_road).world.solids().size(), cleared.size());
}

}  // namespace
}  // namespace arbor::sim
