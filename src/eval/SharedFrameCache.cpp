#include "eval/SharedFrameCache.hpp"

#include "core/Error.hpp"

namespace lcpr {

SharedFrameCache::SharedFrameCache(const FrameLoader& loader, std::vector<const SampleRecord*> samples,
                                   std::size_t uses_per_frame)
    : loader_(loader), samples_(std::move(samples)), uses_(uses_per_frame) {
  if (uses_ == 0) throw Error("frame cache: uses per frame must be >= 1");
}

Frame SharedFrameCache::take(std::size_t i) {
  if (i >= samples_.size()) throw Error("frame cache: sample " + std::to_string(i) + " out of range");
  std::shared_future<std::shared_ptr<const Frame>> future;
  std::promise<std::shared_ptr<const Frame>> promise;
  bool loads = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(i);
    if (it == entries_.end()) {
      loads = true;
      it = entries_.emplace(i, Entry{promise.get_future().share(), uses_}).first;
    }
    future = it->second.frame;
  }
  if (loads) {
    try {
      promise.set_value(std::make_shared<const Frame>(loader_.load(*samples_[i])));
    } catch (...) {
      promise.set_exception(std::current_exception());
    }
  }
  auto release = [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(i);
    if (it != entries_.end() && --it->second.remaining == 0) entries_.erase(it);
  };
  try {
    Frame copy = *future.get();
    release();
    return copy;
  } catch (...) {
    release();
    throw;
  }
}

std::size_t SharedFrameCache::held() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

}  // namespace lcpr
