// libFuzzer target: the int8 calibration reader (Int8Calibration::fromJsonText, what `lcpr
// calibrate` writes and --calibration reads) on arbitrary bytes; a parsed file must write and
// read back equal.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/Error.hpp"
#include "runtime/Int8Calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const lcpr::Int8Calibration c = lcpr::Int8Calibration::fromJsonText(text, "fuzz.calibration.json");
    const lcpr::Int8Calibration back = lcpr::Int8Calibration::fromJsonText(c.toJsonText(), "round trip");
    if (back.toJsonText() != c.toJsonText() || back.ranges.size() != c.ranges.size()) __builtin_trap();
  } catch (const lcpr::Error&) {
  }
  return 0;
}
