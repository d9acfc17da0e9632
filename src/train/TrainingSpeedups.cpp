#include "train/TrainingSpeedups.hpp"

#include <utility>

#include "core/CpuFeatures.hpp"
#include "core/Error.hpp"

namespace lcpr {

std::string trainPrecisionName(TrainPrecision precision) {
  switch (precision) {
    case TrainPrecision::Fp32:
      return "fp32";
    case TrainPrecision::Bf16:
      return "bf16";
    case TrainPrecision::Auto:
      return "auto";
  }
  return "fp32";
}

TrainPrecision parseTrainPrecision(const std::string& name) {
  for (const TrainPrecision p : {TrainPrecision::Fp32, TrainPrecision::Bf16, TrainPrecision::Auto})
    if (name == trainPrecisionName(p)) return p;
  throw Error("unknown training precision '" + name.substr(0, 40) + "' (choose fp32, bf16 or auto)");
}

TrainingSpeedups TrainingSpeedups::none() {
  return {false, false, false, false, "the reference's step"};
}

TrainingSpeedups TrainingSpeedups::forCpu(bool has_avx512, bool has_avx512_bf16, TrainPrecision precision) {
  if (precision == TrainPrecision::Bf16 && !has_avx512)
    throw Error::at("training precision bf16",
                    "this CPU lacks AVX-512 (BW, VL, DQ), which bfloat16 convolutions need");
  const bool bf16 =
      precision == TrainPrecision::Bf16 || (precision == TrainPrecision::Auto && has_avx512_bf16);
  std::string reason = has_avx512 ? "AVX-512: channels-last convolutions are faster"
                                  : "no AVX-512: channels-last convolutions are slower";
  // Under autocast the attention runs LibTorch's bfloat16 matrix products.
  const bool conv_attention = has_avx512 && !bf16;
  if (conv_attention) reason += ", as are the attention's products as convolutions";
  if (bf16)
    reason += has_avx512_bf16 ? "; bfloat16 autocast (AVX512_BF16)" : "; bfloat16 autocast (emulated: slow)";
  return {has_avx512, conv_attention, bf16, true, reason};
}

TrainingSpeedups TrainingSpeedups::forThisCpu(TrainPrecision precision) {
  const CpuFeatures& cpu = CpuFeatures::current();
  try {
    return forCpu(cpu.avx512, cpu.avx512_bf16, precision);
  } catch (const Error& e) {
    if (cpu.cap.empty()) throw;
    throw Error(e.what() + cpu.capNote());
  }
}

std::string TrainingSpeedups::name() const {
  std::string s;
  for (const auto& [on, what] :
       {std::pair{channels_last, "channels-last"},
        std::pair{convAttentionRuns(), "oneDNN attention"},
        std::pair{bf16_autocast, "bf16 autocast"}, std::pair{fused_adam, "fused Adam"}})
    if (on) s += (s.empty() ? "" : " + ") + std::string(what);
  return s.empty() ? "none" : s;
}

}  // namespace lcpr
