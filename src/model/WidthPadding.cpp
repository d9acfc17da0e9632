#include "model/WidthPadding.hpp"

namespace lcpr {

torch::Tensor padWidthCircular(const torch::Tensor& x, int64_t pad) {
  const int64_t axis = x.dim() - 1;
  const int64_t width = x.size(axis);
  TORCH_CHECK(pad >= 0 && pad <= width, "circular padding of ", pad, " columns exceeds the width ", width);
  if (pad == 0) return x;
  return torch::cat({x.narrow(axis, width - pad, pad), x, x.narrow(axis, 0, pad)}, axis);
}

}  // namespace lcpr
