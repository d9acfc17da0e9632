#include "model/Precision.hpp"

#include <cpuid.h>

#include <cstdint>
#include <fstream>

#include "core/Error.hpp"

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

}  // namespace

std::string precisionName(Precision precision) {
  switch (precision) {
    case Precision::Fp32:
      return "fp32";
    case Precision::Bf16:
      return "bf16";
    case Precision::Int8:
      return "int8";
    case Precision::Auto:
      return "auto";
  }
  return "fp32";
}

Precision parsePrecision(const std::string& name) {
  if (name == "fp32") return Precision::Fp32;
  if (name == "bf16") return Precision::Bf16;
  if (name == "int8") return Precision::Int8;
  if (name == "auto") return Precision::Auto;
  throw Error::at("precision '" + name + "'",
                  "unknown inference precision (choose fp32, bf16, int8 or auto)");
}

bool cpuHasAvx512Bf16() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (__get_cpuid_max(0, nullptr) < 7) return false;
  __cpuid_count(7, 1, eax, ebx, ecx, edx);
  return (eax & (1u << 5)) != 0 && osSavesAvx512();
}

bool cpuRunsBf16() {
  return __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512dq") && osSavesAvx512();
}

std::string cpuModelName() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon != std::string::npos && colon + 2 <= line.size()) return line.substr(colon + 2);
  }
  return "unknown CPU";
}

Precision resolvePrecision(Precision precision) {
  if (precision != Precision::Auto) return precision;
  return cpuHasAvx512Bf16() ? Precision::Bf16 : Precision::Fp32;
}

}  // namespace lcpr
