#include "model/QuantParams.hpp"

#include <cmath>

#include "core/Error.hpp"

namespace lcpr {

QuantParams QuantParams::of(const ActivationRange& range, const std::string& what) {
  if (range.empty() || !std::isfinite(range.min) || !std::isfinite(range.max))
    throw Error::at("activation range " + what, "missing or not finite (calibrate the network first)");
  const double lo = std::min(range.min, 0.0), hi = std::max(range.max, 0.0);
  QuantParams p;
  p.scale = std::max((hi - lo) / 255.0, 1e-8);
  p.zero_point = std::clamp<int64_t>(std::llround(-lo / p.scale), 0, 255);
  return p;
}

torch::Tensor QuantParams::quantize(const torch::Tensor& x) const {
  const torch::Tensor u = x.mul(1.0 / scale).add_(static_cast<double>(zero_point)).round_().clamp_(0, 255);
  return at::_make_per_tensor_quantized_tensor(u.to(torch::kUInt8), scale, zero_point);
}

torch::Tensor QuantParams::dequantize(const torch::Tensor& q) {
  return q.int_repr().to(torch::kFloat32).sub_(static_cast<double>(q.q_zero_point())).mul_(q.q_scale());
}

void observe(ActivationRange& range, const torch::Tensor& x) {
  const auto [lo, hi] = torch::aminmax(x.detach());
  range.include(lo.item<double>(), hi.item<double>());
}

}  // namespace lcpr
