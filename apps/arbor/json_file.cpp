#include "json_file.hpp"

#include <fstream>
#include <system_error>

#include "arbor/io/atomic_file.hpp"

namespace arbor::cli {

void write_text_file(const std::filesystem::path& file, const std::string& text) {
  io::write_file_atomically(file, text);
}

void write_json_file(const std::filesystem::path& file, const nlohmann::json& value) {
  write_text_file(file, value.dump(2) + "\n");
}

}  // namespace arbor::cli
