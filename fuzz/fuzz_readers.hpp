#pragma once
// The file readers the fuzzers drive, by name. Shared (header only) with the regression test
// tests/io/test_fuzz_regressions.cpp, so a finding is replayed through exactly the code that found it.
#include <algorithm>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "arbor/io/error.hpp"
#include "arbor/io/frontend_yaml.hpp"
#include "arbor/io/g2o.hpp"
#include "arbor/io/gnss.hpp"
#include "arbor/io/kitti_bin.hpp"
#include "arbor/io/kitti_calib.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/scene_yaml.hpp"
#include "arbor/io/sensor_yaml.hpp"
#include "arbor/io/trajectory_io.hpp"

namespace arbor::fuzz {

/// Every file reader of io/ that has a fuzzer (the bag reader is in fuzz_bag_reader.hpp).
inline const std::vector<std::string>& file_reader_names() {
  static const std::vector<std::string> names = {
      "kitti_bin", "pcd",      "ply",  "kitti_trajectory", "tum_trajectory", "times",      "kitti_calib",
      "g2o",       "gnss_csv", "nmea", "frontend_yaml",    "scene_yaml",     "sensor_yaml"};
  return names;
}

/// The file name the input is written to: some readers and callers look at the extension.
inline std::string input_file_name(const std::string& reader) {
  if (reader == "kitti_bin") return "input.bin";
  if (reader == "pcd") return "input.pcd";
  if (reader == "ply") return "input.ply";
  if (reader == "g2o") return "input.g2o";
  if (reader == "gnss_csv") return "input.csv";
  if (reader == "nmea") return "input.nmea";
  if (reader == "bag") return "input.bag";
  if (reader.size() > 5 && reader.compare(reader.size() - 5, 5, "_yaml") == 0) return "input.yaml";
  return "input.txt";
}

/// Where the inputs that once broke `reader` are kept.
inline std::filesystem::path regression_dir(const std::filesystem::path& repo_root,
                                            const std::string& reader) {
  return repo_root / "tests" / "data" / "fuzz_regressions" / reader;
}

/// Reads `file` with reader `name` and drops the result. Typed io errors propagate: the caller
/// accepts those and nothing else.
inline void read_with(const std::string& name, const std::filesystem::path& file) {
  if (name == "kitti_bin") {
    (void)io::read_kitti_bin(file);
  } else if (name == "pcd") {
    (void)io::read_pcd(file);
  } else if (name == "ply") {
    (void)io::read_ply(file);
  } else if (name == "kitti_trajectory") {
    (void)io::detect_trajectory_format(file);
    (void)io::read_kitti_trajectory(file);
  } else if (name == "tum_trajectory") {
    (void)io::read_tum_trajectory(file);
  } else if (name == "times") {
    (void)io::read_times(file);
  } else if (name == "kitti_calib") {
    (void)io::read_kitti_calib_tr(file);
  } else if (name == "g2o") {
    (void)io::read_g2o(file);
  } else if (name == "gnss_csv") {
    (void)io::read_gnss_csv(file);
  } else if (name == "nmea") {
    (void)io::read_nmea_gga(file);
    (void)io::read_gnss_trajectory(file);
  } else if (name == "frontend_yaml") {
    (void)io::read_frontend_config(file);
  } else if (name == "scene_yaml") {
    (void)io::read_scene_config(file);
  } else if (name == "sensor_yaml") {
    (void)io::read_sensor_config(file);
  } else {
    throw std::logic_error("no fuzzed reader named '" + name + "'");
  }
}

/// The inputs to replay for `reader`, sorted: the seed corpus fuzz/corpus/<reader>/ and the saved
/// findings tests/data/fuzz_regressions/<reader>/ under `repo_root` (missing directories give none).
/// "" when `read` succeeds or throws a typed io error (what a reader may do with any bytes);
/// otherwise what went wrong. The regression tests replay kept inputs through it.
template <class Read>
std::string typed_outcome(Read&& read) {
  try {
    read();
  } catch (const io::IoError&) {
    return "";
  } catch (const std::exception& e) {
    return std::string("untyped exception: ") + e.what();
  } catch (...) {
    return "non-std exception";
  }
  return "";
}

inline std::vector<std::filesystem::path> replay_inputs(const std::filesystem::path& repo_root,
                                                        const std::string& reader) {
  std::vector<std::filesystem::path> files;
  for (const auto& dir : {repo_root / "fuzz" / "corpus" / reader, regression_dir(repo_root, reader)}) {
    if (!std::filesystem::is_directory(dir)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.is_regular_file()) files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace arbor::fuzz
