// World: the grid traversal against brute force over every solid, the pass filter for
// semi-transparent solids, thread safety, bounds, ids and bad input.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "arbor/sim/intersect.hpp"
#include "arbor/sim/world.hpp"

namespace arbor::sim {
namespace {

const Eigen::AlignedBox2f kWorldExtent(Eigen::Vector2f(0.0f, 0.0f), Eigen::Vector2f(30.0f, 24.0f));

Material random_material(std::mt19937& rng) {
  const Material m[] = {Material::Leaf, Material::Grass, Material::Wood, Material::Metal, Material::Leaf};
  return m[std::uniform_int_distribution<int>(0, 4)(rng)];
}

// Undulating ground with ridges and a mix of every solid type, some of them semi-transparent.
Solids random_solids(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ux(0.0f, 30.0f), uy(0.0f, 24.0f), uz(-0.2f, 3.0f), u01(0.0f, 1.0f);
  Solids s;
  for (int i = 0; i < 150; ++i)
    s.cylinders.push_back(
        {{ux(rng), uy(rng), -0.3f}, 0.03f + 0.3f * u01(rng), 0.5f + 3.0f * u01(rng), random_material(rng)});
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3f a(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector3f b = a + Eigen::Vector3f(4 * u01(rng) - 2, 4 * u01(rng) - 2, u01(rng) - 0.5f);
    s.capsules.push_back({a, b, 0.01f + 0.1f * u01(rng), random_material(rng)});
  }
  for (int i = 0; i < 3000; ++i)
    s.spheres.push_back({{ux(rng), uy(rng), uz(rng)}, 0.02f + 0.15f * u01(rng), random_material(rng)});
  for (int i = 0; i < 20; ++i)
    s.boxes.push_back({{ux(rng), uy(rng), uz(rng)},
                       {0.1f + 1.5f * u01(rng), 0.1f + 1.5f * u01(rng), 0.1f + u01(rng)},
                       6.3f * u01(rng),
                       random_material(rng)});
  return s;
}

Terrain random_terrain() {
  TerrainConfig config;
  config.amplitude_m = 0.4f;
  config.wavelength_min_m = 8.0f;
  return Terrain(config, 77, kWorldExtent, {{6.0f, 2.0f, 20.0f}, {9.0f, 2.0f, 20.0f}, {12.0f, 2.0f, 20.0f}});
}

// Rejects about half of the semi-transparent solids, as a pure function of (ray, object).
bool half_pass(const void* /*ctx*/, std::uint64_t key, const Hit& hit) {
  std::uint64_t h = key * 0x9E3779B97F4A7C15ULL ^ (hit.object_id + 0x632BE59BD9B4E019ULL);
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 32;
  return (h & 1) != 0;
}

struct RefHit {
  bool found = false;
  float t = 0.0f;
  std::uint32_t id = 0;
};

// Every solid, then the ground over the whole ray inside the world's box: no grid at all.
RefHit brute_force(const World& w, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
                   float t_max, std::uint64_t key, PassFilter filter) {
  const detail::Ray r{o.x(), o.y(), o.z(), d.x(), d.y(), d.z()};
  RefHit best;
  float limit = t_max;
  std::uint32_t id = 0;
  const auto consider = [&](bool found, float t, Material m) {
    if (found && t <= limit) {
      Hit h;
      h.range_m = t;
      h.material = m;
      h.object_id = id;
      if (!filter || (m != Material::Leaf && m != Material::Grass) || filter(nullptr, key, h)) {
        best = {true, t, id};
        limit = t;
      }
    }
    ++id;
  };
  const auto test = [&](const auto& solid) {
    float t = limit + 1.0f;
    int face = 0;
    const bool found = detail::hit(detail::pack(solid), r, t_min, t, face);
    consider(found, t, solid.material);
  };
  for (const auto& c : w.solids().cylinders) test(c);
  for (const auto& c : w.solids().capsules) test(c);
  for (const auto& s : w.solids().spheres) test(s);
  for (const auto& b : w.solids().boxes) test(b);
  float s0 = t_min, s1 = limit;
  const Eigen::AlignedBox2f box = w.bounds();
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0f) continue;
    float a = (box.min()[k] - o[k]) / d[k], b = (box.max()[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    s0 = std::max(s0, a);
    s1 = std::min(s1, b);
  }
  float s = 0.0f;
  if (detail::hit_terrain(w.terrain(), r, s0, s1, s) && s < limit) best = {true, s, 0xFFFFFFFFu};
  return best;
}

struct TestRay {
  Eigen::Vector3f o, d;
};

std::vector<TestRay> random_rays(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ux(-3.0f, 33.0f), uy(-3.0f, 27.0f), uz(0.3f, 3.5f), u(-1.0f, 1.0f);
  std::vector<TestRay> rays;
  while (static_cast<int>(rays.size()) < n) {
    Eigen::Vector3f d(u(rng), u(rng), u(rng));
    if (rays.size() % 2) d.z() *= 0.3f;  // half of them near horizontal, as a LiDAR's are
    if (d.norm() < 0.1f || d.norm() > 1.0f) continue;
    rays.push_back({{ux(rng), uy(rng), uz(rng)}, d.normalized()});
  }
  return rays;
}

void expect_matches_brute_force(const World& w, PassFilter filter, int n) {
  int hits = 0, ground = 0, mismatches = 0;
  const auto rays = random_rays(n, 21);
  for (std::size_t k = 0; k < rays.size(); ++k) {
    const TestRay& ray = rays[k];
    Hit h;
    const bool found = w.raycast(ray.o, ray.d, 0.2f, 40.0f, k, filter, nullptr, h);
    const RefHit ref = brute_force(w, ray.o, ray.d, 0.2f, 40.0f, k, filter);
    ASSERT_EQ(found, ref.found) << "ray " << k;
    if (!found) continue;
    ++hits;
    ground += h.object_id == 0xFFFFFFFFu;
    if (h.object_id != ref.id || std::abs(h.range_m - ref.t) > 1e-4f) ++mismatches;
    EXPECT_EQ(h.object_id, ref.id) << "ray " << k;
    EXPECT_NEAR(h.range_m, ref.t, 1e-4f) << "ray " << k;
    EXPECT_NEAR(h.normal.norm(), 1.0f, 1e-4f);
    EXPECT_LE(h.normal.dot(ray.d), 1e-4f) << "ray " << k;  // hits are entries: the normal faces the ray
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(hits, n / 3);  // the world is dense enough to test something
  EXPECT_GT(ground, n / 20);
}

TEST(World, GridMatchesBruteForceOnRandomRays) {
  const World w(random_terrain(), random_solids(5), 0.7f);
  expect_matches_brute_force(w, nullptr, 10000);
}

TEST(World, GridMatchesBruteForceWithPassFilter) {
  const World w(random_terrain(), random_solids(6), 1.0f);
  expect_matches_brute_force(w, half_pass, 10000);
}

TEST(World, CellSizeDoesNotChangeTheResult) {
  const auto rays = random_rays(3000, 9);
  const World fine(random_terrain(), random_solids(7), 0.25f),
      coarse(random_terrain(), random_solids(7), 4.0f);
  for (std::size_t k = 0; k < rays.size(); ++k) {
    Hit a, b;
    const bool fa = fine.raycast(rays[k].o, rays[k].d, 0.0f, 60.0f, k, half_pass, nullptr, a);
    const bool fb = coarse.raycast(rays[k].o, rays[k].d, 0.0f, 60.0f, k, half_pass, nullptr, b);
    ASSERT_EQ(fa, fb) << k;
    if (!fa) continue;
    EXPECT_EQ(a.object_id, b.object_id) << k;
    EXPECT_NEAR(a.range_m, b.range_m, 1e-4f) << k;
  }
}

TEST(World, ParallelRaycastsEqualSerial) {
  const World w(random_terrain(), random_solids(8), 0.5f);
  const auto rays = random_rays(20000, 10);
  std::vector<Hit> serial(rays.size()), parallel(rays.size());
  std::vector<char> found_s(rays.size()), found_p(rays.size());
  for (std::size_t k = 0; k < rays.size(); ++k)
    found_s[k] = w.raycast(rays[k].o, rays[k].d, 0.1f, 50.0f, k, half_pass, nullptr, serial[k]);
  tbb::parallel_for(std::size_t{0}, rays.size(), [&](std::size_t k) {
    found_p[k] = w.raycast(rays[k].o, rays[k].d, 0.1f, 50.0f, k, half_pass, nullptr, parallel[k]);
  });
  for (std::size_t k = 0; k < rays.size(); ++k) {
    ASSERT_EQ(found_s[k], found_p[k]);
    if (!found_s[k]) continue;
    ASSERT_EQ(serial[k].range_m, parallel[k].range_m);
    ASSERT_EQ(serial[k].object_id, parallel[k].object_id);
    ASSERT_EQ(serial[k].normal, parallel[k].normal);
  }
}

struct FilterLog {
  int calls = 0;
  Material last = Material::Ground;
  std::uint32_t last_id = 0;
  bool accept = false;
};

bool logging_filter(const void* ctx, std::uint64_t /*key*/, const Hit& hit) {
  auto* log = static_cast<FilterLog*>(const_cast<void*>(ctx));
  ++log->calls;
  log->last = hit.material;
  log->last_id = hit.object_id;
  return log->accept;
}

TEST(World, RejectedLeafRevealsTheSolidBehind) {
  TerrainConfig flat;
  flat.amplitude_m = 0.0f;
  Solids s;
  s.cylinders.push_back({{5.0f, 0.0f, 0.0f}, 0.1f, 2.0f, Material::Wood});  // id 0
  s.spheres.push_back({{3.0f, 0.0f, 1.0f}, 0.2f, Material::Leaf});          // id 1, in front of it
  s.spheres.push_back({{4.0f, 0.05f, 1.0f}, 0.1f, Material::Leaf});         // id 2, also in front
  const World w(Terrain(flat, 1, kWorldExtent, {}), s, 1.0f);
  const Eigen::Vector3f o(0.0f, 0.0f, 1.0f), x = Eigen::Vector3f::UnitX();
  FilterLog log;
  Hit h;
  log.accept = true;
  ASSERT_TRUE(w.raycast(o, x, 0.0f, 50.0f, 1, logging_filter, &log, h));
  EXPECT_EQ(h.object_id, 1u);
  EXPECT_EQ(h.material, Material::Leaf);
  EXPECT_NEAR(h.range_m, 2.8f, 1e-5f);
  EXPECT_EQ(log.last, Material::Leaf);

  log = FilterLog{};
  ASSERT_TRUE(w.raycast(o, x, 0.0f, 50.0f, 1, logging_filter, &log, h));
  EXPECT_EQ(h.object_id, 0u);  // both leaves passed, the trunk returns
  EXPECT_EQ(h.material, Material::Wood);
  EXPECT_NEAR(h.range_m, 4.9f, 1e-5f);
  EXPECT_TRUE(h.normal.isApprox(-x, 1e-5f));
  EXPECT_GE(log.calls, 2);  // asked for each leaf, never for the wood
  EXPECT_NE(log.last, Material::Wood);

  ASSERT_TRUE(w.raycast(o, x, 0.0f, 50.0f, 1, nullptr, nullptr, h));  // no filter: every hit counts
  EXPECT_EQ(h.object_id, 1u);
}

TEST(World, BoundsIdsAndOutsideRays) {
  Solids s;
  s.cylinders.push_back({{40.0f, 5.0f, 0.0f}, 0.5f, 3.0f, Material::Metal});  // beyond the terrain
  s.capsules.push_back({{1, 1, 1}, {2, 1, 1}, 0.1f, Material::Wire});
  s.spheres.push_back({{3, 3, 1}, 0.1f, Material::Leaf});
  s.boxes.push_back({{10, 10, 1}, {1, 1, 1}, 0.0f, Material::Vehicle});
  const World w(random_terrain(), s, 1.0f);
  EXPECT_GE(w.bounds().max().x(), 40.5f);
  EXPECT_LE(w.bounds().min().x(), -Terrain::kMarginM + 1e-3f);
  EXPECT_EQ(w.solids().size(), 4u);
  Hit h;
  ASSERT_TRUE(w.raycast({1.5f, 0.0f, 1.0f}, {0, 1, 0}, 0.0f, 10.0f, 0, nullptr, nullptr, h));
  EXPECT_EQ(h.object_id, 1u);
  ASSERT_TRUE(w.raycast({3.0f, 0.0f, 1.0f}, {0, 1, 0}, 0.0f, 10.0f, 0, nullptr, nullptr, h));
  EXPECT_EQ(h.object_id, 2u);
  ASSERT_TRUE(w.raycast({10.0f, 0.0f, 1.0f}, {0, 1, 0}, 0.0f, 20.0f, 0, nullptr, nullptr, h));
  EXPECT_EQ(h.object_id, 3u);
  ASSERT_TRUE(w.raycast({100.0f, 5.0f, 1.0f}, {-1, 0, 0}, 0.0f, 200.0f, 0, nullptr, nullptr, h));
  EXPECT_EQ(h.object_id, 0u);
  EXPECT_NEAR(h.range_m, 59.5f, 1e-4f);  // from far outside the world, in
  EXPECT_FALSE(w.raycast({100.0f, 5.0f, 1.0f}, {1, 0, 0}, 0.0f, 200.0f, 0, nullptr, nullptr, h));
  EXPECT_FALSE(w.raycast({100.0f, 5.0f, -3.0f}, {-1, 0, 0}, 0.0f, 200.0f, 0, nullptr, nullptr, h));
}

TEST(World, BadSolidsOrCellSizeThrow) {
  Solids s;
  s.spheres.push_back({{1, 1, 1}, -0.1f, Material::Leaf});
  EXPECT_THROW(World(random_terrain(), s, 1.0f), std::invalid_argument);
  s.spheres[0] = {{NAN, 1, 1}, 0.1f, Material::Leaf};
  EXPECT_THROW(World(random_terrain(), s, 1.0f), std::invalid_argument);
  EXPECT_THROW(World(random_terrain(), {}, 0.0f), std::invalid_argument);
  EXPECT_THROW(World(random_terrain(), {}, NAN), std::invalid_argument);
  EXPECT_THROW(World(random_terrain(), {}, 1e-4f), std::invalid_argument);
}

TEST(World, MovedWorldStillCasts) {
  World a(random_terrain(), random_solids(3), 1.0f);
  World b = std::move(a);
  Hit h;
  EXPECT_TRUE(b.raycast({15.0f, 12.0f, 1.0f}, Eigen::Vector3f(1, 0, -1).normalized(), 0.0f, 10.0f, 0, nullptr,
                        nullptr, h));
}

}  // namespace
}  // namespace arbor::sim
