#include "train/GradientSync.hpp"

#include <map>

namespace lcpr {

StepCounts GradientSync::reduce(const StepCounts& local) {
  const std::size_t n = params_.size();
  if (!dist_.enabled()) {
    if (local.queries > 1) {
      torch::NoGradGuard no_grad;
      for (auto& p : params_)
        if (p.grad().defined()) p.mutable_grad().div_(local.queries);
    }
    return local;
  }
  // Counts, and which parameters have a gradient anywhere, in float64.
  constexpr std::size_t kCounts = 5;
  torch::Tensor meta = torch::zeros({static_cast<int64_t>(kCounts + n)}, torch::kFloat64);
  double* m = meta.data_ptr<double>();
  m[0] = local.queries;
  m[1] = local.loss_sum;
  m[2] = local.failed;
  m[3] = local.nan;
  m[4] = local.stop;
  for (std::size_t i = 0; i < n; ++i) m[kCounts + i] = params_[i].grad().defined() ? 1.0 : 0.0;
  dist_.allreduceSum(meta);
  m = meta.data_ptr<double>();
  const StepCounts total{m[0], m[1], m[2], m[3], m[4]};
  if (total.queries <= 0) return total;

  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> flat;
  for (std::size_t i = 0; i < n; ++i) {
    if (m[kCounts + i] == 0.0) continue;
    const torch::Tensor& g = params_[i].grad();
    flat.push_back(g.defined() ? g.reshape({-1}) : torch::zeros({params_[i].numel()}, params_[i].options()));
  }
  if (flat.empty()) return total;
  torch::Tensor buffer = torch::cat(flat);
  dist_.allreduceSum(buffer);  // waits for completion
  buffer.div_(total.queries);
  int64_t offset = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (m[kCounts + i] == 0.0) continue;
    torch::Tensor& p = params_[i];
    const torch::Tensor slice = buffer.narrow(0, offset, p.numel()).view(p.sizes());
    if (p.grad().defined())
      p.mutable_grad().copy_(slice);
    else
      p.mutable_grad() = slice.clone();
    offset += p.numel();
  }
  return total;
}

void GradientSync::broadcastAll(const std::vector<torch::Tensor>& tensors) {
  if (!dist_.enabled()) return;
  torch::NoGradGuard no_grad;
  // One flat broadcast per dtype (BatchNorm counters are int64).
  std::map<c10::ScalarType, std::vector<torch::Tensor>> by_type;
  for (const auto& t : tensors) by_type[t.scalar_type()].push_back(t);
  for (auto& [type, list] : by_type) {
    std::vector<torch::Tensor> flat;
    for (const auto& t : list) flat.push_back(t.reshape({-1}));
    torch::Tensor buffer = torch::cat(flat);
    dist_.broadcast(buffer, 0);
    int64_t offset = 0;
    for (auto& t : list) {
      t.copy_(buffer.narrow(0, offset, t.numel()).view(t.sizes()));
      offset += t.numel();
    }
  }
}

void GradientSync::broadcastState() {
  std::vector<torch::Tensor> all = params_;
  all.insert(all.end(), buffers_.begin(), buffers_.end());
  broadcastAll(all);
}

void GradientSync::broadcastBuffers() {
  broadcastAll(buffers_);
}

}  // namespace lcpr
