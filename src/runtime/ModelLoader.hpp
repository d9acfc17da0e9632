#pragma once
// The front door to a trained network: a checkpoint file in, an LcprNet ready for inference out
// (the variant read from the state dict's keys, a DataParallel "module." prefix stripped, the
// precision resolved for this CPU). Used by the CLI and the Python module alike.
#include <nlohmann/json.hpp>
#include <string>

#include "model/LcprNet.hpp"

namespace lcpr {

/// A network with its weights, and what loading them said.
struct LoadedModel {
  LcprNet net{nullptr};
  std::string checkpoint;                          ///< the file ("" for random initialisation)
  nlohmann::json info = nlohmann::json::object();  ///< layout, epoch, prefix stripped, file size
};

/// The variant whose state-dict keys a checkpoint holds (fusion blocks: lcpr; only the image
/// branch: lcpr-i; only the LiDAR branch: lcpr-l). Throws lcpr::Error naming the file otherwise.
Variant detectVariant(const std::string& checkpoint);

/// Reads a checkpoint into a new network of `variant` ("" = detectVariant) and the padding
/// option, strictly (StateDict::load), in eval mode, set to run inference in `precision` ("fp32",
/// "bf16", "int8", "auto": model/Precision.hpp). `calibration`: an int8 calibration file of these
/// weights (runtime/Int8Calibration.hpp), which int8 needs and with which auto may choose int8.
/// Throws lcpr::Error naming the file, the calibration or the precision.
LoadedModel loadModel(const std::string& checkpoint, const std::string& variant, bool circular_padding,
                      const std::string& precision, const std::string& calibration = "");

/// FNV-1a 64 over the names, shapes and float32 values of every parameter and buffer of `net`,
/// "fnv1a64:<16 hex digits>": ties an int8 calibration to the weights, whatever file they came from.
std::string weightsDigest(const LcprNet& net);

/// A network with the reference's random initialisation (for timing only).
LoadedModel randomModel(const std::string& variant, bool circular_padding, const std::string& precision);

}  // namespace lcpr
