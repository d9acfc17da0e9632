#include "model/MultiHeadAttention.hpp"

#include <cmath>
#include <optional>
#include <vector>

namespace lcpr {

namespace {

/// 1 / sqrt(d_head) where sqrt(d_head) is a power of two (d_head 4, 16, 64, 256, ...), else none.
/// Scaling by a power of two is exact in binary floating point, so (q / s) k^T and (q k^T) / s
/// are the same bits (short of subnormals): the queries (L x d_head) can be scaled instead of the
/// scores (L x L, the reference's order) at 1 / L of the memory traffic, in the forward and in
/// the backward pass.
std::optional<double> exactQueryScale(int64_t d_head) {
  int exponent = 0;
  const double scale = std::sqrt(static_cast<double>(d_head));
  if (std::frexp(scale, &exponent) != 0.5) return std::nullopt;
  return 1.0 / scale;
}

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
  const int64_t d_head = d_model / num_heads_;
  // The reference divides the scores after the product; the same bits where that scale is exact.
  const std::optional<double> query_scale = exactQueryScale(d_head);
  torch::Tensor score =
      query_scale ? torch::matmul(q * *query_scale, k.transpose(2, 3))
                  : torch::matmul(q, k.transpose(2, 3)).div_(std::sqrt(static_cast<double>(d_head)));
  score = torch::softmax(score, -1);
  torch::Tensor out = torch::matmul(score, v);                            // B x heads x L x d_head
  out = out.transpose(1, 2).contiguous().view({batch, length, d_model});  // concat the heads
  return w_concat->forward(out);
}

torch::Tensor MultiHeadAttentionImpl::forwardChannelMajorTrainable(const torch::Tensor& x) {
  const int64_t batch = x.size(0), d_model = x.size(1), length = x.size(2);
  const int64_t d_head = d_model / num_heads_;
  const auto projection = [&](const torch::nn::Linear& l, const torch::Tensor& in) {
    return conv1x1(in, l->weight.view({d_model, d_model, 1, 1}), l->bias);
  };
  // Channels-last, so that each product writes its result token-major: the scores L_q x (heads
  // L_k), the softmax's rows contiguous; the heads' outputs L x d_model.
  const torch::Tensor x4 = x.reshape({batch, d_model, 1, length}).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor q = projection(w_q, x4), k = projection(w_k, x4), v = projection(w_v, x4);
  const double scale = std::sqrt(static_cast<double>(d_head));
  const std::optional<double> query_scale = exactQueryScale(d_head);
  std::vector<torch::Tensor> heads;
  heads.reserve(static_cast<size_t>(batch));
  for (int64_t b = 0; b < batch; ++b) {
    torch::Tensor q_map = q.narrow(0, b, 1);  // 1 x d_model x 1 x L_q, channels-last
    if (query_scale) q_map = q_map * *query_scale;
    // Keys as heads x L_k output channels of d_head inputs each (a grouped 1x1 convolution).
    const torch::Tensor k_weight =
        k[b].view({num_heads_, d_head, length}).transpose(1, 2).reshape({num_heads_ * length, d_head, 1, 1});
    torch::Tensor score = at::mkldnn_convolution(q_map, k_weight, {}, {0, 0}, {1, 1}, {1, 1}, num_heads_);
    score = score.permute({0, 2, 3, 1}).reshape({length, num_heads_, length});  // L_q x heads x L_k
    score = torch::softmax(query_scale ? score : score / scale, -1);
    // Values as heads x d_head output channels over each head's L_k probabilities.
    const torch::Tensor p_map = score.view({1, 1, length, num_heads_ * length}).permute({0, 3, 1, 2});
    const torch::Tensor v_weight = v[b].reshape({d_model, length, 1, 1});
    heads.push_back(at::mkldnn_convolution(p_map, v_weight, {}, {0, 0}, {1, 1}, {1, 1}, num_heads_));
  }
  return projection(w_concat, torch::cat(heads, 0)).view({batch, d_model, length});
}

void MultiHeadAttentionImpl::setInferenceType(torch::ScalarType type) {
  typed_weights_.clear();
  typed_biases_.clear();
  if (type == torch::kFloat32) return;
  torch::NoGradGuard no_grad;
  for (const torch::nn::Linear& l : {w_q, w_k, w_v, w_concat}) {
    typed_weights_.push_back(l->weight.view({l->weight.size(0), l->weight.size(1), 1, 1}).to(type));
    typed_biases_.push_back(l->bias.to(type));
  }
}

torch::Tensor MultiHeadAttentionImpl::forwardChannelMajor(const torch::Tensor& x) {
  const int64_t batch = x.size(0), d_model = x.size(1), length = x.size(2);
  const int64_t d_head = d_model / num_heads_;
  const bool typed = x.scalar_type() != torch::kFloat32;
  TORCH_CHECK(!typed || (!typed_weights_.empty() && typed_weights_[0].scalar_type() == x.scalar_type()),
              "attention input of type ", x.scalar_type(), " without setInferenceType(", x.scalar_type(),
              ")");
  const torch::nn::Linear* linears[] = {&w_q, &w_k, &w_v, &w_concat};
  const auto weight = [&](int i) {
    return typed ? typed_weights_[i] : (*linears[i])->weight.view({d_model, d_model, 1, 1});
  };
  const auto bias = [&](int i) { return typed ? typed_biases_[i] : (*linears[i])->bias; };
  const torch::Tensor x4 = x.contiguous().view({batch, d_model, 1, length});
  const torch::Tensor q = conv1x1(x4, weight(0), bias(0));  // B x C x 1 x L: per head d_head x L
  const torch::Tensor k = conv1x1(x4, weight(1), bias(1));
  const torch::Tensor v = conv1x1(x4, weight(2), bias(2));
  torch::Tensor heads = torch::empty({batch, d_model, 1, length}, x.options());
  const double scale = std::sqrt(static_cast<double>(d_head));
  const std::optional<double> query_scale = exactQueryScale(d_head);
  for (int64_t b = 0; b < batch; ++b) {
    for (int64_t h = 0; h < num_heads_; ++h) {
      const auto rows = [&](const torch::Tensor& t) {
        return t[b].narrow(0, h * d_head, d_head).view({d_head, length});
      };
      // Queries as a channels-last 1 x d x 1 x L map (memory L x d), keys as L output channels:
      // the product is channels-last 1 x L_k x 1 x L_q, i.e. the score matrix L_q x L_k in memory.
      torch::Tensor q_rows = rows(q).t().contiguous();  // L x d_head
      if (query_scale) q_rows.mul_(*query_scale);
      const torch::Tensor q_map = q_rows.view({1, 1, length, d_head}).permute({0, 3, 1, 2});
      const torch::Tensor k_weight = rows(k).t().contiguous().view({length, d_head, 1, 1});
      torch::Tensor score = conv1x1(q_map, k_weight, {}).permute({0, 2, 3, 1});  // 1 x 1 x L_q x L_k
      score = torch::softmax(query_scale ? score : score.div_(scale), -1);
      // Values as d output channels over the L_k channels of the (channels-last) probabilities.
      const torch::Tensor v_weight = rows(v).view({d_head, length, 1, 1});
      heads[b].narrow(0, h * d_head, d_head).copy_(conv1x1(score.permute({0, 3, 1, 2}), v_weight, {})[0]);
    }
  }
  return conv1x1(heads, weight(3), bias(3)).view({batch, d_model, length});
}

}  // namespace lcpr
