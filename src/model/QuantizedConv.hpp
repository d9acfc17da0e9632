#pragma once
// A folded convolution run in int8 by oneDNN through LibTorch's quantised engine: weights
// quantised symmetrically per output channel (qint8), activations in quint8 with the scale and
// zero point chosen from calibrated ranges (QuantParams), accumulation in int32, the output
// requantised to its own calibrated range.
#include <ATen/native/quantized/PackedParams.h>
#include <torch/torch.h>

#include "model/FoldedConv.hpp"
#include "model/QuantParams.hpp"

namespace lcpr {

struct QuantizedConv {
  c10::intrusive_ptr<ConvPackedParamsBase<2>> packed;  ///< oneDNN's packed int8 weights and bias
  QuantParams output;                                  ///< of the output activations
  bool relu = false;                                   ///< ReLU fused into the convolution

  bool defined() const { return static_cast<bool>(packed); }
  /// q: N x in x H x W quint8 -> N x out x H' x W' quint8 (channels-last), with `output`'s scale.
  torch::Tensor forward(const torch::Tensor& q) const;

  /// Quantises a folded 2-D convolution's weights (per output channel: scale = max |w| / 127),
  /// keeps its float32 bias (oneDNN quantises it with the input scale) and packs them for the
  /// oneDNN quantised engine, which this selects process-wide (LibTorch's only fast int8 engine
  /// on x86 here: Debian's LibTorch has no FBGEMM). `output`: the calibrated range of the
  /// convolution's output (after the ReLU with `relu`).
  static QuantizedConv from(const FoldedConv& conv, const QuantParams& output, bool relu);
};

/// relu(a + b) in int8 (LibTorch's quantized::add_relu), requantised to `output`.
torch::Tensor quantizedAddRelu(const torch::Tensor& a, const torch::Tensor& b, const QuantParams& output);

}  // namespace lcpr
