// `arbor sensor fit`: a sensor file for a LiDAR that has no preset, estimated from its own scans.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "arbor/frontend/sensor_fit.hpp"
#include "arbor/io/sensor_yaml.hpp"
#include "commands.hpp"
#include "scan_input.hpp"

namespace arbor::cli {
namespace {

struct FitOptions {
  std::string input, topic, out;
  std::size_t scans = 20;
};

int run_fit(const FitOptions& o) {
  const auto source = open_scan_input(o.input, o.topic);
  std::vector<PointCloud> scans;
  for (std::size_t i = 0; i < std::min(o.scans, source->size()); ++i) scans.push_back(source->read(i));
  const frontend::SensorFit fit = frontend::fit_sensor(scans);
  const frontend::SensorConfig& s = fit.sensor;
  std::cout << fmt::format("{}: {} scans, {} points (1 m and farther)\n", o.input, fit.scans, fit.points);
  std::cout << fmt::format("beams: {} ({}), elevation {:.3f} .. {:.3f} deg\n", s.rows(),
                           fit.has_ring ? "one per ring, each its points' median elevation"
                                        : "no ring channel: the peaks of the points' elevations",
                           s.elevation_deg.front(), s.elevation_deg.back());
  if (fit.beams_placed > 0)
    std::cout << fmt::format("  {} of them had no point: placed by their neighbours' spacing\n",
                             fit.beams_placed);
  std::cout << fmt::format("columns: {} (360 deg over the median azimuth step between a beam's returns)\n",
                           s.columns);
  std::cout << fmt::format(
      "rate: {:.1f} Hz{}\n", s.rate_hz,
      fit.rate_from_stamps ? " (from the stamps)" : " (assumed: the stamps do not tell)");
  std::cout << fmt::format(
      "mount height: {:.2f} m{}\n", s.mount_height_m,
      fit.height_from_ground ? " (the ground under the sensor)" : " (assumed: no ground found)");
  std::cout << fmt::format("per-point times: {}; ground rows: {} (the beams at or below -3 deg)\n",
                           fit.has_time ? "yes" : "no (deskewed from the azimuths by the dense front end)",
                           s.ground_rows);
  std::cout << fmt::format(
      "fit: a point's elevation is {:.2f} beam spacings from its beam (median); {:.1f} % "
      "within 0.3\n",
      fit.median_offset, 100.0 * fit.within_fraction);
  if (fit.within_fraction < 0.8)
    std::cout
        << "a poor fit: these scans do not lie on the beams of a spinning LiDAR (solid-state, "
           "non-repetitive or merged clouds?); run them with --frontend dense, which needs no beam table\n";
  if (!o.out.empty()) {
    frontend::SensorConfig named = s;
    named.name = std::filesystem::path(o.out).stem().string();
    io::write_sensor_config(o.out, named);
    std::cout << "-> " << o.out << " (use it with --sensor " << o.out << ")\n";
  }
  return 0;
}

}  // namespace

Runner register_sensor(CLI::App& app) {
  CLI::App* sensor = app.add_subcommand("sensor", "Sensor descriptions: fit one to a recording's scans");
  sensor->require_subcommand(1);
  auto o = std::make_shared<FitOptions>();
  CLI::App* fit = sensor->add_subcommand(
      "fit", "Estimate a LiDAR's beams, columns, rate and mount height from the first scans of a recording");
  fit->add_option("input", o->input, "Scan directory or bag")->required();
  fit->add_option("--topic", o->topic, "PointCloud2 topic of a bag");
  fit->add_option("--scans", o->scans, "Fit to the first N scans")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  fit->add_option("--out", o->out, "Write the sensor file (YAML, see config/sensors/) here");
  return [o] { return run_fit(*o); };
}

}  // namespace arbor::cli
