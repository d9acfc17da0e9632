#pragma once
// A measured choice of the inference layout: the candidates of InferenceLayout timed on this CPU
// for one network and input size, the fastest applied, the timings kept in the layout cache
// (data/LayoutCache.hpp) so that the next start reads them instead of measuring.
//
// The default choice (InferenceLayout::forThisCpu()) follows the CPU's vector extensions, from
// measurements on the CPU kinds in BENCHMARKS.md; which layout wins depends on the
// microarchitecture as well (oneDNN's AVX2 kernels were faster channels-last on an AVX-512 CPU
// capped to AVX2, slower on an AVX2-only one), so on another kind of CPU this measurement is what
// makes the optimised network never slower than the plain one. Every candidate gives the same
// descriptor within float rounding (the parity tests check each); which one runs is recorded.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "data/LayoutCache.hpp"
#include "model/InferenceLayout.hpp"
#include "model/InputResolution.hpp"
#include "model/LcprNet.hpp"

namespace lcpr {

struct InferenceLayoutChoice {
  InferenceLayout layout;            ///< the fastest candidate, now set on the network
  std::map<std::string, double> ms;  ///< milliseconds a forward by candidate name (min over the timed ones)
  bool from_cache = false;           ///< read from the cache file rather than measured now
  std::string key;                   ///< the cache key: CPU, network, precision, input, batch, threads

  /// Times every InferenceLayout::candidates() on `net` at its precision (the unfolded one only at
  /// Fp32; per candidate `warmup` untimed and `forwards` timed forwards, the fastest counted, on
  /// random input of `resolution` with `batch` frames, at LibTorch's current thread count, without
  /// gradients), sets the fastest with
  /// net->setInferenceLayout and applies it (optimiseForInference). With a non-empty
  /// `cache_file`: an entry of the same key there is used without measuring, and a new
  /// measurement is added to the file. Throws lcpr::Error naming the cache file if it is corrupt
  /// or cannot be written.
  static InferenceLayoutChoice choose(LcprNet& net, const InputResolution& resolution, int64_t batch,
                                      const std::filesystem::path& cache_file, int warmup = 1,
                                      int forwards = 3);

  /// The cache file's kind: inference-layouts.json, the names of InferenceLayout::candidates().
  static const LayoutCacheKind& cacheKind();

  /// The cache key of `net` (variant, padding, precision) at this input on this CPU and thread count.
  static std::string keyOf(const LcprNet& net, const InputResolution& resolution, int64_t batch);
};

}  // namespace lcpr
