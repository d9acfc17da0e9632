#pragma once
// Torch-free. What the network needs in memory at given input sizes, so that the CLI can refuse
// a run that cannot fit (an --image-size typo asking for tens of GB) before allocating anything.
// The constants are measured peaks (resident set size) of the lcpr binary; docs/LIMITS.md has the
// measurements. They are upper estimates: activations grow with the pixel count.
#include <cstdint>

#include "model/InputResolution.hpp"

namespace lcpr {

/// Bytes for inference over `batch` frames of resolution `r` (plain, unfolded network: the larger
/// of the two paths), including the weights and LibTorch's own memory.
std::uint64_t inferenceMemoryBytes(const InputResolution& r, std::int64_t batch);

/// Bytes for training steps of `frames` frames each (query + positive + negatives) at `r`:
/// every activation kept for the backward pass, gradients and Adam's two moments.
std::uint64_t trainingMemoryBytes(const InputResolution& r, std::int64_t frames);

}  // namespace lcpr
