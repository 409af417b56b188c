// libFuzzer target: the ROS1 bag reader (BagScans, then read(i) of every scan) on arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "fuzz_bag_reader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return arbor::fuzz::run_one(data, size, "input.bag", arbor::fuzz::read_bag);
}
