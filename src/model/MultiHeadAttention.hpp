#pragma once
#include <torch/torch.h>

#include <vector>

namespace lcpr {

/// The reference's self-attention (not torch::nn::MultiheadAttention, whose weights are packed
/// and named differently): separate Linear layers with bias w_q, w_k, w_v, w_concat;
/// softmax(Q K^T / sqrt(d_head)) V per head; no mask, no dropout.
struct MultiHeadAttentionImpl : torch::nn::Module {
  MultiHeadAttentionImpl(int64_t d_model, int64_t num_heads);

  /// Self-attention. x: B x L x d_model float32 -> B x L x d_model.
  torch::Tensor forward(const torch::Tensor& x);

  /// The same on channel-major tokens, for inference (no gradients): x B x d_model x L (the
  /// layout of the concatenated VertConv outputs) -> B x d_model x L = forward(x^T)^T.
  /// Every product runs as a oneDNN 1x1 convolution (OpenBLAS, LibTorch's matmul here, picks
  /// AVX2 kernels on this CPU and is slow for d_head = 16); within float rounding of forward.
  /// x may be float32 or the type given to setInferenceType (bfloat16: the products run in
  /// bfloat16 with float32 accumulation, the result is bfloat16).
  torch::Tensor forwardChannelMajor(const torch::Tensor& x);

  /// The same as forwardChannelMajor for training (float32, gradients through every product):
  /// the products run as oneDNN 1x1 convolutions, forward and backward, instead of LibTorch's
  /// matrix products (OpenBLAS); within float rounding of forward, not the same bits.
  torch::Tensor forwardChannelMajorTrainable(const torch::Tensor& x);

  /// Keeps copies of the four projections' weights in `type` for forwardChannelMajor on inputs of
  /// that type (float32: drops them). Call again after changing weights.
  void setInferenceType(torch::ScalarType type);

  torch::nn::Linear w_q{nullptr}, w_k{nullptr}, w_v{nullptr}, w_concat{nullptr};

 private:
  /// B x L x d_model -> B x heads x L x d_head.
  torch::Tensor splitHeads(const torch::Tensor& t) const;
  int64_t num_heads_ = 4;
  /// w_q, w_k, w_v, w_concat weight (d x d x 1 x 1) and bias in the inference type; empty for float32.
  std::vector<torch::Tensor> typed_weights_, typed_biases_;
};
TORCH_MODULE(MultiHeadAttention);

}  // namespace lcpr
