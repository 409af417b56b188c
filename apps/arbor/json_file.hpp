#pragma once
// Writing result files so that a failure never leaves a half-written file in place.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace arbor::cli {

/// Writes `text` to `file` through a temporary file and a rename; throws io::FileError.
void write_text_file(const std::filesystem::path& file, const std::string& text);
/// Writes `value` (indented) to `file` the same way.
void write_json_file(const std::filesystem::path& file, const nlohmann::json& value);

}  // namespace arbor::cli
