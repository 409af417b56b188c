#pragma once
// Reading the JSON files the CLI writes (summary.json, table1.json, ...).
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace arbor::test {

inline nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

}  // namespace arbor::test
