#include "pipeline/DescriptorPipeline.hpp"

#include <chrono>
#include <exception>
#include <limits>
#include <optional>
#include <thread>

#include "core/Error.hpp"
#include "model/InputBatch.hpp"
#include "pipeline/ReorderQueue.hpp"

namespace lcpr {
namespace {

/// What a loader thread hands to the network thread: a prepared frame or the error it met.
struct Slot {
  std::optional<PreparedFrame> frame;
  std::string error;
};

}  // namespace

DescriptorPipeline::DescriptorPipeline(LcprNet net, const DescriptorPipelineSettings& settings)
    : net_(std::move(net)),
      settings_(settings),
      preparer_(settings.frames),
      resolution_(settings.frames.resolution()) {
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
  prepared_ = true;
}

torch::Tensor DescriptorPipeline::forward(const std::vector<PreparedFrame>& batch) {
  InputBatch input(static_cast<int64_t>(batch.size()), resolution_, net_->channelsLast());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    input.setCameras(static_cast<int64_t>(i), batch[i].cameras);
    input.setRange(static_cast<int64_t>(i), batch[i].range);
  }
  torch::NoGradGuard no_grad;
  // A network moved to another device (a CUDA build) gets its input there; results come back to
  // the CPU. On the CPU both moves are no-ops.
  const std::vector<torch::Tensor> params = net_->parameters();
  const torch::Device device = params.empty() ? torch::Device(torch::kCPU) : params.front().device();
  return net_->forward(input.images.to(device), input.lidar.to(device)).to(torch::kCPU);
}

torch::Tensor DescriptorPipeline::describeOne(const PreparedFrame& frame) {
  if (!prepared_ || net_->is_training()) prepareNetwork();
  return forward({frame});
}

DescriptorSet DescriptorPipeline::describe(const std::vector<const SampleRecord*>& samples,
                                           const FrameTransforms& transforms, const ProgressFn& progress) {
  DescriptorSet out = describe(
      samples.size(), [&](std::size_t i) { return preparer_.prepare(*samples[i], transforms); }, progress);
  for (FrameFailure& f : out.failures) f.token = samples[f.index]->token;
  return out;
}

DescriptorSet DescriptorPipeline::describe(std::size_t n, const Producer& produce,
                                           const ProgressFn& progress) {
  prepareNetwork();
  const auto start = std::chrono::steady_clock::now();
  DescriptorSet out;
  out.valid.assign(n, 0);
  if (n == 0) {
    out.descriptors = torch::empty({0, kDescriptorDim}, torch::kFloat32);
    return out;
  }

  const std::size_t capacity = std::max<std::size_t>(static_cast<std::size_t>(settings_.prefetch),
                                                     static_cast<std::size_t>(settings_.batch_size));
  ReorderQueue<Slot> queue(n, capacity);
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
      descriptors =
          torch::full({static_cast<int64_t>(n), d.size(1)}, std::numeric_limits<float>::quiet_NaN());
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
    descriptors =
        torch::full({static_cast<int64_t>(n), kDescriptorDim}, std::numeric_limits<float>::quiet_NaN());
  out.descriptors = descriptors;
  return out;
}

}  // namespace lcpr
