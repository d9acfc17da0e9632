#pragma once
// The panoramic concatenation of the six cameras (docs/PROTOCOL.md "Fusion" step 1 and 5), done on
// the compressed 1-D features so the 2-D maps are never copied.
#include <torch/torch.h>

namespace lcpr {

/// Cameras side by side in camera order: (B * N) x C x W -> B x C x (N * W).
/// Column n * W + w of the result is column w of camera n.
torch::Tensor panoramaFromCameras(const torch::Tensor& per_camera, int64_t num_cameras);

/// Adds a panoramic 1-D feature back to every row of the per-camera maps (the reference's
/// split -> expand along height -> inverse panoramic concat -> add, without materialising the
/// expanded map). features: (B * N) x C x H x W; panorama: B x C x (N * W). Returns features +
/// expanded panorama, in place when autograd records nothing.
torch::Tensor addPanoramaToCameras(torch::Tensor features, const torch::Tensor& panorama,
                                   int64_t num_cameras);

/// A 1-D feature laid out as the channels-last maps it is added to: B x C x W, the channels
/// innermost in memory (strides W * C, 1, C). Broadcast onto a channels-last B x C x H x W map,
/// both operands then step through memory alike, so the add is vectorised (in bfloat16 it was
/// 4-10x slower across the grain: 24 ms a forward at paper size). The same values.
torch::Tensor channelsInnermost(const torch::Tensor& seq);

/// `seq` (B x C x W) as the map (B x C x H x W) it is broadcast onto wants it: channelsInnermost
/// when the map is channels-last with more than one channel, else `seq` itself.
torch::Tensor laidOutFor(const torch::Tensor& seq, const torch::Tensor& map);

}  // namespace lcpr
