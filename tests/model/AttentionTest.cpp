// MultiHeadAttention against the reference's formula, softmax(Q K^T / sqrt(d_head)) V computed in
// the reference's order (the scores divided after the product): bit for bit in the forward and in
// every gradient, at head sizes whose sqrt is a power of two (the queries scaled instead) and at
// others (the scores divided, as the reference).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <vector>

#include "model/MultiHeadAttention.hpp"

namespace lcpr {
namespace {

torch::Tensor referenceAttention(MultiHeadAttentionImpl& m, const torch::Tensor& x, int64_t heads) {
  const int64_t batch = x.size(0), length = x.size(1), d_model = x.size(2), d_head = d_model / heads;
  const auto split = [&](const torch::Tensor& t) {
    return t.view({batch, length, heads, d_head}).transpose(1, 2);
  };
  const torch::Tensor q = split(m.w_q->forward(x)), k = split(m.w_k->forward(x)),
                      v = split(m.w_v->forward(x));
  torch::Tensor score = torch::matmul(q, k.transpose(2, 3)).div_(std::sqrt(static_cast<double>(d_head)));
  torch::Tensor out = torch::matmul(torch::softmax(score, -1), v);
  return m.w_concat->forward(out.transpose(1, 2).contiguous().view({batch, length, d_model}));
}

TEST(Attention, SameBitsAsTheReferenceOrderForwardAndBackward) {
  // d_head 16 and 64 (sqrt 4 and 8: the queries scaled), 32 and 128 (the scores divided): the
  // fusion blocks' 64, 128, 256 and 512 channels over 4 heads.
  for (const int64_t d_model : {64, 128, 256, 512}) {
    torch::manual_seed(d_model);
    MultiHeadAttention m(d_model, 4);
    const torch::Tensor x0 = torch::randn({2, 72, d_model});
    {
      // The process's first products can round differently from every later one (LibTorch's
      // first call, whichever order computes it): one untimed forward first.
      const torch::NoGradGuard no_grad;
      m->forward(x0);
    }
    const torch::Tensor x = x0.clone().requires_grad_(true), x_ref = x0.clone().requires_grad_(true);
    const torch::Tensor y = m->forward(x);
    const torch::Tensor grad_out = torch::randn_like(y);
    const std::vector<torch::Tensor> params = m->parameters();
    std::vector<torch::Tensor> inputs = params;
    inputs.push_back(x);
    const auto grads = torch::autograd::grad({y}, inputs, {grad_out});
    const torch::Tensor y_ref = referenceAttention(*m, x_ref, 4);
    inputs = params;
    inputs.push_back(x_ref);
    const auto grads_ref = torch::autograd::grad({y_ref}, inputs, {grad_out});
    EXPECT_TRUE(torch::equal(y, y_ref))
        << d_model << ": max difference " << (y - y_ref).abs().max().item<float>();
    ASSERT_EQ(grads.size(), grads_ref.size());
    for (std::size_t i = 0; i < grads.size(); ++i)
      EXPECT_TRUE(torch::equal(grads[i], grads_ref[i]))
          << d_model << ", gradient " << i << ": max difference "
          << (grads[i] - grads_ref[i]).abs().max().item<float>();
  }
}

// The training path through oneDNN convolutions (MultiHeadAttention::forwardChannelMajorTrainable)
// on channel-major tokens: the forward and every gradient within float rounding of the reference's
// order, at the four fusion blocks' widths (queries scaled and scores divided).
TEST(Attention, ConvolutionTrainingPathFollowsTheReferenceForwardAndBackward) {
  for (const int64_t d_model : {64, 128, 256, 512}) {
    torch::manual_seed(d_model + 1);
    MultiHeadAttention m(d_model, 4);
    const torch::Tensor x0 = torch::randn({3, d_model, 70});  // B x C x L, as the fusion blocks join
    const torch::Tensor x = x0.clone().requires_grad_(true), x_ref = x0.clone().requires_grad_(true);
    const torch::Tensor y = m->forwardChannelMajorTrainable(x);  // B x C x L
    const torch::Tensor grad_out = torch::randn_like(y);
    const std::vector<torch::Tensor> params = m->parameters();
    std::vector<torch::Tensor> inputs = params;
    inputs.push_back(x);
    const auto grads = torch::autograd::grad({y}, inputs, {grad_out});
    const torch::Tensor y_ref = referenceAttention(*m, x_ref.transpose(1, 2), 4).transpose(1, 2);
    inputs = params;
    inputs.push_back(x_ref);
    const auto grads_ref = torch::autograd::grad({y_ref}, inputs, {grad_out});
    ASSERT_EQ(y.sizes(), y_ref.sizes());
    EXPECT_LT((y - y_ref).abs().max().item<double>() / y_ref.abs().max().item<double>(), 1e-5) << d_model;
    ASSERT_EQ(grads.size(), grads_ref.size());
    for (std::size_t i = 0; i < grads.size(); ++i) {
      // w_k's bias has a zero gradient in exact arithmetic (the softmax cancels it): rounding only.
      // Measured against w_k's weight gradient there.
      const bool key_bias = i < params.size() && params[i].is_same(m->w_k->bias);
      const torch::Tensor& scale = key_bias ? grads_ref[i - 1] : grads_ref[i];
      EXPECT_LT((grads[i] - grads_ref[i]).abs().max().item<double>() / scale.abs().max().item<double>(), 1e-4)
          << d_model << ", gradient " << i;
    }
  }
}

}  // namespace
}  // namespace lcpr
