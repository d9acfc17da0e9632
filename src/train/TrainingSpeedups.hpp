#pragma once
// Which speed-ups of the training step to take (torch-free, so that the CLI and the settings can
// carry the choice without compiling LibTorch). Measured per CPU in BENCHMARKS.md "Training step":
// with AVX-512, oneDNN's channels-last convolutions (forward and backward) are faster than the
// default layout, the float32 attention's products are faster as oneDNN convolutions than as
// LibTorch's matrix products, and bfloat16 autocast, where the CPU has AVX512_BF16, is faster
// again; on an AVX2-only CPU channels-last convolutions are slower and bfloat16 is emulated, so
// only the one-pass Adam step (FusedAdam), which removes memory traffic on any CPU, is taken.
#include <string>

namespace lcpr {

/// The trainer's precision: fp32 (the reference's arithmetic), bf16 (autocast) or auto.
enum class TrainPrecision {
  Fp32,  ///< float32 everywhere, as the reference trains
  /// bfloat16 autocast of the forward pass (convolutions and matrix products in bfloat16, float32
  /// accumulation; LibTorch's CPU autocast lists), backward in the same types; parameters, Adam
  /// state and the loss stay float32. Needs AVX512_BF16 to be fast; refused without AVX-512.
  Bf16,
  /// Bf16 where the CPU has AVX512_BF16, else Fp32.
  Auto,
};

/// "fp32", "bf16", "auto".
std::string trainPrecisionName(TrainPrecision precision);
/// Parses "fp32", "bf16" or "auto"; anything else is an lcpr::Error naming the value and the choices.
TrainPrecision parseTrainPrecision(const std::string& name);

struct TrainingSpeedups {
  /// 2-D feature maps and convolution weights channels-last (NHWC) in forward and backward.
  bool channels_last = false;
  /// The fusion blocks' attention products (scores and weighted values, forward and backward) as
  /// oneDNN convolutions instead of LibTorch's matrix products
  /// (MultiHeadAttention::forwardChannelMajorTrainable); float32 steps only: convAttentionRuns().
  bool conv_attention = false;
  /// The forward pass under bfloat16 autocast (TrainPrecision::Bf16).
  bool bf16_autocast = false;
  /// FusedAdam instead of LibTorch's Adam (same state and checkpoints, one pass over memory).
  bool fused_adam = false;
  std::string reason;  ///< why this choice (for the run's output and settings)

  /// Nothing: the reference's step.
  static TrainingSpeedups none();
  /// The choice for a CPU with (or without) AVX-512 F/BW/VL/DQ and AVX512_BF16, at `precision`;
  /// Bf16 without AVX-512 is an lcpr::Error.
  static TrainingSpeedups forCpu(bool has_avx512, bool has_avx512_bf16, TrainPrecision precision);
  /// forCpu for this CPU.
  static TrainingSpeedups forThisCpu(TrainPrecision precision = TrainPrecision::Fp32);
  /// Whether the attention's products run as oneDNN convolutions in this step: conv_attention,
  /// but never under bf16 autocast, where the attention runs LibTorch's bfloat16 products.
  bool convAttentionRuns() const { return conv_attention && !bf16_autocast; }
  /// "channels-last + oneDNN attention + fused Adam", ..., "none".
  std::string name() const;
};

}  // namespace lcpr
