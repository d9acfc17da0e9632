#pragma once
#include <torch/torch.h>

namespace lcpr {

/// Pads the last axis (the panorama's width) circularly: `pad` columns copied from the right end
/// go before column 0 and `pad` columns from the left end after the last one. Works for
/// B x C x W (1-D features) and B x C x H x W. The height axis is left alone (convolutions pad it
/// with zeros themselves). pad must not exceed the width.
torch::Tensor padWidthCircular(const torch::Tensor& x, int64_t pad);

}  // namespace lcpr
