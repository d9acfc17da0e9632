// libFuzzer target: the .npy reader (parseNpy) on arbitrary bytes.
#include <cstdint>

#include "core/Error.hpp"
#include "data/NpyArray.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const lcpr::NpyArray a = lcpr::parseNpy(data, size, "fuzz.npy");
    (void)a.toFloat64();
  } catch (const lcpr::Error&) {
  }
  return 0;
}
