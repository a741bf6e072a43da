// libFuzzer entry point of the loader fuzz target (tests/fuzz/fuzz_loaders.hpp); built with clang++
// -fsanitize=fuzzer,address,undefined by tests/fuzz/run_libfuzzer.cmake.
#include "fuzz_loaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return lans_fuzz::run_one(data, size);
}
