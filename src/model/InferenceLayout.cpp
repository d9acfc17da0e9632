#include "model/InferenceLayout.hpp"

#include "core/CpuFeatures.hpp"

namespace lcpr {

InferenceLayout InferenceLayout::forCpu(bool has_avx512) {
  if (has_avx512)
    return {true, true, true, "AVX-512: channels-last and 1x1-convolution attention are faster"};
  return {true, false, false, "no AVX-512: channels-last and 1x1-convolution attention are slower"};
}

InferenceLayout InferenceLayout::forThisCpu() {
  // AVX-512 F/BW/VL/DQ with the OS saving the registers, and oneDNN not capped below them: oneDNN
  // runs its AVX-512 kernels here.
  return forCpu(CpuFeatures::current().avx512);
}

std::vector<InferenceLayout> InferenceLayout::candidates() {
  return {{false, false, false, "measured: the fastest of the candidates"},
          {true, false, false, "measured: the fastest of the candidates"},
          {true, true, false, "measured: the fastest of the candidates"},
          {true, true, true, "measured: the fastest of the candidates"}};
}

const InferenceLayout* InferenceLayout::candidateNamed(const std::string& name) {
  static const std::vector<InferenceLayout> all = candidates();
  for (const InferenceLayout& l : all)
    if (l.name() == name) return &l;
  return nullptr;
}

std::string InferenceLayout::name() const {
  std::string s;
  for (const auto& [on, what] :
       {std::pair{fold_batchnorm, "BN folded"}, std::pair{channels_last, "channels-last"},
        std::pair{fast_attention, "fast attention"}})
    if (on) s += (s.empty() ? "" : " + ") + std::string(what);
  return s.empty() ? "none" : s;
}

}  // namespace lcpr
