#include "pipeline/DescriptorPipeline.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "core/Error.hpp"
#include "model/InputBatch.hpp"

namespace lcpr {
namespace {

/// What a loader thread hands to the network thread: a prepared frame or the error it met.
struct Slot {
  std::optional<PreparedFrame> frame;
  std::string error;
};

/// Frames produced ahead of the consumer, in any order, consumed in index order. Producers
/// block while they are `capacity` frames ahead of the consumer.
class ReorderQueue {
 public:
  ReorderQueue(std::size_t n, std::size_t capacity) : n_(n), capacity_(capacity) {}

  /// The next index to produce, or n when done/stopped. Blocks while too far ahead.
  std::size_t claim() {
    std::unique_lock<std::mutex> lock(mutex_);
    space_.wait(lock, [&] { return stop_ || next_claim_ < consumed_ + capacity_; });
    if (stop_ || next_claim_ >= n_) return n_;
    return next_claim_++;
  }
  void put(std::size_t index, Slot slot) {
    std::lock_guard<std::mutex> lock(mutex_);
    ready_.emplace(index, std::move(slot));
    filled_.notify_all();
  }
  /// Slot `consumed_` once it is ready.
  Slot take() {
    std::unique_lock<std::mutex> lock(mutex_);
    filled_.wait(lock, [&] { return ready_.count(consumed_) > 0; });
    auto it = ready_.find(consumed_);
    Slot s = std::move(it->second);
    ready_.erase(it);
    ++consumed_;
    space_.notify_all();
    return s;
  }
  void stop() {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    space_.notify_all();
  }

 private:
  const std::size_t n_, capacity_;
  std::mutex mutex_;
  std::condition_variable space_, filled_;
  std::map<std::size_t, Slot> ready_;
  std::size_t next_claim_ = 0, consumed_ = 0;
  bool stop_ = false;
};

InputResolution resolutionOf(const FramePreparerSettings& s) {
  InputResolution r;
  r.image_height = s.loader.cameras.height;
  r.image_width = s.loader.cameras.width;
  r.range_height = s.range.height;
  r.range_width = s.range.width;
  return r;
}

}  // namespace

DescriptorPipeline::DescriptorPipeline(LcprNet net, const DescriptorPipelineSettings& settings)
    : net_(std::move(net)), settings_(settings), preparer_(settings.frames), resolution_(resolutionOf(settings.frames)) {
  if (settings_.batch_size < 1) throw Error("descriptor pipeline: batch size must be >= 1");
  if (settings_.loader_threads < 1) throw Error("descriptor pipeline: loader threads must be >= 1");
  if (settings_.prefetch < 1) throw Error("descriptor pipeline: prefetch must be >= 1");
  resolution_.validate(net_->config().variant);
}

void DescriptorPipeline::prepareNetwork() {
  net_->eval();
  if (settings_.optimise) {
    torch::NoGradGuard no_grad;
    net_->optimiseForInference();
  }
}

torch::Tensor DescriptorPipeline::forward(const std::vector<PreparedFrame>& batch) {
  InputBatch input(static_cast<int64_t>(batch.size()), resolution_);
  for (std::size_t i = 0; i < batch.size(); ++i) {
    input.setCameras(static_cast<int64_t>(i), batch[i].cameras);
    input.setRange(static_cast<int64_t>(i), batch[i].range);
  }
  torch::NoGradGuard no_grad;
  return net_->forward(input.images, input.lidar);
}

torch::Tensor DescriptorPipeline::describeOne(const PreparedFrame& frame) {
  if (net_->is_training()) prepareNetwork();
  return forward({frame});
}

DescriptorSet DescriptorPipeline::describe(const std::vector<const SampleRecord*>& samples,
                                           const FrameTransforms& transforms, const ProgressFn& progress) {
  DescriptorSet out = describe(
      samples.size(), [&](std::size_t i) { return preparer_.prepare(*samples[i], transforms); }, progress);
  for (FrameFailure& f : out.failures) f.token = samples[f.index]->token;
  return out;
}

DescriptorSet DescriptorPipeline::describe(std::size_t n, const Producer& produce, const ProgressFn& progress) {
  prepareNetwork();
  const auto start = std::chrono::steady_clock::now();
  DescriptorSet out;
  out.valid.assign(n, 0);
  if (n == 0) {
    out.descriptors = torch::empty({0, 256}, torch::kFloat32);
    return out;
  }

  const std::size_t capacity =
      std::max<std::size_t>(static_cast<std::size_t>(settings_.prefetch), static_cast<std::size_t>(settings_.batch_size));
  ReorderQueue queue(n, capacity);
  std::vector<std::thread> workers;
  for (int t = 0; t < settings_.loader_threads; ++t)
    workers.emplace_back([&] {
      for (std::size_t i = queue.claim(); i < n; i = queue.claim()) {
        Slot slot;
        try {
          slot.frame = produce(i);
          slot.frame->index = i;
        } catch (const std::exception& e) {
          slot.error = e.what();
        }
        queue.put(i, std::move(slot));
      }
    });
  auto joinAll = [&] {
    queue.stop();
    for (auto& w : workers) w.join();
  };

  torch::Tensor descriptors;
  std::vector<PreparedFrame> batch;
  std::size_t done = 0;
  auto flush = [&] {
    if (batch.empty()) return;
    torch::Tensor d = forward(batch);
    if (!descriptors.defined()) {
      descriptors = torch::full({static_cast<int64_t>(n), d.size(1)}, std::numeric_limits<float>::quiet_NaN());
    }
    for (std::size_t b = 0; b < batch.size(); ++b) {
      descriptors[static_cast<int64_t>(batch[b].index)].copy_(d[static_cast<int64_t>(b)]);
      out.valid[batch[b].index] = 1;
    }
    batch.clear();
  };
  try {
    for (std::size_t i = 0; i < n; ++i) {
      Slot slot = queue.take();
      if (!slot.frame) {
        if (settings_.strict) throw Error(slot.error);
        out.failures.push_back({i, "", slot.error});
      } else {
        out.dropped_non_finite += slot.frame->dropped_non_finite;
        batch.push_back(std::move(*slot.frame));
      }
      if (batch.size() >= static_cast<std::size_t>(settings_.batch_size) || i + 1 == n) {
        flush();
        done = i + 1;
        if (progress) {
          const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          progress({done, n, out.failures.size(), secs});
        }
      }
    }
  } catch (...) {
    joinAll();
    throw;
  }
  joinAll();
  if (!descriptors.defined())  // every frame failed
    descriptors = torch::full({static_cast<int64_t>(n), 256}, std::numeric_limits<float>::quiet_NaN());
  out.descriptors = descriptors;
  return out;
}

}  // namespace lcpr
