#include "map_viewer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "base64.hpp"
#include "svg_plot.hpp"
#include "viewer_script.hpp"

#ifndef ARBOR_THREE_JS_DIR
#define ARBOR_THREE_JS_DIR "/usr/share/javascript/three"
#endif

namespace arbor::report {
namespace {

namespace fs = std::filesystem;

bool read_whole(const fs::path& file, std::string& text) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  text = ss.str();
  return static_cast<bool>(in) || in.eof();
}

/// Value at quantile q of `v` (reordered).
float quantile(std::vector<float>& v, double q) {
  if (v.empty()) return 0.0f;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// The map thinned to `max_points` (every k-th point, k fractional so that exactly that many remain:
/// a map is already voxel-filtered, so a uniform pick keeps its look), relative to `centre`.
void embed_map(const PointCloud& map, std::size_t max_points, const Eigen::Vector3d& centre,
               nlohmann::json& d) {
  const std::size_t n = map.size(), kept = std::min(n, max_points);
  std::vector<float> xyz, z, intensity;
  xyz.reserve(3 * kept);
  z.reserve(kept);
  for (std::size_t j = 0; j < kept; ++j) {
    const std::size_t i = j * n / kept;
    const Eigen::Vector3d p = map.points[i].cast<double>() - centre;
    for (int c = 0; c < 3; ++c) xyz.push_back(static_cast<float>(p[c]));
    z.push_back(static_cast<float>(p.z()));
    if (map.has_intensity()) intensity.push_back(map.intensity[i]);
  }
  // Little-endian floats, as Float32Array reads them on every platform the robot and a browser run.
  d["points"] = base64_encode(xyz.data(), xyz.size() * sizeof(float));
  d["count"] = kept;
  d["zmin"] = quantile(z, 0.02);
  d["zmax"] = quantile(z, 0.98);
  if (intensity.empty()) return;
  std::vector<float> sorted = intensity;
  const float lo = quantile(sorted, 0.02), hi = std::max(quantile(sorted, 0.98), lo + 1e-6f);
  std::vector<std::uint8_t> q(intensity.size());
  for (std::size_t i = 0; i < intensity.size(); ++i)
    q[i] = static_cast<std::uint8_t>(std::clamp((intensity[i] - lo) / (hi - lo), 0.0f, 1.0f) * 255.0f + 0.5f);
  d["intensity"] = base64_encode(q.data(), q.size());
}

/// Centre and radius of what is shown: the 2nd..98th percentile box of the map (a few far returns
/// would otherwise push the camera away from everything), or the trajectories' box without a map.
std::pair<Eigen::Vector3d, double> extent(const ViewerInput& in) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  if (in.map && !in.map->empty()) {
    const std::size_t step = std::max<std::size_t>(1, in.map->size() / 20000);
    for (int c = 0; c < 3; ++c) {
      std::vector<float> v;
      for (std::size_t i = 0; i < in.map->size(); i += step) v.push_back(in.map->points[i][c]);
      lo[c] = quantile(v, 0.02);
      hi[c] = quantile(v, 0.98);
    }
  }
  for (const auto& t : in.tracks)
    for (const auto& p : t.positions) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  if (lo.x() > hi.x()) return {Eigen::Vector3d::Zero(), 10.0};
  return {0.5 * (lo + hi), std::max(1.0, 0.5 * (hi - lo).norm())};
}

}  // namespace

fs::path default_three_js_dir() {
  if (const char* env = std::getenv("ARBOR_THREE_JS_DIR"); env && *env) return env;
  return ARBOR_THREE_JS_DIR;
}

std::string script_safe(std::string text) {
  for (std::size_t i = text.find("</"); i != std::string::npos; i = text.find("</", i + 3)) {
    std::string tag = text.substr(i + 2, 6);
    std::transform(tag.begin(), tag.end(), tag.begin(), [](unsigned char c) { return std::tolower(c); });
    if (tag == "script") text.insert(i + 1, "\\");
  }
  return text;
}

std::string viewer_html(const ViewerInput& in) {
  const fs::path three = in.three_dir / "three.min.js";
  const fs::path orbit = in.three_dir / "examples" / "js" / "controls" / "OrbitControls.js";
  std::string three_js, orbit_js;
  if (!read_whole(three, three_js) || !read_whole(orbit, orbit_js))
    return fmt::format(
        "<p class=\"note\" id=\"viewer-note\">No 3D viewer: three.js was not found ({} and {}; Debian "
        "package "
        "libjs-three, or set ARBOR_THREE_JS_DIR).</p>\n<script>document.body.dataset.viewer = "
        "'unavailable';</script>\n",
        html_escape(three.string()), html_escape(orbit.string()));

  const auto [centre, radius] = extent(in);
  nlohmann::json d = {{"radius", radius},
                      {"centre", {centre.x(), centre.y(), centre.z()}},
                      {"tracks", nlohmann::json::array()}};
  if (in.map && !in.map->empty()) embed_map(*in.map, in.max_points, centre, d);
  for (const auto& t : in.tracks) {
    std::vector<float> xyz;
    for (const auto& p : t.positions)
      for (int c = 0; c < 3; ++c) xyz.push_back(static_cast<float>(p[c] - centre[c]));
    d["tracks"].push_back({{"name", t.name},
                           {"color", t.color},
                           {"xyz", base64_encode(xyz.data(), xyz.size() * sizeof(float))}});
  }
  std::string legend;
  for (const auto& t : in.tracks)
    legend += fmt::format("<span class=\"swatch\" style=\"background:{}\"></span>{} ", html_escape(t.color),
                          html_escape(t.name));
  const std::string points_note =
      in.map && !in.map->empty() ? fmt::format("map of <b>{}</b>: {} of {} points", html_escape(in.map_label),
                                               d["count"].get<std::size_t>(), in.map->size())
                                 : std::string("no map in the run directory: trajectories only");
  return fmt::format(
      "<div class=\"viewer-bar\"><label>colour <select id=\"viewer-colour\"><option value=\"height\">height"
      "</option><option value=\"intensity\"{}>intensity</option></select></label> {} &middot; {}"
      "&middot; drag: orbit, right-drag: pan, wheel: zoom</div>\n"
      "<div id=\"viewer\"></div><p class=\"note\" id=\"viewer-note\"></p>\n"
      "<script>window.ARBOR_VIEWER = "
      "{};</script>\n<script>{}</script>\n<script>{}</script>\n<script>{}</script>\n",
      in.map && in.map->has_intensity() ? "" : " disabled", points_note, legend, script_safe(d.dump()),
      script_safe(three_js), script_safe(orbit_js), kViewerScript);
}

}  // namespace arbor::report
