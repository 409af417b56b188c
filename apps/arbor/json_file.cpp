#include "json_file.hpp"

#include <fstream>
#include <system_error>

#include "arbor/io/error.hpp"

namespace arbor::cli {

void write_text_file(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::path tmp = file;
  tmp += ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw io::FileError(file, "", "cannot open for writing");
    out << text;
    if (!out) {
      out.close();
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw io::FileError(file, "", "write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) throw io::FileError(file, "", "cannot rename from " + tmp.string() + ": " + ec.message());
}

void write_json_file(const std::filesystem::path& file, const nlohmann::json& value) {
  write_text_file(file, value.dump(2) + "\n");
}

}  // namespace arbor::cli
