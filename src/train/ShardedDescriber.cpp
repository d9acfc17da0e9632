#include "train/ShardedDescriber.hpp"

#include <limits>

#include "core/Error.hpp"
#include "train/FrameFailureText.hpp"

namespace lcpr {
namespace {

constexpr int64_t kDim = 256;

}  // namespace

SharedDescriptors ShardedDescriber::describe(const std::vector<const SampleRecord*>& samples, bool strict,
                                             const Progress& progress) {
  const std::size_t n = samples.size();
  const std::size_t world = static_cast<std::size_t>(dist_.worldSize());
  const std::size_t chunk = (n + world - 1) / world;
  const std::size_t begin = std::min(n, chunk * static_cast<std::size_t>(dist_.rank()));
  const std::size_t end = std::min(n, begin + chunk);
  const std::vector<const SampleRecord*> mine(samples.begin() + static_cast<std::ptrdiff_t>(begin),
                                              samples.begin() + static_cast<std::ptrdiff_t>(end));
  const DescriptorSet set = pipeline_.describe(mine, {}, progress);

  SharedDescriptors out;
  if (world == 1) {
    out.descriptors = set.descriptors.contiguous();
    out.valid = set.valid;
    out.failures = set.failures;
  } else {
    // This rank's block padded to `chunk` rows, with its valid flags as a last column.
    torch::Tensor block =
        torch::full({static_cast<int64_t>(chunk), kDim + 1}, std::numeric_limits<float>::quiet_NaN());
    const int64_t rows = static_cast<int64_t>(end - begin);
    if (rows > 0) {
      block.narrow(0, 0, rows).narrow(1, 0, kDim).copy_(set.descriptors);
      torch::Tensor flags = torch::empty({rows}, torch::kFloat32);
      float* f = flags.data_ptr<float>();
      for (int64_t i = 0; i < rows; ++i) f[i] = static_cast<float>(set.valid[static_cast<std::size_t>(i)]);
      block.narrow(0, 0, rows).select(1, kDim).copy_(flags);
    }
    const torch::Tensor all =
        dist_.allgather(block).reshape({-1, kDim + 1}).narrow(0, 0, static_cast<int64_t>(n));
    out.descriptors = all.narrow(1, 0, kDim).contiguous();
    const torch::Tensor flags = all.select(1, kDim).contiguous();
    out.valid.resize(n);
    for (std::size_t i = 0; i < n; ++i) out.valid[i] = flags.data_ptr<float>()[i] == 1.0f ? 1 : 0;
    for (const std::string& text : dist_.allgatherText(encodeFrameFailures(set.failures, begin)))
      decodeFrameFailures(text, out.failures);
  }
  if (strict && !out.failures.empty()) throw Error(out.failures.front().message);
  return out;
}

}  // namespace lcpr
