// The simulator's LiDAR models and the front end's sensor presets take their beams from the one
// table per sensor in core/beam_tables.hpp, so a simulated scan projects pixel for pixel.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "arbor/core/beam_tables.hpp"
#include "arbor/frontend/sensor_config.hpp"
#include "arbor/sim/lidar_model.hpp"

namespace arbor {
namespace {

std::vector<float> core_table(const std::string& preset) {
  if (preset == "os1-64" || preset == "os1-64-2048") return os1_64_elevation_deg();
  if (preset == "hdl-64e") return hdl_64e_elevation_deg();
  if (preset == "vlp-16") return vlp_16_elevation_deg();
  if (preset == "vlp-32c") return vlp_32c_elevation_deg();
  if (preset == "hdl-32e") return hdl_32e_elevation_deg();
  if (preset == "pandar-xt32") return pandar_xt32_elevation_deg();
  if (preset == "pandar-qt64") return pandar_qt64_elevation_deg();
  if (preset.size() >= 6 && preset.rfind("os", 0) == 0)
    return ouster_uniform_elevation_deg(preset[2] - '0', std::stoi(preset.substr(4)));
  ADD_FAILURE() << "no beam table for preset " << preset;
  return {};
}

TEST(BeamPresets, SimulatorAndFrontEndUseTheSameElevations) {
  const std::vector<std::string> names = sim::lidar_preset_names();
  EXPECT_EQ(names, frontend::sensor_preset_names());
  for (const std::string& name : names) {
    const std::vector<float> table = core_table(name);
    EXPECT_EQ(sim::lidar_preset(name).elevation_deg, table) << name;  // bit for bit
    EXPECT_EQ(frontend::sensor_preset(name).elevation_deg, table) << name;
  }
}

}  // namespace
}  // namespace arbor
