#pragma once
// The calibration of a checkpoint for int8 inference (Precision::Int8): the ranges of the
// quantised activations recorded on real frames, the weights they belong to, and what int8 gave
// against float32 there. `lcpr calibrate` writes it as JSON; --precision int8|auto --calibration
// FILE reads it (docs/INT8.md).
#include <map>
#include <string>
#include <vector>

#include "model/ActivationRange.hpp"

namespace lcpr {

struct Int8Calibration {
  std::string weights_digest;  ///< weightsDigest() of the network calibrated (runtime/ModelLoader.hpp)
  std::string variant;         ///< lcpr, lcpr-i or lcpr-l
  bool circular_padding = false;
  std::string image_size, range_size;                      ///< the input sizes calibrated at (HxW)
  int frames = 0;                                          ///< frames the ranges were recorded on
  std::vector<std::string> frame_tokens, held_out_tokens;  ///< their sample tokens, and the held-out ones
  ActivationRanges ranges;
  /// How the ranges were chosen: "min-max" (the span the values took) or "least-squares" (refined
  /// for the least expected squared quantisation error, LcprNet::setRefiningRanges). Files
  /// without the field were written by min-max.
  std::string range_method = "min-max";
  /// Descriptors of held-out frames, int8 against float32.
  int accuracy_frames = 0;
  double min_cosine = 0.0, mean_cosine = 0.0;
  /// Milliseconds a frame, measured at calibration on `cpu`, by precision name ("fp32", "int8",
  /// "bf16" where it runs).
  std::string cpu;
  std::map<std::string, double> ms_per_frame;

  /// The lowest descriptor cosine to float32 that lets --precision auto choose int8.
  static constexpr double kAutoMinCosine = 0.995;

  std::string toJsonText() const;
  /// Parses and checks a calibration file's text; every problem is an lcpr::Error naming `source`.
  static Int8Calibration fromJsonText(const std::string& text, const std::string& source);
  static Int8Calibration read(const std::string& path);
};

}  // namespace lcpr
