#pragma once
// The reference's parity fixtures (../shared/parity, README.md there): deterministic weights from
// init_plan.tsv and the random-input cases of cases.json. Torch test support, in its own library
// (lcpr_testsupport_model) so torch-free test executables do not compile LibTorch.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "model/InputBatch.hpp"

namespace lcpr::test {

/// One random-input case of cases.json.
struct ParityCase {
  std::string name;
  int64_t weight_seed = 0;
  int64_t input_seed = 0;
  std::vector<int64_t> image_shape;  ///< B x 6 x 3 x H x W
  std::vector<int64_t> lidar_shape;  ///< B x 1 x h x w
  torch::Tensor descriptor;          ///< B x 256 float32, the reference's output
};

/// Every case of ../shared/parity/cases.json, in file order.
std::vector<ParityCase> loadParityCases();

/// The weights of the parity runs: torch::manual_seed(seed), then every row of init_plan.tsv in
/// file order draws randn(shape) * scale + offset (or rand), assigned to the state-dict entry of
/// that key; `skip` rows (num_batches_tracked) are set to 0. Throws std::runtime_error if a key is
/// missing from the module, has another shape, or the module has keys the plan lacks.
void makeParityWeights(torch::nn::Module& module, int64_t seed);

/// The case's inputs: torch::manual_seed(input_seed), images = randn(image_shape), then
/// lidar = randn(lidar_shape).
struct ParityInputs {
  torch::Tensor images;
  torch::Tensor lidar;
};
ParityInputs makeParityInputs(const ParityCase& c);

/// The real keyframe's preprocessed inputs shipped with the fixtures: images_6x256x704x3.u8
/// (six RGB HWC images, camera order) and range_image_32x1056.f32, as raw arrays.
struct ParitySampleFiles {
  std::vector<std::uint8_t> images;  ///< 6 x 256 x 704 x 3
  std::vector<float> range;          ///< 32 x 1056
  torch::Tensor descriptor;          ///< 1 x 256, real_sample.json "descriptor"
  int64_t weight_seed = 0;           ///< real_sample.json "weight_seed"
};
ParitySampleFiles loadParitySample();

/// The sample's six images and range image as the network's input batch (batch 1, normalised as
/// InputBatch::fromFrame does).
InputBatch paritySampleBatch(const ParitySampleFiles& s, bool channels_last = false);

/// The smallest row-wise cosine of two B x D matrices (in float64).
double minRowCosine(const torch::Tensor& a, const torch::Tensor& b);

/// A reduced-precision descriptor `d` against the float32 `reference`: prints "[label] what: min
/// cosine to the float32 reference ..., max abs difference ...", expects the smallest row cosine
/// to be at least `min_cosine`, and returns it.
double expectCosineToReference(const char* label, const std::string& what, const torch::Tensor& d,
                               const torch::Tensor& reference, double min_cosine);

/// The largest |a - b| over the elements of two tensors of one shape.
float maxAbsDiff(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace lcpr::test
