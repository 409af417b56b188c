// Ray casting against analytic shapes: flat ground, vertical cylinder, sphere, capsule and rotated
// box, hit from several directions, grazing and missing, compared with their closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "arbor/sim/world.hpp"
#include "test_constants.hpp"

namespace arbor::sim {
namespace {

using ::arbor::test::kDeg;
constexpr float kTol = 2e-4f;  // float arithmetic tens of metres from the origin

Terrain flat_terrain() {
  TerrainConfig config;
  config.amplitude_m = 0.0f;
  config.raster_m = 0.1f;
  return Terrain(config, 1, Eigen::AlignedBox2f(Eigen::Vector2f(-60, -60), Eigen::Vector2f(60, 60)), {});
}

World world_of(Solids solids, float cell = 1.0f) { return World(flat_terrain(), std::move(solids), cell); }

std::optional<Hit> cast(const World& w, const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                        float min_r = 0.0f, float max_r = 100.0f) {
  Hit h;
  if (!w.raycast(o, d.normalized(), min_r, max_r, 0, nullptr, nullptr, h)) return std::nullopt;
  return h;
}

Eigen::Vector3f from_angles(double azimuth_deg, double elevation_deg) {
  const double a = azimuth_deg * kDeg, e = elevation_deg * kDeg;
  return Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)).cast<float>();
}

TEST(Raycast, FlatGroundAtTheAnalyticRange) {
  const World w = world_of({});
  const Eigen::Vector3f o(0.3f, -0.2f, 1.5f);
  for (double elev : {-0.8, -2.0, -5.0, -10.0, -22.5, -45.0, -80.0, -90.0}) {
    for (double az : {0.0, 37.0, 90.0, 181.0, 300.0}) {
      const auto h = cast(w, o, from_angles(az, elev));
      const double expected = 1.5 / std::sin(-elev * kDeg);
      if (expected > 100.0) continue;
      ASSERT_TRUE(h) << az << " " << elev;
      EXPECT_NEAR(h->range_m, expected, 1e-3) << az << " " << elev;  // within 1 mm
      EXPECT_NEAR(h->range_m, expected, 1e-4 * expected) << az << " " << elev;
      EXPECT_EQ(h->material, Material::Ground);
      EXPECT_EQ(h->object_id, 0xFFFFFFFFu);
      EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3f::UnitZ(), 1e-5f));
    }
  }
}

TEST(Raycast, GroundIsOnlyHitFromAbove) {
  const World w = world_of({});
  EXPECT_FALSE(cast(w, {1.0f, 1.0f, -0.5f}, from_angles(10.0, 30.0)));
  EXPECT_FALSE(cast(w, {1.0f, 1.0f, 1.0f}, from_angles(10.0, 0.0)));  // parallel to it
}

TEST(Raycast, VerticalCylinderSideAndTop) {
  Solids s;
  s.cylinders.push_back({{2.5f, 0.5f, 0.0f}, 0.7f, 2.0f, Material::Wood});  // spans cells x 1..3, y -1..1
  const World w = world_of(s);
  const Eigen::Vector2f c(2.5f, 0.5f);
  const float r = 0.7f, dist = 6.0f;
  for (double az = 0.0; az < 360.0; az += 45.0) {
    const Eigen::Vector2f u(std::cos(az * kDeg), std::sin(az * kDeg)), side(-u.y(), u.x());
    for (float b : {0.0f, 0.3f, -0.55f, 0.699f, -0.699f}) {
      const Eigen::Vector2f o2 = c - dist * u + b * side;
      const auto h = cast(w, {o2.x(), o2.y(), 1.0f}, {u.x(), u.y(), 0.0f});
      ASSERT_TRUE(h) << az << " " << b;
      EXPECT_NEAR(h->range_m, dist - std::sqrt(r * r - b * b), kTol) << az << " " << b;
      EXPECT_EQ(h->object_id, 0u);
      EXPECT_EQ(h->material, Material::Wood);
      const Eigen::Vector2f p = o2 + h->range_m * u;
      EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3f((p - c).x(), (p - c).y(), 0.0f).normalized(), 1e-3f));
    }
    for (float b : {0.702f, -0.71f, 1.5f}) {  // just past the rim, no ground in a horizontal ray
      const Eigen::Vector2f o2 = c - dist * u + b * side;
      EXPECT_FALSE(cast(w, {o2.x(), o2.y(), 1.0f}, {u.x(), u.y(), 0.0f})) << az << " " << b;
    }
  }
  // Top cap: straight down and at 60 degrees.
  auto h = cast(w, {2.6f, 0.4f, 5.0f}, {0.0f, 0.0f, -1.0f});
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range_m, 3.0f, kTol);
  EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3f::UnitZ()));
  const Eigen::Vector3f down = from_angles(20.0, -60.0);
  const float t_cap = 3.0f / std::sin(60.0f * static_cast<float>(kDeg));
  h = cast(w, Eigen::Vector3f(2.5f, 0.5f, 2.0f) - t_cap * down, down);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range_m, t_cap, kTol);
  EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3f::UnitZ()));
  // Passing over the top by 1 cm then down to the ground behind.
  h = cast(w, {-3.0f, 0.5f, 2.01f}, {1.0f, 0.0f, 0.0f});
  EXPECT_FALSE(h);
}

TEST(Raycast, SphereFromManyDirections) {
  Solids s;
  s.spheres.push_back({{-4.2f, 3.0f, 1.2f}, 0.5f, Material::Metal});  // straddles x = -4 and y = 3
  const World w = world_of(s, 0.5f);
  const Eigen::Vector3f c(-4.2f, 3.0f, 1.2f);
  for (double az = 5.0; az < 360.0; az += 40.0) {
    for (double el : {-40.0, -10.0, 0.0, 15.0, 60.0}) {
      const Eigen::Vector3f u = from_angles(az, el);
      const Eigen::Vector3f side = u.cross(Eigen::Vector3f::UnitZ()).normalized();
      const Eigen::Vector3f up = side.cross(u);
      for (float b : {0.0f, 0.2f, 0.45f, 0.499f}) {
        const Eigen::Vector3f o = c - 3.0f * u + b * (0.6f * side + 0.8f * up);
        const auto h = cast(w, o, u);
        ASSERT_TRUE(h) << az << " " << el << " " << b;
        EXPECT_NEAR(h->range_m, 3.0f - std::sqrt(0.25f - b * b), kTol);
        EXPECT_EQ(h->material, Material::Metal);
        EXPECT_TRUE(h->normal.isApprox((o + h->range_m * u - c) / 0.5f, 1e-3f));
      }
      const Eigen::Vector3f o = c - 3.0f * u + 0.502f * side;
      const auto h = cast(w, o, u, 0.0f, 4.0f);  // capped before the ground behind
      EXPECT_FALSE(h) << az << " " << el;
    }
  }
}

TEST(Raycast, CapsuleBodyAndEnds) {
  Solids s;
  const Eigen::Vector3f a(0.0f, -5.0f, 1.0f), b(6.0f, -5.0f, 1.5f);
  const float r = 0.1f;
  s.capsules.push_back({a, b, r, Material::Wire});
  const World w = world_of(s);
  const Eigen::Vector3f axis = (b - a).normalized();
  const Eigen::Vector3f across = axis.cross(Eigen::Vector3f::UnitZ()).normalized();
  for (float along : {0.05f, 0.3f, 0.5f, 0.77f, 0.98f}) {
    const Eigen::Vector3f p = a + along * (b - a);
    for (double spin : {0.0, 50.0, 130.0, 200.0, 290.0}) {
      // Directions perpendicular to the axis, offset by `off` perpendicular to both.
      const Eigen::Vector3f u = Eigen::AngleAxisf(static_cast<float>(spin * kDeg), axis) * across;
      const Eigen::Vector3f off_dir = axis.cross(u);
      for (float off : {0.0f, 0.06f, -0.099f}) {
        const auto h = cast(w, p - 4.0f * u + off * off_dir, u);
        ASSERT_TRUE(h) << along << " " << spin << " " << off;
        EXPECT_NEAR(h->range_m, 4.0f - std::sqrt(r * r - off * off), kTol);
        EXPECT_EQ(h->material, Material::Wire);
      }
      EXPECT_FALSE(cast(w, p - 4.0f * u + 0.102f * off_dir, u, 0.0f, 5.0f)) << along << " " << spin;
    }
  }
  // Across the axis just beyond either end: only the rounded end is met.
  const float len = (b - a).norm();
  for (const auto& [end, beyond] : {std::pair{b, 0.06f}, std::pair{a, -0.03f}, std::pair{b, 0.099f}}) {
    const Eigen::Vector3f p = end + beyond * axis;
    for (double spin : {0.0, 70.0, 160.0, 250.0}) {
      const Eigen::Vector3f u = Eigen::AngleAxisf(static_cast<float>(spin * kDeg), axis) * across;
      const auto h = cast(w, p - 4.0f * u, u);
      ASSERT_TRUE(h) << beyond << " " << spin;
      EXPECT_NEAR(h->range_m, 4.0f - std::sqrt(r * r - beyond * beyond), kTol) << beyond << " " << spin;
      EXPECT_TRUE(h->normal.isApprox((p - 4.0f * u + h->range_m * u - end) / r, 1e-3f));
      EXPECT_FALSE(cast(w, end + 0.101f * (beyond > 0 ? axis : -axis) - 4.0f * u, u, 0.0f, 5.0f));
    }
  }
  EXPECT_GT(len, 6.0f);
  // End on, along the axis, onto each rounded end.
  for (float off : {0.0f, 0.05f}) {
    auto h = cast(w, b + 2.0f * axis + off * across, -axis);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->range_m, 2.0f - std::sqrt(r * r - off * off), kTol);
    EXPECT_TRUE(h->normal.isApprox((b + 2.0f * axis + off * across - h->range_m * axis - b) / r, 1e-3f));
    h = cast(w, a - 3.0f * axis + off * across, axis);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->range_m, 3.0f - std::sqrt(r * r - off * off), kTol);
  }
}

TEST(Raycast, RotatedBoxFaces) {
  Solids s;
  const Eigen::Vector3f c(5.0f, 5.0f, 1.0f), half(1.0f, 0.5f, 1.0f);
  const float yaw = static_cast<float>(30.0 * kDeg);
  s.boxes.push_back({c, half, yaw, Material::Concrete});
  const World w = world_of(s);
  const Eigen::Matrix3f R = Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  struct Case {
    Eigen::Vector3f local_origin, local_dir;
    float range;
    Eigen::Vector3f local_normal;
  };
  const Case cases[] = {
      {{3.0f, 0.2f, 0.1f}, {-1.0f, 0.0f, 0.0f}, 2.0f, {1.0f, 0.0f, 0.0f}},
      {{-3.0f, -0.4f, 0.9f}, {1.0f, 0.0f, 0.0f}, 2.0f, {-1.0f, 0.0f, 0.0f}},
      {{0.3f, 3.0f, -0.5f}, {0.0f, -1.0f, 0.0f}, 2.5f, {0.0f, 1.0f, 0.0f}},
      {{0.9f, -3.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 2.5f, {0.0f, -1.0f, 0.0f}},
      {{0.2f, 0.1f, 4.0f}, {0.0f, 0.0f, -1.0f}, 3.0f, {0.0f, 0.0f, 1.0f}},
      {{3.0f, 0.0f, 0.0f},
       Eigen::Vector3f(-1.0f, 0.2f, 0.0f).normalized(),
       2.0f * std::sqrt(1.04f),
       {1, 0, 0}},
      {{3.0f, 0.4999f, 0.0f}, {-1.0f, 0.0f, 0.0f}, 2.0f, {1.0f, 0.0f, 0.0f}},  // grazing the edge
  };
  for (const Case& k : cases) {
    const auto h = cast(w, c + R * k.local_origin, R * k.local_dir);
    ASSERT_TRUE(h) << k.local_origin.transpose();
    EXPECT_NEAR(h->range_m, k.range, kTol) << k.local_origin.transpose();
    EXPECT_TRUE(h->normal.isApprox(R * k.local_normal, 1e-4f)) << h->normal.transpose();
    EXPECT_EQ(h->material, Material::Concrete);
  }
  EXPECT_FALSE(cast(w, c + R * Eigen::Vector3f(3.0f, 0.5002f, 0.0f), R * Eigen::Vector3f(-1.0f, 0.0f, 0.0f)));
  EXPECT_FALSE(cast(w, c + R * Eigen::Vector3f(3.0f, 0.0f, 1.0003f), R * Eigen::Vector3f(-1.0f, 0.0f, 0.0f)));
}

TEST(Raycast, RangeLimitsAndRaysFromInside) {
  Solids s;
  s.spheres.push_back({{2.0f, 0.0f, 1.0f}, 0.3f, Material::Metal});
  s.spheres.push_back({{0.0f, 0.0f, 1.0f}, 0.3f, Material::Metal});  // around the origin
  const World w = world_of(s);
  const Eigen::Vector3f o(0.0f, 0.0f, 1.0f), x = Eigen::Vector3f::UnitX();
  auto h = cast(w, o, x);
  ASSERT_TRUE(h);  // the sphere around the origin is not seen from inside
  EXPECT_EQ(h->object_id, 0u);
  EXPECT_NEAR(h->range_m, 1.7f, kTol);
  EXPECT_FALSE(cast(w, o, x, 0.0f, 1.69f));
  EXPECT_FALSE(cast(w, o, x, 1.71f, 50.0f));  // entry before min range: the sphere is not seen
  h = cast(w, o, x, 0.0f, 1.7001f);
  ASSERT_TRUE(h);
  EXPECT_FALSE(cast(w, o, x, 5.0f, 5.0f));
  EXPECT_FALSE(cast(w, {NAN, 0.0f, 1.0f}, x));
}

TEST(Raycast, RaysIntoTheSkyReturnNothing) {
  Solids s;
  for (int i = 0; i < 30; ++i) {
    s.cylinders.push_back({{-15.0f + i, 3.0f, 0.0f}, 0.1f, 2.0f, Material::Wood});
    s.spheres.push_back({{-15.0f + i, -3.0f, 1.5f}, 0.4f, Material::Leaf});
  }
  const World w = world_of(s);
  for (double az = 0.0; az < 360.0; az += 7.0) {
    for (double el : {0.5, 5.0, 30.0, 89.0}) {
      EXPECT_FALSE(cast(w, {0.0f, 0.0f, 2.5f}, from_angles(az, el), 0.0f, 1000.0f)) << az << " " << el;
      EXPECT_FALSE(cast(w, {0.0f, 0.0f, 1.0f}, from_angles(az, 60.0 + el / 3.0), 0.0f, 1000.0f)) << az;
    }
  }
  EXPECT_FALSE(cast(w, {0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, 1.0f}, 0.0f, 1e30f));
}

}  // namespace
}  // namespace arbor::sim
