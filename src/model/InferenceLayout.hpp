#pragma once
// Which inference speed-ups of LcprNet suit this CPU (torch-free). Chosen by the CPU's vector
// extensions, from measurements on both kinds of CPU we run on (BENCHMARKS.md "Inference layout
// per CPU"): with AVX-512, oneDNN's channels-last convolutions and the attention as 1x1
// convolutions are faster than PyTorch's default layout; on an AVX2-only CPU they are slower
// (a 3x3 convolution 128 -> 128 on 6 x 128 x 32 x 88: 52 ms NCHW, 66.5 ms channels-last on a
// Zen 3), and only the folding of BatchNorm into the convolutions, which removes work on any CPU,
// is kept.
#include <string>
#include <vector>

namespace lcpr {

/// The speed-ups LcprNetImpl::optimiseForInference applies. Every combination gives the same
/// descriptor within float rounding (the parity tests check each).
struct InferenceLayout {
  bool fold_batchnorm = true;  ///< BatchNorm folded into the preceding convolution
  bool channels_last = true;   ///< 2-D feature maps channels-last (NHWC)
  bool fast_attention = true;  ///< the fusion blocks' attention through 1x1 convolutions
  std::string reason;          ///< why this layout (for benchmark output)

  /// The layout for a CPU with (true) or without AVX-512 F/BW/VL/DQ.
  static InferenceLayout forCpu(bool has_avx512);
  /// forCpu(this CPU has AVX-512 and the OS saves its registers).
  static InferenceLayout forThisCpu();
  /// The layouts a measured choice times (runtime/InferenceLayoutChoice.hpp): none, BN folded,
  /// BN folded + channels-last, all three. Fast attention without channels-last is left out: its
  /// 1x1 convolutions then run on NCHW maps, which the channels-last variants were measured
  /// against.
  static std::vector<InferenceLayout> candidates();
  /// "BN folded + channels-last + fast attention", "BN folded", "none".
  std::string name() const;
  /// The candidate named `name` (as name() writes it), or nullptr.
  static const InferenceLayout* candidateNamed(const std::string& name);
};

}  // namespace lcpr
