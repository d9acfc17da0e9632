#include "model/NetVLADLoupe.hpp"

#include <cmath>

namespace lcpr {

namespace {

torch::Tensor l2Normalize(const torch::Tensor& x, int64_t dim) {
  namespace F = torch::nn::functional;
  return F::normalize(x, F::NormalizeFuncOptions().p(2).dim(dim));
}

}  // namespace

NetVLADLoupeImpl::NetVLADLoupeImpl(int64_t feature_size, int64_t cluster_size, int64_t output_dim)
    : feature_size_(feature_size), cluster_size_(cluster_size) {
  // The reference's initialisation: randn / sqrt(feature_size) for all three.
  const double s = 1.0 / std::sqrt(double(feature_size));
  cluster_weights = register_parameter("cluster_weights", torch::randn({feature_size, cluster_size}) * s);
  cluster_weights2 =
      register_parameter("cluster_weights2", torch::randn({1, feature_size, cluster_size}) * s);
  hidden1_weights =
      register_parameter("hidden1_weights", torch::randn({cluster_size * feature_size, output_dim}) * s);
  bn1 = register_module("bn1", torch::nn::BatchNorm1d(cluster_size));
  bn2 = register_module("bn2", torch::nn::BatchNorm1d(output_dim));
  context_gating = register_module("context_gating", GatingContext(output_dim));
}

void NetVLADLoupeImpl::foldBatchNorm(bool on) {
  folded_clusters_ = on ? FoldedMatmul::fold(cluster_weights, bn1) : FoldedMatmul{};
  context_gating->foldBatchNorm(on);
}

torch::Tensor NetVLADLoupeImpl::forward(const torch::Tensor& x) {
  const int64_t batch = x.size(0), samples = x.size(2);
  const torch::Tensor features = x.transpose(1, 2).contiguous();  // B x S x F
  // x @ cluster_weights (B x S x K), batch norm over all B * S rows, then softmax over clusters.
  torch::Tensor activation;
  if (folded_clusters_.defined() && !is_training() && !torch::GradMode::is_enabled()) {
    activation = folded_clusters_.forward(features.view({-1, feature_size_}));
  } else {
    activation = bn1->forward(torch::matmul(features, cluster_weights).view({-1, cluster_size_}));
  }
  activation = activation.view({batch, samples, cluster_size_});
  activation = torch::softmax(activation, -1);
  const torch::Tensor a = activation.sum(-2, true) * cluster_weights2;                       // B x F x K
  torch::Tensor vlad = torch::matmul(activation.transpose(2, 1), features).transpose(2, 1);  // B x F x K
  vlad = l2Normalize(vlad - a, 1);  // intra-normalisation over the feature axis
  vlad = l2Normalize(vlad.reshape({batch, cluster_size_ * feature_size_}), 1);
  vlad = torch::matmul(vlad, hidden1_weights);  // B x D (bn2 is not applied, as in the reference)
  return context_gating->forward(vlad);
}

}  // namespace lcpr
