#include "model/MultiHeadAttention.hpp"

#include <cmath>

namespace lcpr {

namespace {

/// y = W x + b per column: x N x in x 1 x L (any layout oneDNN takes), weight out x in x 1 x 1.
torch::Tensor conv1x1(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  return at::mkldnn_convolution(x, weight, bias, {0, 0}, {1, 1}, {1, 1}, 1);
}

}  // namespace

MultiHeadAttentionImpl::MultiHeadAttentionImpl(int64_t d_model, int64_t num_heads) : num_heads_(num_heads) {
  TORCH_CHECK(d_model % num_heads == 0, "d_model ", d_model, " is not a multiple of ", num_heads, " heads");
  w_q = register_module("w_q", torch::nn::Linear(d_model, d_model));
  w_k = register_module("w_k", torch::nn::Linear(d_model, d_model));
  w_v = register_module("w_v", torch::nn::Linear(d_model, d_model));
  w_concat = register_module("w_concat", torch::nn::Linear(d_model, d_model));
}

torch::Tensor MultiHeadAttentionImpl::splitHeads(const torch::Tensor& t) const {
  const int64_t batch = t.size(0), length = t.size(1), d_model = t.size(2);
  return t.view({batch, length, num_heads_, d_model / num_heads_}).transpose(1, 2);
}

torch::Tensor MultiHeadAttentionImpl::forward(const torch::Tensor& x) {
  const int64_t batch = x.size(0), length = x.size(1), d_model = x.size(2);
  const torch::Tensor q = splitHeads(w_q->forward(x));
  const torch::Tensor k = splitHeads(w_k->forward(x));
  const torch::Tensor v = splitHeads(w_v->forward(x));
  const double scale = std::sqrt(static_cast<double>(d_model / num_heads_));
  // The reference divides the scores after the product (not q before it): same rounding here.
  torch::Tensor score = torch::matmul(q, k.transpose(2, 3)).div_(scale);
  score = torch::softmax(score, -1);
  torch::Tensor out = torch::matmul(score, v);                            // B x heads x L x d_head
  out = out.transpose(1, 2).contiguous().view({batch, length, d_model});  // concat the heads
  return w_concat->forward(out);
}

torch::Tensor MultiHeadAttentionImpl::forwardChannelMajor(const torch::Tensor& x) {
  const int64_t batch = x.size(0), d_model = x.size(1), length = x.size(2);
  const int64_t d_head = d_model / num_heads_;
  const auto as1x1 = [&](const torch::nn::Linear& l) { return l->weight.view({d_model, d_model, 1, 1}); };
  const torch::Tensor x4 = x.contiguous().view({batch, d_model, 1, length});
  const torch::Tensor q = conv1x1(x4, as1x1(w_q), w_q->bias);  // B x C x 1 x L: per head d_head x L
  const torch::Tensor k = conv1x1(x4, as1x1(w_k), w_k->bias);
  const torch::Tensor v = conv1x1(x4, as1x1(w_v), w_v->bias);
  torch::Tensor heads = torch::empty({batch, d_model, 1, length}, x.options());
  const double scale = std::sqrt(static_cast<double>(d_head));
  for (int64_t b = 0; b < batch; ++b) {
    for (int64_t h = 0; h < num_heads_; ++h) {
      const auto rows = [&](const torch::Tensor& t) {
        return t[b].narrow(0, h * d_head, d_head).view({d_head, length});
      };
      // Queries as a channels-last 1 x d x 1 x L map (memory L x d), keys as L output channels:
      // the product is channels-last 1 x L_k x 1 x L_q, i.e. the score matrix L_q x L_k in memory.
      const torch::Tensor q_map = rows(q).t().contiguous().view({1, 1, length, d_head}).permute({0, 3, 1, 2});
      const torch::Tensor k_weight = rows(k).t().contiguous().view({length, d_head, 1, 1});
      torch::Tensor score = conv1x1(q_map, k_weight, {}).permute({0, 2, 3, 1});  // 1 x 1 x L_q x L_k
      score = torch::softmax(score.div_(scale), -1);
      // Values as d output channels over the L_k channels of the (channels-last) probabilities.
      const torch::Tensor v_weight = rows(v).view({d_head, length, 1, 1});
      heads[b].narrow(0, h * d_head, d_head).copy_(conv1x1(score.permute({0, 3, 1, 2}), v_weight, {})[0]);
    }
  }
  return conv1x1(heads, as1x1(w_concat), w_concat->bias).view({batch, d_model, length});
}

}  // namespace lcpr
