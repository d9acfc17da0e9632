#include "model/AsanTensorCache.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define LCPR_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LCPR_ASAN 1
#endif
#endif

#ifdef LCPR_ASAN
#include <c10/core/Allocator.h>
#include <c10/core/CPUAllocator.h>
#include <c10/core/impl/alloc_cpu.h>
#include <sanitizer/asan_interface.h>

#include <cstddef>
#include <mutex>
#include <unordered_map>
#include <vector>
#endif

namespace lcpr {

#ifdef LCPR_ASAN
namespace {

constexpr std::size_t kMinCachedBytes = std::size_t{128} << 10;
constexpr std::size_t kMaxCachedBytes = std::size_t{1} << 30;

// Exact-size free lists in front of c10's own aligned allocation (alloc_cpu / free_cpu). A network
// allocates the same activation sizes on every forward, so exact sizes are what comes back.
class CachingCpuAllocator final : public c10::Allocator {
 public:
  c10::DataPtr allocate(std::size_t n) const override {
    void* p = nullptr;
    if (n >= kMinCachedBytes) {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = free_.find(n);
      if (it != free_.end() && !it->second.empty()) {
        p = it->second.back();
        it->second.pop_back();
        cached_bytes_ -= n;
      }
    }
    if (p != nullptr) {
      ASAN_UNPOISON_MEMORY_REGION(p, n);
    } else {
      p = c10::alloc_cpu(n);
    }
    if (n >= kMinCachedBytes) {
      std::lock_guard<std::mutex> lock(mutex_);
      sizes_[p] = n;
    }
    return {p, p, &release, c10::Device(c10::DeviceType::CPU)};
  }

  c10::DeleterFnPtr raw_deleter() const override { return &release; }

  static CachingCpuAllocator& instance() {
    static CachingCpuAllocator* a = new CachingCpuAllocator();  // never destroyed: tensors outlive main
    return *a;
  }

 private:
  static void release(void* p) {
    if (p != nullptr) instance().put(p);
  }

  void put(void* p) const {
    std::size_t n = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = sizes_.find(p);
      if (it != sizes_.end()) {
        n = it->second;
        sizes_.erase(it);
        if (cached_bytes_ + n <= kMaxCachedBytes) {
          free_[n].push_back(p);
          cached_bytes_ += n;
          ASAN_POISON_MEMORY_REGION(p, n);
          return;
        }
      }
    }
    c10::free_cpu(p);
  }

  mutable std::mutex mutex_;
  mutable std::unordered_map<void*, std::size_t> sizes_;              // live cached-size blocks
  mutable std::unordered_map<std::size_t, std::vector<void*>> free_;  // size -> waiting blocks
  mutable std::size_t cached_bytes_ = 0;
};

}  // namespace

void useAsanTensorCache() {
  static std::once_flag once;
  std::call_once(once, [] { c10::SetCPUAllocator(&CachingCpuAllocator::instance(), /*priority=*/1); });
}
#else
void useAsanTensorCache() {}
#endif

}  // namespace lcpr
