// libFuzzer target: the inference-layout cache reader (LayoutCache::fromJsonText, the file
// --layout measured keeps its timings in) on arbitrary bytes; a parsed file must write and read
// back equal.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/Error.hpp"
#include "runtime/LayoutCache.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const lcpr::LayoutCache c = lcpr::LayoutCache::fromJsonText(text, "fuzz.layouts.json");
    const lcpr::LayoutCache back = lcpr::LayoutCache::fromJsonText(c.toJsonText(), "round trip");
    if (back.toJsonText() != c.toJsonText() || back.entries.size() != c.entries.size()) __builtin_trap();
  } catch (const lcpr::Error&) {
  }
  return 0;
}
