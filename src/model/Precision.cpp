#include "model/Precision.hpp"

#include "core/CpuFeatures.hpp"
#include "core/Error.hpp"

namespace lcpr {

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
  return CpuFeatures::current().avx512_bf16;
}

bool cpuRunsBf16() {
  return CpuFeatures::current().avx512;
}

std::string cpuModelName() {
  return CpuFeatures::current().model;
}

Precision resolvePrecision(Precision precision) {
  if (precision != Precision::Auto) return precision;
  return cpuHasAvx512Bf16() ? Precision::Bf16 : Precision::Fp32;
}

}  // namespace lcpr
