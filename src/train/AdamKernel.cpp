#include "train/AdamKernel.hpp"

#include <cmath>

#include "core/CpuFeatures.hpp"

namespace lcpr {
namespace {

// The loop itself, inlined into each CPU's version below, which the compiler vectorises for that
// version's instruction set.
inline __attribute__((always_inline)) void adamLoop(const AdamKernel& k, float* p, const float* g, float* m,
                                                    float* v, std::int64_t begin, std::int64_t end) {
  for (std::int64_t i = begin; i < end; ++i) {
    const float gi = g[i];
    const float mi = m[i] * k.beta1 + k.one_minus_beta1 * gi;       // mul_(beta1).add_(g, 1 - beta1)
    const float vi = v[i] * k.beta2 + k.one_minus_beta2 * gi * gi;  // mul_(beta2).addcmul_(g, g, 1 - beta2)
    const float denom = std::sqrt(vi) / k.bias_correction2_sqrt + k.eps;  // (sqrt / sqrt(bc2)).add_(eps)
    p[i] = p[i] + k.neg_step_size * (mi / denom);                         // addcdiv_(m, denom, -step_size)
    m[i] = mi;
    v[i] = vi;
  }
}

using UpdateFunction = void (*)(const AdamKernel&, float*, const float*, float*, float*, std::int64_t,
                                std::int64_t);

__attribute__((target("avx512f"))) void updateAvx512(const AdamKernel& k, float* p, const float* g, float* m,
                                                     float* v, std::int64_t begin, std::int64_t end) {
  adamLoop(k, p, g, m, v, begin, end);
}

__attribute__((target("avx2"))) void updateAvx2(const AdamKernel& k, float* p, const float* g, float* m,
                                                float* v, std::int64_t begin, std::int64_t end) {
  adamLoop(k, p, g, m, v, begin, end);
}

void updateBaseline(const AdamKernel& k, float* p, const float* g, float* m, float* v, std::int64_t begin,
                    std::int64_t end) {
  adamLoop(k, p, g, m, v, begin, end);
}

UpdateFunction updateForThisCpu() {
  const CpuFeatures& cpu = CpuFeatures::current();
  if (cpu.avx512) return updateAvx512;
  if (cpu.avx2) return updateAvx2;
  return updateBaseline;
}

}  // namespace

// Compiled for AVX-512, AVX2 and baseline x86-64 and chosen once by the CPU it runs on (CpuFeatures, an
// explicit dispatch rather than GCC's target_clones, which Clang 14 does not emit for member functions). The
// build compiles this file with -fno-math-errno, so that sqrt vectorises, and -ffp-contract=off, so
// that no version contracts a multiply-add and every CPU rounds alike.
void AdamKernel::update(float* p, const float* g, float* m, float* v, std::int64_t begin,
                        std::int64_t end) const {
  static const UpdateFunction kUpdate = updateForThisCpu();
  kUpdate(*this, p, g, m, v, begin, end);
}

}  // namespace lcpr
