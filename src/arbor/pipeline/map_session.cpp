#include "arbor/pipeline/map_session.hpp"

#include <limits>
#include <stdexcept>
#include <string>

#include "arbor/backend/pose_graph_optimizer.hpp"
#include "arbor/core/compact_cloud.hpp"
#include "arbor/io/frontend_yaml.hpp"

namespace arbor::pipeline {

io::MapBundle make_map_bundle(const Slam& slam, const Trajectory& trajectory) {
  const SlamConfig& config = slam.config();
  io::MapBundle b;
  b.scan_context = config.scan_context.descriptor;
  b.keyframe_leaf_m = config.keyframe_leaf_m;
  b.frontend_yaml = io::frontend_config_to_yaml(config.frontend);
  b.graph = slam.graph();
  for (const Keyframe& kf : slam.keyframes()) {
    io::BundleKeyframe k;
    k.stamp_s = kf.stamp_s;
    k.T_map_lidar = trajectory.poses.at(kf.frame);
    if (kf.cloud) {
      const CompactCloud& c = *kf.cloud;
      k.cloud.points.reserve(c.size());
      for (std::size_t i = 0; i < c.size(); ++i) k.cloud.points.push_back(c.point(i));
      if (c.has_intensity())
        for (std::size_t i = 0; i < c.size(); ++i) k.cloud.intensity.push_back(c.intensity(i));
      k.cloud.width = static_cast<std::uint32_t>(c.size());
      k.cloud.height = 1;
    }
    if (kf.context) k.context = *kf.context;
    b.keyframes.push_back(std::move(k));
  }
  return b;
}

}  // namespace arbor::pipeline

namespace arbor::pipeline {

ExtendedMap extend_map_bundle(const io::MapBundle& map, const Slam& slam, const Trajectory& trajectory,
                              const std::vector<std::optional<Eigen::Isometry3d>>& located,
                              const SessionLinkConfig& config) {
  if (map.keyframes.empty()) throw std::invalid_argument("extend_map_bundle: the map has no keyframes");
  const io::MapBundle fresh = make_map_bundle(slam, trajectory);
  const std::size_t n_old = map.keyframes.size();
  const int session = map.sessions + 1;
  // The links: each located new keyframe and the map's nearest keyframe.
  struct Link {
    std::size_t old_id, new_index;
    Eigen::Isometry3d T_map_new;
  };
  std::vector<Link> links;
  const std::vector<Keyframe>& kfs = slam.keyframes();
  for (std::size_t j = 0; j < kfs.size(); ++j) {
    if (kfs[j].frame >= located.size() || !located[kfs[j].frame]) continue;
    const Eigen::Isometry3d& T = *located[kfs[j].frame];
    std::size_t nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n_old; ++i) {
      const double d = (map.keyframes[i].T_map_lidar.translation() - T.translation()).squaredNorm();
      if (d < best) {
        best = d;
        nearest = i;
      }
    }
    links.push_back({nearest, j, T});
  }
  if (static_cast<int>(links.size()) < config.min_links)
    throw std::runtime_error("the new session was localised in the map at " + std::to_string(links.size()) +
                             " keyframes (at least " + std::to_string(config.min_links) +
                             " needed): it does not overlap the map");
  // The new session carried into the map frame by its first link.
  const Link& first = links.front();
  const Eigen::Isometry3d T_map_session =
      first.T_map_new * fresh.keyframes[first.new_index].T_map_lidar.inverse();

  ExtendedMap out;
  out.links = links.size();
  io::MapBundle& b = out.bundle;
  b = map;
  b.sessions = session;
  backend::PoseGraph graph;
  for (std::size_t i = 0; i < n_old; ++i) graph.add_node(i, map.keyframes[i].T_map_lidar, i == 0);
  for (const backend::PoseEdge& e : map.graph.edges()) graph.add_edge(e);
  for (std::size_t j = 0; j < fresh.keyframes.size(); ++j)
    graph.add_node(n_old + j, T_map_session * fresh.keyframes[j].T_map_lidar);
  for (backend::PoseEdge e : fresh.graph.edges()) {
    e.from += n_old;
    e.to += n_old;
    graph.add_edge(e);
  }
  backend::Matrix6d information = backend::Matrix6d::Zero();
  information.diagonal() << Eigen::Vector3d::Constant(1.0 / (config.sigma_m * config.sigma_m)),
      Eigen::Vector3d::Constant(1.0 / (config.sigma_rad * config.sigma_rad));
  for (const Link& l : links)
    graph.add_edge(l.old_id, n_old + l.new_index, map.keyframes[l.old_id].T_map_lidar.inverse() * l.T_map_new,
                   information, backend::EdgeKind::Loop);
  backend::OptimizerConfig optimizer;
  optimizer.threads = 1;  // the same graph on every run
  optimizer.loop_loss = backend::LossKind::Cauchy;
  out.optimised = backend::optimize(graph, optimizer).converged;
  for (std::size_t j = 0; j < fresh.keyframes.size(); ++j) {
    io::BundleKeyframe k = fresh.keyframes[j];
    k.session = session;
    k.T_map_lidar = graph.nodes()[graph.index_of(n_old + j)].pose;
    b.keyframes.push_back(std::move(k));
  }
  for (std::size_t i = 0; i < n_old; ++i) b.keyframes[i].T_map_lidar = graph.nodes()[graph.index_of(i)].pose;
  b.graph = graph;
  return out;
}

}  // namespace arbor::pipeline
