// libFuzzer target: the pcd reader (see fuzz_readers.hpp) on arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return arbor::fuzz::run_file_reader("pcd", data, size);
}
