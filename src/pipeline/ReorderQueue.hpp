#pragma once
// Torch-free.
#include <condition_variable>
#include <cstddef>
#include <map>
#include <mutex>
#include <utility>

namespace lcpr {

/// Items 0 .. n-1 produced ahead of one consumer by several producer threads, in any order, and
/// consumed in index order. Producers claim the next index and block while they are `capacity`
/// items ahead of the consumer (which bounds memory); stop() releases them.
template <typename T>
class ReorderQueue {
 public:
  ReorderQueue(std::size_t n, std::size_t capacity) : n_(n), capacity_(capacity) {}

  /// The next index to produce, or n when done or stopped. Blocks while too far ahead.
  std::size_t claim() {
    std::unique_lock<std::mutex> lock(mutex_);
    space_.wait(lock, [&] { return stop_ || next_claim_ < consumed_ + capacity_; });
    if (stop_ || next_claim_ >= n_) return n_;
    return next_claim_++;
  }
  /// Hands over item `index`.
  void put(std::size_t index, T item) {
    std::lock_guard<std::mutex> lock(mutex_);
    ready_.emplace(index, std::move(item));
    filled_.notify_all();
  }
  /// The next item in index order, once it is ready.
  T take() {
    std::unique_lock<std::mutex> lock(mutex_);
    filled_.wait(lock, [&] { return ready_.count(consumed_) > 0; });
    auto it = ready_.find(consumed_);
    T item = std::move(it->second);
    ready_.erase(it);
    ++consumed_;
    space_.notify_all();
    return item;
  }
  /// Producers' claim() returns n from now on.
  void stop() {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    space_.notify_all();
  }

 private:
  const std::size_t n_, capacity_;
  std::mutex mutex_;
  std::condition_variable space_, filled_;
  std::map<std::size_t, T> ready_;
  std::size_t next_claim_ = 0, consumed_ = 0;
  bool stop_ = false;
};

}  // namespace lcpr
