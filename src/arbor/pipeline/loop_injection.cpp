#include "arbor/pipeline/loop_injection.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace arbor::pipeline {

namespace {

// splitmix64: a portable hash, so that the draws do not depend on the standard library.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw std::invalid_argument("slam.inject." + field + ": " + why);
}

}  // namespace

void LoopInjectionConfig::validate() const {
  for (std::size_t i = 0; i < loops.size(); ++i) {
    const InjectedLoop& l = loops[i];
    const std::string field = "loops[" + std::to_string(i) + "]";
    require(l.match < l.query, field, "match must be an older keyframe than query");
    const Eigen::Matrix3d R = l.T_match_query.linear();
    require(
        l.T_match_query.matrix().allFinite() && (R.transpose() * R).isIdentity(1e-9) && R.determinant() > 0.0,
        field + ".T_match_query", "must be a finite rigid transform");
  }
  require(random_every >= 0, "random_every", "must be >= 0");
  require(std::isfinite(random_min_distance_m) && random_min_distance_m >= 0.0, "random_min_distance_m",
          "must be >= 0");
}

std::vector<InjectedLoop> fixed_injections(const LoopInjectionConfig& config, std::size_t query) {
  std::vector<InjectedLoop> out;
  for (const InjectedLoop& l : config.loops)
    if (l.query == query) out.push_back(l);
  return out;
}

std::vector<InjectedLoop> random_injection(const LoopInjectionConfig& config, std::size_t query,
                                           const std::vector<bool>& eligible) {
  if (config.random_every == 0 || query == 0 || query % static_cast<std::size_t>(config.random_every) != 0)
    return {};
  std::vector<std::size_t> pool;
  for (std::size_t i = 0; i < query && i < eligible.size(); ++i)
    if (eligible[i]) pool.push_back(i);
  if (pool.empty()) return {};
  InjectedLoop l;
  l.query = query;
  l.match = pool[mix(config.random_seed ^ mix(query)) % pool.size()];
  l.force_accept = config.random_force_accept;
  return {l};
}

}  // namespace arbor::pipeline
