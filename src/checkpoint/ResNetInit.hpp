#pragma once
// ImageNet initialisation of LCPR from torchvision's ResNet-18 state dict, as the reference does
// (docs/PROTOCOL.md "Training"): the stem and all four stages go into the image branch (conv1 ->
// conv1_i, bn1 -> bn1_i, layerK -> layerK_i) and stages 2-4 are copied also into the LiDAR branch
// (layerK -> layerK_l, K = 2..4); the ImageNet classifier fc is ignored. Parameters and buffers
// (BatchNorm running statistics and counters) are copied, since the reference deep-copies the
// torchvision modules.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "checkpoint/PyValue.hpp"

namespace torch::nn {
class Module;
}

namespace lcpr {

class ResNetInit {
 public:
  struct Report {
    std::vector<std::string> initialised;  ///< module keys set from the file, in module order
    std::vector<std::string> ignored;      ///< file keys not used (fc.weight, fc.bias)
    std::vector<std::string> defaulted;    ///< BatchNorm counters absent from an old file, set to 0
    std::size_t image_keys = 0;      ///< of `initialised`: image branch (conv1_i, bn1_i, layer1_i..layer4_i)
    std::size_t lidar_keys = 0;      ///< of `initialised`: LiDAR branch (layer2_l..layer4_l)
    std::size_t untouched_keys = 0;  ///< module keys outside both (fusion, NetVLAD, ...), left as they were
  };

  /// Initialises the branches the module has (LCPR: both; LCPR-I: image; LCPR-L: LiDAR) from a
  /// ResNet-18 state dict (bare, or inside a checkpoint; see StateDict::locate). Every module key
  /// of those branches must be covered with the right shape, and every file key must be used or be
  /// fc.*: anything else is one lcpr::Error naming `source` and listing the keys, and then nothing is
  /// copied.
  static Report apply(torch::nn::Module& net, const PyValue& resnet, const std::string& source);
  /// Reads a torchvision .pth (e.g. resnet18-f37072fd.pth) and applies it.
  static Report applyFile(torch::nn::Module& net, const std::filesystem::path& path);
};

}  // namespace lcpr
