#pragma once
// The panoramic concatenation of the six cameras (LCPR_SPEC.md "Fusion" step 1 and 5), done on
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

}  // namespace lcpr
