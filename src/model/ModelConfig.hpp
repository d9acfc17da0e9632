#pragma once
// The network's settings (torch-free, so that the CLI, training and evaluation can parse and pass
// them without compiling LibTorch).
#include <string>

namespace lcpr {

/// Which network (docs/PROTOCOL.md "Network" and the paper's ablation, Section IV-C).
enum class Variant {
  Lcpr,   ///< both branches, four fusion blocks, two 128-D NetVLADs concatenated (the reference)
  LcprI,  ///< image branch only, no fusion, one NetVLAD with a 256-D output
  LcprL,  ///< LiDAR branch only, no fusion, one NetVLAD with a 256-D output
};

/// "lcpr", "lcpr-i" or "lcpr-l".
std::string variantName(Variant variant);
/// Parses "lcpr", "lcpr-i" or "lcpr-l" (case-sensitive); anything else is an lcpr::Error that names
/// the value and the choices.
Variant parseVariant(const std::string& name);

/// The length of every variant's descriptor (LCPR's two 128-D NetVLADs, or one 256-D one).
inline constexpr int kDescriptorDim = 256;

/// Settings of LcprNet. Defaults give the reference network, whose published weights were trained
/// with zero padding.
struct ModelConfig {
  Variant variant = Variant::Lcpr;  ///< full model or one of the unimodal ablations
  /// Circular instead of zero padding along the width axis wherever a convolution pads across the
  /// 360-degree panorama: the 3x3 convolutions of the LiDAR branch (layer2_l..layer4_l) and the
  /// k = 3 1-D convolutions of every VertConv. Makes the descriptor exactly invariant to yaw
  /// rotations by whole camera slots. Changes no parameter (state dicts stay interchangeable).
  bool circular_padding = false;
};

}  // namespace lcpr
