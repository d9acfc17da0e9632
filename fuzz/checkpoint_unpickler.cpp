// libFuzzer target: our unpickler on arbitrary bytes (one pickle, storages served from memory).
// Anything but an lcpr::Error escaping, a crash, a leak or a sanitizer report is a finding.
#include <ATen/ATen.h>

#include <cstddef>
#include <cstdint>

#include "checkpoint/Unpickler.hpp"
#include "core/Error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lcpr::UnpickleLimits limits;  // smaller than the defaults, so that each input runs fast
  limits.max_objects = 1 << 16;
  limits.max_stack = 1 << 16;
  limits.max_memo = 1 << 16;
  limits.max_tree_values = 1 << 18;
  try {
    lcpr::Unpickler u(data, size, "fuzz.pkl", limits);
    u.parse();
    u.build([](const lcpr::Unpickler::StorageRef& ref) {
      // A container bounds storages by the file; here by a constant.
      if (ref.numel > (1 << 16)) throw lcpr::Error("fuzz: storage too large");
      return at::zeros({ref.numel}, at::TensorOptions().dtype(ref.dtype));
    });
  } catch (const lcpr::Error&) {
  }
  return 0;
}
