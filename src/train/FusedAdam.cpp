#include "train/FusedAdam.hpp"

#include <ATen/Parallel.h>

#include <cmath>
#include <memory>
#include <utility>

#include "core/Error.hpp"
#include "train/AdamKernel.hpp"

namespace lcpr {
namespace {

/// Whether the parameter, its gradient and both moments are float32, dense and laid out alike,
/// so that element i of each is the same element and the four can be walked as flat arrays.
bool streamable(const torch::Tensor& p, const torch::Tensor& g, const torch::Tensor& m,
                const torch::Tensor& v) {
  for (const torch::Tensor* t : {&p, &g, &m, &v})
    if (t->scalar_type() != torch::kFloat32 || !t->is_non_overlapping_and_dense() ||
        !t->strides().equals(p.strides()) || !t->sizes().equals(p.sizes()) || t->is_sparse())
      return false;
  return true;
}

}  // namespace

FusedAdam::FusedAdam(std::vector<torch::Tensor> params, torch::optim::AdamOptions options)
    : torch::optim::Adam(std::move(params), options) {}

torch::Tensor FusedAdam::step(LossClosure closure) {
  if (closure) throw Error("FusedAdam::step takes no closure");
  torch::NoGradGuard no_grad;
  for (auto& group : param_groups()) {
    const auto& o = static_cast<const torch::optim::AdamOptions&>(group.options());
    if (o.weight_decay() != 0 || o.amsgrad()) return torch::optim::Adam::step();
  }
  for (auto& group : param_groups()) {
    const auto& o = static_cast<const torch::optim::AdamOptions&>(group.options());
    for (torch::Tensor& p : group.params()) {
      if (!p.grad().defined()) continue;
      const torch::Tensor& g = p.grad();
      const std::string key = c10::guts::to_string(p.unsafeGetTensorImpl());
      auto it = state_.find(key);
      if (it == state_.end()) {
        auto fresh = std::make_unique<torch::optim::AdamParamState>();
        fresh->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        fresh->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        it = state_.emplace(key, std::move(fresh)).first;
      }
      auto& st = static_cast<torch::optim::AdamParamState&>(*it->second);
      st.step(st.step() + 1);
      const double beta1 = std::get<0>(o.betas()), beta2 = std::get<1>(o.betas());
      const double bias_correction1 = 1 - std::pow(beta1, static_cast<double>(st.step()));
      const double bias_correction2 = 1 - std::pow(beta2, static_cast<double>(st.step()));
      const double step_size = o.lr() / bias_correction1;
      torch::Tensor m = st.exp_avg(), v = st.exp_avg_sq();
      if (!streamable(p, g, m, v)) {  // LibTorch's arithmetic, operation by operation
        m.mul_(beta1).add_(g, 1 - beta1);
        v.mul_(beta2).addcmul_(g, g, 1 - beta2);
        const torch::Tensor denom = (v.sqrt() / std::sqrt(bias_correction2)).add_(o.eps());
        p.addcdiv_(m, denom, -step_size);
        continue;
      }
      const AdamKernel kernel{static_cast<float>(beta1),
                              static_cast<float>(1 - beta1),
                              static_cast<float>(beta2),
                              static_cast<float>(1 - beta2),
                              static_cast<float>(std::sqrt(bias_correction2)),
                              static_cast<float>(o.eps()),
                              static_cast<float>(-step_size)};
      float* pp = p.data_ptr<float>();
      const float* gp = g.data_ptr<float>();
      float* mp = m.data_ptr<float>();
      float* vp = v.data_ptr<float>();
      // Grain: below 32 k elements a parameter is updated on one thread.
      at::parallel_for(0, p.numel(), 32768,
                       [&](int64_t begin, int64_t end) { kernel.update(pp, gp, mp, vp, begin, end); });
    }
  }
  return {};
}

}  // namespace lcpr
