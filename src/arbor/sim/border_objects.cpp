// Distinct objects beyond the headlands: a shed to the north, a water tank to the east, a tree line
// along the west side and a parked vehicle to the south. They make a few places recognisable (and
// give loop detection something true to find), and stand clear of everything the robot drives on.
#include <algorithm>
#include <cmath>

#include "arbor/sim/scene_detail.hpp"

namespace arbor::sim::detail {
namespace {

struct Border {
  const Terrain& terrain;
  Eigen::AlignedBox2f keep_out;  ///< plot + headland grown by the clearance
  Solids& solids;
  SceneLayout& layout;
};

/// Half extents of the x/y bounding box of a yawed rectangle.
Eigen::Vector2f rotated_half_extent(const Eigen::Vector2f& half, float yaw_rad) {
  const float c = std::abs(std::cos(yaw_rad));
  const float s = std::abs(std::sin(yaw_rad));
  return Eigen::Vector2f(c * half.x() + s * half.y(), s * half.x() + c * half.y());
}

Eigen::AlignedBox2f box_around(const Eigen::Vector2f& centre, const Eigen::Vector2f& half) {
  return Eigen::AlignedBox2f(centre - half, centre + half);
}

/// Concrete walls under a metal roof with a small overhang, north of the plot.
void add_shed(Border& b, CounterRng& rng) {
  // One draw per statement, last coordinate first (see add_leaf_blobs in scene.cpp).
  const float half_y = rng.uniform(1.8f, 2.4f);
  const float half_x = rng.uniform(2.5f, 3.5f);
  const Eigen::Vector2f half(half_x, half_y);
  const float height = rng.uniform(2.6f, 3.2f);
  const float yaw = rng.uniform(-0.35f, 0.35f);
  const Eigen::Vector2f roof_half = half + Eigen::Vector2f::Constant(0.25f);
  const Eigen::Vector2f reach = rotated_half_extent(roof_half, yaw);
  const Eigen::Vector2f c(b.keep_out.min().x() + b.keep_out.sizes().x() * rng.uniform(0.2f, 0.4f),
                          b.keep_out.max().y() + reach.y());
  const float ground = min_ground(b.terrain, c, half, yaw);
  b.solids.boxes.push_back(Box{Eigen::Vector3f(c.x(), c.y(), ground + 0.5f * height),
                               Eigen::Vector3f(half.x(), half.y(), 0.5f * height), yaw, Material::Concrete});
  b.solids.boxes.push_back(Box{Eigen::Vector3f(c.x(), c.y(), ground + height + 0.08f),
                               Eigen::Vector3f(roof_half.x(), roof_half.y(), 0.08f), yaw, Material::Metal});
  b.layout.landmarks.push_back(Landmark{"shed", box_around(c, reach)});
}

/// A metal cylinder east of the plot, towards its south end.
void add_water_tank(Border& b, CounterRng& rng) {
  const float radius = rng.uniform(1.2f, 1.6f);
  const float height = rng.uniform(3.0f, 4.0f);
  const Eigen::Vector2f c(b.keep_out.max().x() + radius,
                          b.keep_out.min().y() + b.keep_out.sizes().y() * rng.uniform(0.15f, 0.35f));
  const float ground = min_ground(b.terrain, c, Eigen::Vector2f(radius, radius), 0.0f);
  b.solids.cylinders.push_back(
      VerticalCylinder{Eigen::Vector3f(c.x(), c.y(), ground), radius, height, Material::Metal});
  b.layout.landmarks.push_back(Landmark{"water_tank", box_around(c, Eigen::Vector2f(radius, radius))});
}

/// Big trees along the west side: trunks and crowns of leaf spheres (only their outer shell).
void add_tree_line(Border& b, std::uint64_t seed) {
  CounterRng line_rng(stream_key(seed, Tag::TreeLine));
  const std::vector<float> ys =
      spaced_positions(b.keep_out.min().y(), b.keep_out.max().y(), 6.0f, 8.0f, line_rng);
  Eigen::AlignedBox2f footprint;
  for (std::size_t k = 0; k < ys.size(); ++k) {
    CounterRng rng(stream_key(seed, Tag::TreeLine, k));
    const float crown = rng.uniform(2.0f, 3.0f);
    const float x = b.keep_out.min().x() - crown - rng.uniform(0.0f, 1.5f);
    const float trunk_radius = rng.uniform(0.18f, 0.3f);
    const float trunk_height = rng.uniform(2.0f, 2.8f);
    const Eigen::Vector3f base(x, ys[k], b.terrain.height(x, ys[k]));
    b.solids.cylinders.push_back(VerticalCylinder{base, trunk_radius, trunk_height, Material::Wood});
    const Eigen::Vector3f top = base + Eigen::Vector3f(0.0f, 0.0f, trunk_height);
    // A main crown and two side blobs across the line (kept within `crown` of the trunk in x).
    std::vector<Blob> blobs{Blob{top + Eigen::Vector3f(0.0f, 0.0f, 0.7f * crown), 0.8f * crown}};
    for (float side : {-1.0f, 1.0f}) {
      const float r = crown * rng.uniform(0.45f, 0.6f);
      const float up = crown * rng.uniform(0.4f, 0.9f);
      const float along = rng.uniform(-0.5f, 0.5f) * crown;
      const Eigen::Vector3f offset(side * (crown - r) * rng.uniform(0.3f, 1.0f), along, up);
      blobs.push_back(Blob{top + offset, r});
    }
    add_leaf_blobs(blobs, 100.0f, 0.12f, 0.8f, rng, b.solids);
    footprint.extend(box_around(base.head<2>(), Eigen::Vector2f(crown + 0.2f, 1.6f * crown)));
  }
  b.layout.landmarks.push_back(Landmark{"tree_line", footprint});
}

/// A parked vehicle south of the plot: body, cabin and four wheels, all boxes.
void add_vehicle(Border& b, CounterRng& rng) {
  const float half_width = rng.uniform(0.85f, 0.95f);
  const Eigen::Vector3f body_half(rng.uniform(1.9f, 2.3f), half_width, 0.45f);
  const float yaw = rng.uniform(-0.25f, 0.25f);
  const Eigen::Vector2f reach = rotated_half_extent(body_half.head<2>(), yaw);
  const Eigen::Vector2f c(b.keep_out.min().x() + b.keep_out.sizes().x() * rng.uniform(0.45f, 0.7f),
                          b.keep_out.min().y() - reach.y());
  const float ground = min_ground(b.terrain, c, body_half.head<2>(), yaw);
  const Eigen::Rotation2Df rotation(yaw);
  const auto place = [&](const Eigen::Vector3f& local, const Eigen::Vector3f& half) {
    const Eigen::Vector2f xy = c + rotation * local.head<2>();
    b.solids.boxes.push_back(
        Box{Eigen::Vector3f(xy.x(), xy.y(), ground + local.z()), half, yaw, Material::Vehicle});
  };
  const float wheel_r = 0.35f;
  place(Eigen::Vector3f(0.0f, 0.0f, 0.4f + body_half.z()), body_half);
  place(Eigen::Vector3f(-0.3f * body_half.x(), 0.0f, 0.4f + 2.0f * body_half.z() + 0.35f),
        Eigen::Vector3f(0.5f * body_half.x(), 0.9f * body_half.y(), 0.35f));
  for (float sx : {-1.0f, 1.0f}) {
    for (float sy : {-1.0f, 1.0f}) {
      place(Eigen::Vector3f(sx * (body_half.x() - 0.6f), sy * (body_half.y() - 0.12f), wheel_r),
            Eigen::Vector3f(wheel_r, 0.12f, wheel_r));
    }
  }
  b.layout.landmarks.push_back(Landmark{"vehicle", box_around(c, reach)});
}

}  // namespace

void add_border_objects(const BorderConfig& border, const Terrain& terrain, std::uint64_t seed,
                        SceneLayout& layout, Solids& solids) {
  const Eigen::AlignedBox2f inner = layout.plot_with_headland();
  const Eigen::Vector2f clearance = Eigen::Vector2f::Constant(kBorderClearance_m);
  Border b{terrain, Eigen::AlignedBox2f(inner.min() - clearance, inner.max() + clearance), solids, layout};
  // One stream per object, so switching one off leaves the others where they were.
  CounterRng shed_rng(stream_key(seed, Tag::Border, 0));
  CounterRng tank_rng(stream_key(seed, Tag::Border, 1));
  CounterRng vehicle_rng(stream_key(seed, Tag::Border, 2));
  if (border.shed) add_shed(b, shed_rng);
  if (border.water_tank) add_water_tank(b, tank_rng);
  if (border.tree_line) add_tree_line(b, seed);
  if (border.vehicle) add_vehicle(b, vehicle_rng);
}

}  // namespace arbor::sim::detail
