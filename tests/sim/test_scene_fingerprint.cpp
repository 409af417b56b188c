// Generated scenes pinned part for part: a fingerprint (FNV-1a over the bits of every solid, the
// layout and the landmarks, in generation order) and per-kind counts of the preset scenes and of a
// small scene with another seed. A refactor of the generators must leave these numbers as they are;
// a deliberate change to a generator updates them, and says so in its commit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "arbor/sim/scene.hpp"

namespace arbor::sim {
namespace {

class Fingerprint {
 public:
  template <class... Values>
  void add(const Values&... values) {
    (add_one(values), ...);
  }
  std::uint64_t value() const { return hash_; }

 private:
  void add_one(float v) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    add_bytes(bits, 4);
  }
  void add_one(std::uint64_t v) { add_bytes(v, 8); }
  void add_one(Material m) { add_bytes(static_cast<std::uint64_t>(m), 1); }
  void add_one(const Eigen::Vector3f& v) { add(v.x(), v.y(), v.z()); }
  void add_one(const Eigen::AlignedBox2f& b) { add(b.min().x(), b.min().y(), b.max().x(), b.max().y()); }
  void add_one(const std::string& s) {
    add_one(static_cast<std::uint64_t>(s.size()));
    for (char c : s) add_bytes(static_cast<unsigned char>(c), 1);
  }
  // Little-endian bytes of v, so the value does not depend on the host's byte order.
  void add_bytes(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) {
      hash_ ^= (v >> (8 * i)) & 0xFFu;
      hash_ *= 0x100000001B3ull;
    }
  }
  std::uint64_t hash_ = 0xCBF29CE484222325ull;
};

std::uint64_t fingerprint(const SceneParts& parts) {
  Fingerprint f;
  const Solids& s = parts.solids;
  for (const VerticalCylinder& c : s.cylinders) f.add(c.base, c.radius_m, c.height_m, c.material);
  for (const Capsule& c : s.capsules) f.add(c.a, c.b, c.radius_m, c.material);
  for (const Sphere& c : s.spheres) f.add(c.centre, c.radius_m, c.material);
  for (const Box& c : s.boxes) f.add(c.centre, c.half_extent_m, c.yaw_rad, c.material);
  const SceneLayout& l = parts.layout;
  f.add(l.plot, static_cast<std::uint64_t>(l.row_x_m.size()));
  for (float x : l.row_x_m) f.add(x);
  f.add(l.row_y0_m, l.row_y1_m, l.headland_m);
  for (const Landmark& m : l.landmarks) f.add(m.name, m.footprint);
  f.add(parts.terrain.extent());
  return f.value();
}

struct Expected {
  std::size_t cylinders, capsules, spheres, boxes, landmarks;
  std::uint64_t fingerprint;
};

void expect_scene(const SceneConfig& config, const Expected& want) {
  const SceneParts parts = generate_scene_parts(config);
  EXPECT_EQ(parts.solids.cylinders.size(), want.cylinders) << config.name;
  EXPECT_EQ(parts.solids.capsules.size(), want.capsules) << config.name;
  EXPECT_EQ(parts.solids.spheres.size(), want.spheres) << config.name;
  EXPECT_EQ(parts.solids.boxes.size(), want.boxes) << config.name;
  EXPECT_EQ(parts.layout.landmarks.size(), want.landmarks) << config.name;
  EXPECT_EQ(fingerprint(parts), want.fingerprint) << config.name << ": 0x" << std::hex << fingerprint(parts);
}

TEST(SceneFingerprint, HashChangesWithAnySolid) {
  SceneConfig c = scene_preset("orchard");
  c.orchard.plot_width_m = 12.0f;
  c.orchard.plot_length_m = 20.0f;
  SceneParts parts = generate_scene_parts(c);
  const std::uint64_t before = fingerprint(parts);
  ASSERT_FALSE(parts.solids.spheres.empty());
  parts.solids.spheres.back().radius_m = std::nextafter(parts.solids.spheres.back().radius_m, 1.0f);
  EXPECT_NE(fingerprint(parts), before);
}

TEST(SceneFingerprint, VineyardPresetUnchanged) {
  expect_scene(scene_preset("vineyard"), {6284, 13572, 1141554, 8, 4, 0x0D9AA3E8AAEA0F9Cull});
}

TEST(SceneFingerprint, OrchardPresetUnchanged) {
  expect_scene(scene_preset("orchard"), {543, 2362, 641896, 8, 4, 0x37F0EE77CDD8FB35ull});
}

TEST(SceneFingerprint, SmallScenesWithAnotherSeedUnchanged) {
  SceneConfig v = scene_preset("vineyard");
  v.seed = 7;
  v.vineyard.plot_width_m = 12.0f;
  v.vineyard.plot_length_m = 40.0f;
  expect_scene(v, {173, 344, 62140, 8, 4, 0x937EAC3EF91D0BCBull});
  SceneConfig o = scene_preset("orchard");
  o.seed = 7;
  o.orchard.plot_width_m = 20.0f;
  o.orchard.plot_length_m = 40.0f;
  o.border.shed = false;
  expect_scene(o, {47, 163, 70949, 6, 3, 0x0E50195DF21453EAull});
}

}  // namespace
}  // namespace arbor::sim
