#include "train/AdamKernel.hpp"

#include <cmath>

namespace lcpr {

// Compiled for AVX-512, AVX2 and baseline x86-64 and chosen at load time by the CPU (GCC's function
// multi-versioning). The build compiles this file with -fno-math-errno, so that sqrt vectorises,
// and -ffp-contract=off, so that no version contracts a multiply-add and every CPU rounds alike.
__attribute__((target_clones("avx512f", "avx2", "default"))) void AdamKernel::update(float* p, const float* g,
                                                                                     float* m, float* v,
                                                                                     std::int64_t begin,
                                                                                     std::int64_t end) const {
  for (std::int64_t i = begin; i < end; ++i) {
    const float gi = g[i];
    const float mi = m[i] * beta1 + one_minus_beta1 * gi;             // mul_(beta1).add_(g, 1 - beta1)
    const float vi = v[i] * beta2 + one_minus_beta2 * gi * gi;        // mul_(beta2).addcmul_(g, g, 1 - beta2)
    const float denom = std::sqrt(vi) / bias_correction2_sqrt + eps;  // (sqrt / sqrt(bc2)).add_(eps)
    p[i] = p[i] + neg_step_size * (mi / denom);                       // addcdiv_(m, denom, -step_size)
    m[i] = mi;
    v[i] = vi;
  }
}

}  // namespace lcpr
