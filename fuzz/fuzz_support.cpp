#include "fuzz_support.hpp"

#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <system_error>

#include "arbor/io/error.hpp"
#include "fuzz_readers.hpp"

namespace arbor::fuzz {
namespace {

// One directory per process: libFuzzer's -jobs/-fork run several processes side by side.
class ProcessDir {
 public:
  ProcessDir() : dir_(std::filesystem::temp_directory_path() / ("arbor-fuzz-" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
  }
  ~ProcessDir() {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  ProcessDir(const ProcessDir&) = delete;
  ProcessDir& operator=(const ProcessDir&) = delete;
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

}  // namespace

std::filesystem::path write_input(const std::uint8_t* data, std::size_t size, const std::string& file_name) {
  static const ProcessDir dir;
  const std::filesystem::path file = dir.path() / file_name;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    throw std::runtime_error("fuzz harness: cannot write " + file.string());  // not the reader's fault
  }
  return file;
}

int run_one(const std::uint8_t* data, std::size_t size, const std::string& file_name,
            const std::function<void(const std::filesystem::path&)>& read) {
  const std::filesystem::path file = write_input(data, size, file_name);
  try {
    read(file);
  } catch (const io::IoError&) {
    // A typed rejection of bad input is the documented outcome.
  }
  return 0;
}

int run_file_reader(const std::string& reader, const std::uint8_t* data, std::size_t size) {
  return run_one(data, size, input_file_name(reader),
                 [&reader](const std::filesystem::path& file) { read_with(reader, file); });
}

}  // namespace arbor::fuzz
