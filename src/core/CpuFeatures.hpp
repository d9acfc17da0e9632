#pragma once
// The instruction sets lcpr's per-CPU choices see (torch-free): what CPUID reports, capped where
// oneDNN is told to stop short of it. oneDNN reads ONEDNN_MAX_CPU_ISA (or the older
// DNNL_MAX_CPU_ISA) and, set to AVX2, runs its AVX2 kernels and refuses bfloat16 convolutions on an
// AVX-512 machine; lcpr reads the same variable so that its choices (inference layout, training
// speed-ups, precisions, its own vector kernels) follow the kernels oneDNN actually runs. That makes
// `ONEDNN_MAX_CPU_ISA=AVX2` run lcpr as on an AVX2-only CPU (docs/PLATFORM.md "Running as another
// CPU").
#include <string>

namespace lcpr {

struct CpuFeatures {
  bool avx2 = false;         ///< AVX2 and FMA
  bool avx512 = false;       ///< AVX-512 F, BW, VL and DQ, and the OS saves the AVX-512 registers
  bool avx512_bf16 = false;  ///< AVX512_BF16 too (CPUID leaf 7, sub-leaf 1, EAX bit 5)
  std::string model;         ///< /proc/cpuinfo "model name", "unknown CPU" where it cannot be read
  /// CPUID's family and model (leaf 1, with the extended fields), 0 where unknown: they tell apart
  /// CPUs of one model name (a virtual machine's "AMD EPYC" is a Zen 3 as well as a Zen 5).
  int family = 0, model_number = 0;
  /// "ONEDNN_MAX_CPU_ISA=AVX2" (the variable and its value) where that cap removed a feature the
  /// CPU has, else empty.
  std::string cap;

  /// The hardware's features, uncapped.
  static CpuFeatures detect();
  /// These features capped at the oneDNN ISA `isa` (oneDNN's names, any case: SSE41, AVX, AVX2,
  /// AVX2_VNNI, AVX512_MIC, AVX512_MIC_4OPS, AVX512_CORE, AVX512_CORE_VNNI, AVX512_CORE_BF16,
  /// AVX512_CORE_AMX, ALL), `variable` naming where it came from (for `cap`). A name oneDNN does not
  /// know caps nothing, as oneDNN ignores it.
  CpuFeatures cappedAt(const std::string& isa, const std::string& variable) const;
  /// detect() capped by ONEDNN_MAX_CPU_ISA, or DNNL_MAX_CPU_ISA where that is unset (oneDNN's
  /// order), read once per process.
  static const CpuFeatures& current();

  /// "AMD EPYC (AVX2+FMA, AVX-512, AVX512_BF16)", with "; capped by ONEDNN_MAX_CPU_ISA=AVX2" when capped.
  std::string describe() const;
  /// "" uncapped, else " (ONEDNN_MAX_CPU_ISA=AVX2 caps what lcpr and oneDNN use)": for messages
  /// that say a feature is missing.
  std::string capNote() const;
  /// The model name with its CPUID family and model where known ("AMD EPYC, family 26 model 2"),
  /// and " [ONEDNN_MAX_CPU_ISA=AVX2]" when capped: what timings measured on this CPU are valid for.
  std::string identity() const;
};

}  // namespace lcpr
