#pragma once
// The arithmetic the network runs in for inference. Torch-free, so that the CLI can
// parse and pass it (`--precision fp32|bf16|int8|auto`) without compiling LibTorch.
#include <string>

namespace lcpr {

/// Inference precision of LcprNet (LcprNetImpl::optimiseForInference).
enum class Precision {
  Fp32,  ///< float32 everywhere (within 1e-4 of the reference, the parity tests check it)
  /// bfloat16 backbone and fusion blocks (oneDNN bf16 convolutions, float32 accumulation), float32
  /// heads (VertConv/NetVLAD/ECA of the descriptor). Descriptor cosine to float32 >= 0.999 (tests).
  /// Fast only where the CPU has AVX512_BF16; elsewhere oneDNN emulates it (slower than float32),
  /// and without AVX-512 (cpuRunsBf16() false) it is refused with an lcpr::Error.
  Bf16,
  /// int8 convolutions in the ResNet stages (oneDNN's quantised engine, per-channel weight scales,
  /// activation scales from a calibration), float32 elsewhere. Runs on every x86 CPU; it needs
  /// the calibration of the checkpoint's activations (LcprNetImpl::setActivationRanges).
  Int8,
  /// Bf16 where the CPU has AVX512_BF16 (cpuHasAvx512Bf16()), otherwise Fp32.
  Auto,
};

/// "fp32", "bf16", "int8" or "auto".
std::string precisionName(Precision precision);
/// Parses "fp32", "bf16", "int8" or "auto" (case-sensitive); anything else is an lcpr::Error naming the
/// value and the choices.
Precision parsePrecision(const std::string& name);
/// True when this CPU executes AVX512_BF16 instructions and the OS saves the AVX-512 state
/// (CpuFeatures::current(): capped by ONEDNN_MAX_CPU_ISA where that is set).
bool cpuHasAvx512Bf16();
/// True when oneDNN can run bfloat16 convolutions here at all (AVX-512 BW, VL and DQ; without
/// AVX512_BF16 it emulates the bf16 instructions, slower than float32). LibTorch 1.13 refuses
/// bf16 convolutions otherwise. CpuFeatures::current().avx512.
bool cpuRunsBf16();
/// This CPU's model name (/proc/cpuinfo "model name"), "unknown CPU" where it cannot be read.
std::string cpuModelName();
/// Auto -> Bf16 or Fp32 for this CPU (Int8 needs a calibration, which the network alone does not
/// have: runtime/ModelLoader chooses it); Fp32, Bf16 and Int8 unchanged.
Precision resolvePrecision(Precision precision);

}  // namespace lcpr
