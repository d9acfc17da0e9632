#pragma once
#include <cstddef>
#include <future>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "data/Frame.hpp"
#include "data/FrameLoader.hpp"
#include "data/SampleRecord.hpp"

namespace lcpr {

/// Loads each frame once for several consumers: the experiments of an evaluation all start from
/// the same query frame (decoded and resized once, not once per experiment). The first take(i)
/// loads sample i (on its caller's thread), the others wait for it and get a copy; after
/// `uses_per_frame` takes the frame is dropped, so memory stays bounded by how far the loader
/// threads run ahead. A load error reaches every take() of that frame. Thread-safe.
class SharedFrameCache {
 public:
  SharedFrameCache(const FrameLoader& loader, std::vector<const SampleRecord*> samples,
                   std::size_t uses_per_frame);

  /// A copy of the frame of samples[i]; throws the loader's lcpr::Error if it cannot be read.
  Frame take(std::size_t i);

  /// Frames held right now (for tests: bounded by the consumers' look-ahead).
  std::size_t held() const;

 private:
  struct Entry {
    std::shared_future<std::shared_ptr<const Frame>> frame;
    std::size_t remaining = 0;
  };

  const FrameLoader& loader_;
  std::vector<const SampleRecord*> samples_;
  std::size_t uses_;
  mutable std::mutex mutex_;
  std::unordered_map<std::size_t, Entry> entries_;
};

}  // namespace lcpr
