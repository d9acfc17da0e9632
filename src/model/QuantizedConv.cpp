#include "model/QuantizedConv.hpp"

#include <ATen/core/dispatch/Dispatcher.h>

#include "core/Error.hpp"

namespace lcpr {

namespace {

using PackedConv = c10::intrusive_ptr<ConvPackedParamsBase<2>>;

/// LibTorch's quantised operators are reached through the dispatcher: 1.13 has no C++ function
/// for them (the Python API calls the same schemas).
const auto& prepackOp() {
  static const auto op = c10::Dispatcher::singleton()
                             .findSchemaOrThrow("quantized::conv2d_prepack", "")
                             .typed<PackedConv(at::Tensor, c10::optional<at::Tensor>, torch::List<int64_t>,
                                               torch::List<int64_t>, torch::List<int64_t>, int64_t)>();
  return op;
}

const auto& addReluOp() {
  static const auto op = c10::Dispatcher::singleton()
                             .findSchemaOrThrow("quantized::add_relu", "")
                             .typed<at::Tensor(at::Tensor, at::Tensor, double, int64_t)>();
  return op;
}

void selectOnednnEngine() {
  const auto& engines = at::globalContext().supportedQEngines();
  if (std::find(engines.begin(), engines.end(), at::QEngine::ONEDNN) == engines.end())
    throw Error::at("precision int8", "this LibTorch has no oneDNN quantised engine");
  at::globalContext().setQEngine(at::QEngine::ONEDNN);
}

}  // namespace

torch::Tensor QuantizedConv::forward(const torch::Tensor& q) const {
  return relu ? packed->apply_relu(q, output.scale, output.zero_point)
              : packed->apply(q, output.scale, output.zero_point);
}

QuantizedConv QuantizedConv::from(const FoldedConv& conv, const QuantParams& output, bool relu) {
  if (!conv.defined() || conv.weight.dim() != 4)
    throw Error::at("int8 convolution", "needs a folded 2-D convolution");
  selectOnednnEngine();
  torch::NoGradGuard no_grad;
  const torch::Tensor w = conv.weight.to(torch::kFloat32).contiguous();
  const torch::Tensor scales = (w.abs().amax({1, 2, 3}).to(torch::kFloat64) / 127.0).clamp_min(1e-12);
  const torch::Tensor zeros = torch::zeros({w.size(0)}, torch::kLong);
  const torch::Tensor qw = at::quantize_per_channel(w, scales, zeros, 0, torch::kQInt8);
  QuantizedConv q;
  q.packed = prepackOp().call(qw, conv.bias.to(torch::kFloat32), torch::List<int64_t>(conv.stride),
                              torch::List<int64_t>(conv.padding), torch::List<int64_t>({1, 1}), 1);
  q.output = output;
  q.relu = relu;
  return q;
}

torch::Tensor quantizedAddRelu(const torch::Tensor& a, const torch::Tensor& b, const QuantParams& output) {
  return addReluOp().call(a, b, output.scale, output.zero_point);
}

}  // namespace lcpr
