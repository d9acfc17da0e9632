#include "model/MultiHeadAttention.hpp"

#include <cmath>

namespace lcpr {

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
  torch::Tensor out = torch::matmul(score, v);                             // B x heads x L x d_head
  out = out.transpose(1, 2).contiguous().view({batch, length, d_model});  // concat the heads
  return w_concat->forward(out);
}

}  // namespace lcpr
