#include "core/CpuFeatures.hpp"

#include <cpuid.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <utility>

namespace lcpr {

namespace {

/// XCR0 bits 1, 2 (SSE, AVX) and 5-7 (opmask, ZMM0-15 upper halves, ZMM16-31): the OS saves the
/// AVX-512 registers on context switches.
bool osSavesAvx512() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid(1, &eax, &ebx, &ecx, &edx) || !(ecx & bit_OSXSAVE)) return false;
  std::uint32_t lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (lo & 0xE6u) == 0xE6u;
}

bool hasAvx512Bf16Instructions() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (__get_cpuid_max(0, nullptr) < 7) return false;
  __cpuid_count(7, 1, eax, ebx, ecx, edx);
  return (eax & (1u << 5)) != 0;
}

std::string modelName() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon != std::string::npos && colon + 2 <= line.size()) return line.substr(colon + 2);
  }
  return "unknown CPU";
}

/// What a oneDNN ISA name allows: 0 nothing of ours, 1 AVX2, 2 AVX-512, 3 AVX512_BF16 too;
/// -1 for a name oneDNN does not know.
int capLevel(std::string isa) {
  std::transform(isa.begin(), isa.end(), isa.begin(), [](unsigned char c) { return std::toupper(c); });
  if (isa == "SSE41" || isa == "AVX") return 0;
  // The Xeon Phi ISAs have AVX2 but not AVX-512 BW/VL/DQ.
  if (isa == "AVX2" || isa == "AVX2_VNNI" || isa == "AVX512_MIC" || isa == "AVX512_MIC_4OPS") return 1;
  if (isa == "AVX512_CORE" || isa == "AVX512_CORE_VNNI") return 2;
  if (isa == "AVX512_CORE_BF16" || isa == "AVX512_CORE_AMX" || isa == "ALL") return 3;
  return -1;
}

}  // namespace

CpuFeatures CpuFeatures::detect() {
  __builtin_cpu_init();
  CpuFeatures f;
  f.avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  f.avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq") && osSavesAvx512();
  f.avx512_bf16 = f.avx512 && hasAvx512Bf16Instructions();
  f.model = modelName();
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (__get_cpuid(1, &eax, &ebx, &ecx, &edx)) {
    // The displayed family and model, as the kernel's /proc/cpuinfo computes them.
    const unsigned base_family = (eax >> 8) & 0xFu;
    f.family = static_cast<int>(base_family == 0xFu ? base_family + ((eax >> 20) & 0xFFu) : base_family);
    f.model_number = static_cast<int>((eax >> 4) & 0xFu);
    if (base_family == 0x6u || base_family == 0xFu)
      f.model_number += static_cast<int>(((eax >> 16) & 0xFu) << 4);
  }
  return f;
}

CpuFeatures CpuFeatures::cappedAt(const std::string& isa, const std::string& variable) const {
  const int level = capLevel(isa);
  if (level < 0) return *this;
  CpuFeatures f = *this;
  f.avx2 = f.avx2 && level >= 1;
  f.avx512 = f.avx512 && level >= 2;
  f.avx512_bf16 = f.avx512_bf16 && level >= 3;
  if (f.avx2 != avx2 || f.avx512 != avx512 || f.avx512_bf16 != avx512_bf16) f.cap = variable + "=" + isa;
  return f;
}

const CpuFeatures& CpuFeatures::current() {
  static const CpuFeatures features = [] {
    for (const char* variable : {"ONEDNN_MAX_CPU_ISA", "DNNL_MAX_CPU_ISA"})
      if (const char* isa = std::getenv(variable); isa && *isa) return detect().cappedAt(isa, variable);
    return detect();
  }();
  return features;
}

std::string CpuFeatures::describe() const {
  std::string isas;
  for (const auto& [on, name] :
       {std::pair{avx2, "AVX2+FMA"}, std::pair{avx512, "AVX-512"}, std::pair{avx512_bf16, "AVX512_BF16"}})
    if (on) isas += (isas.empty() ? "" : ", ") + std::string(name);
  return model + " (" + (isas.empty() ? std::string("no AVX2") : isas) + ")" +
         (cap.empty() ? "" : "; capped by " + cap);
}

std::string CpuFeatures::capNote() const {
  return cap.empty() ? "" : " (" + cap + " caps what lcpr and oneDNN use)";
}

std::string CpuFeatures::identity() const {
  const std::string cpu =
      family > 0 ? model + ", family " + std::to_string(family) + " model " + std::to_string(model_number)
                 : model;
  return cap.empty() ? cpu : cpu + " [" + cap + "]";
}

}  // namespace lcpr
