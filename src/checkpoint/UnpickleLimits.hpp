#pragma once
// Bounds on what one pickle may make the unpickler build. Checkpoints come from strangers: a
// forged file must fail with an error, never exhaust memory, the stack or time. The defaults are
// far above any real checkpoint (the LCPR state dict: about 12k objects, depth 4).
#include <cstddef>

namespace lcpr {

struct UnpickleLimits {
  std::size_t max_objects = std::size_t{1} << 23;  ///< objects the opcodes may create (8M)
  std::size_t max_stack = std::size_t{1} << 22;    ///< entries on the pickle stack, marks included
  std::size_t max_memo = std::size_t{1} << 23;     ///< distinct memo slots
  std::size_t max_depth = 256;                     ///< nesting of containers in the result
  std::size_t max_tree_values =
      std::size_t{1} << 24;          ///< values in the result, a shared sub-tree counted each time it appears
  std::size_t max_tensor_dims = 64;  ///< dimensions of one tensor
  std::size_t max_key_bytes = std::size_t{1} << 16;  ///< size of one dict key (tuples of tuples ...)
};

}  // namespace lcpr
