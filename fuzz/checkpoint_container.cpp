// libFuzzer target: a whole checkpoint file (zip or legacy container, its pickles and storages)
// on arbitrary bytes. Anything but an lcpr::Error escaping, a crash, a leak or a sanitizer report
// is a finding.
#include <cstddef>
#include <cstdint>

#include "checkpoint/CheckpointReader.hpp"
#include "core/Error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lcpr::UnpickleLimits limits;
  limits.max_objects = 1 << 16;
  limits.max_stack = 1 << 16;
  limits.max_memo = 1 << 16;
  limits.max_tree_values = 1 << 18;
  try {
    lcpr::CheckpointReader::parse(data, size, "fuzz.pth", limits);
  } catch (const lcpr::Error&) {
  }
  return 0;
}
