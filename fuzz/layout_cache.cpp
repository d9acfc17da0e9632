// libFuzzer target: the layout cache reader (LayoutCache::fromJsonText, the file --layout measured
// keeps its timings in) on arbitrary bytes, with the inference layouts' names as its candidates; a
// parsed file must write and read back equal.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/Error.hpp"
#include "data/LayoutCache.hpp"
#include "model/InferenceLayout.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const lcpr::LayoutCacheKind kind{
      "inference-layouts.json", "inference layout",
      [](const std::string& n) { return lcpr::InferenceLayout::candidateNamed(n) != nullptr; }};
  try {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const lcpr::LayoutCache c = lcpr::LayoutCache::fromJsonText(text, "fuzz.layouts.json", kind);
    const lcpr::LayoutCache back = lcpr::LayoutCache::fromJsonText(c.toJsonText(), "round trip", kind);
    if (back.toJsonText() != c.toJsonText() || back.entries.size() != c.entries.size()) __builtin_trap();
  } catch (const lcpr::Error&) {
  }
  return 0;
}
