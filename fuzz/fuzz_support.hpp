#pragma once
// What every libFuzzer target does with its input: write it to a file in a directory of its own
// process (the readers take paths), call the reader, and accept only typed io errors. Any other
// exception escapes LLVMFuzzerTestOneInput and aborts, which libFuzzer reports as a finding.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace arbor::fuzz {

/// Writes the input to <temp>/arbor-fuzz-<pid>/<file_name> (removed when the process exits).
std::filesystem::path write_input(const std::uint8_t* data, std::size_t size, const std::string& file_name);

/// write_input, then `read(path)`; returns 0 when it succeeds or throws an io::IoError.
int run_one(const std::uint8_t* data, std::size_t size, const std::string& file_name,
            const std::function<void(const std::filesystem::path&)>& read);

/// run_one with read_with(reader) of fuzz_readers.hpp.
int run_file_reader(const std::string& reader, const std::uint8_t* data, std::size_t size);

}  // namespace arbor::fuzz
