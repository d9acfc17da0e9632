#pragma once
#include <torch/torch.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "data/SampleRecord.hpp"
#include "model/InputBatch.hpp"
#include "model/InputResolution.hpp"
#include "pipeline/DescriptorPipeline.hpp"
#include "pipeline/FramePreparer.hpp"
#include "pipeline/ReorderQueue.hpp"

namespace lcpr {

/// The frames of one triplet, in the order the network gets them: negatives, positive, query
/// (the reference's batch layout).
struct TripletFrames {
  std::vector<const SampleRecord*> samples;  ///< negatives..., positive, query
};

/// One triplet's network input, prepared on a loader thread, or why it could not be.
struct TripletInput {
  std::optional<InputBatch> batch;     ///< (negatives + 2) frames; empty when a frame failed
  std::vector<FrameFailure> failures;  ///< the frames that failed (index = position in the triplet)
  double prepare_seconds = 0.0;        ///< loader time spent on it (reading, decoding, projecting)
};

/// Reads and preprocesses the training triplets on background threads, in training order, ahead
/// of the network: while step k runs, the frames of the next `ahead` triplets are decoded,
/// resized, projected and normalised into their input tensors, so the network never waits for
/// JPEG decoding once the loaders keep up. Torch is touched on the loader threads only to fill
/// the input tensors (no autograd).
class TripletPrefetcher {
 public:
  /// Starts `threads` loader threads over `triplets` (consumed in this order by next()); the
  /// batches' images channels-last when the network is (InputBatch).
  TripletPrefetcher(const FramePreparer& preparer, const InputResolution& resolution, bool channels_last,
                    std::vector<TripletFrames> triplets, int threads, std::size_t ahead);
  ~TripletPrefetcher();
  TripletPrefetcher(const TripletPrefetcher&) = delete;
  TripletPrefetcher& operator=(const TripletPrefetcher&) = delete;

  /// The next triplet's input (blocks until it is ready). Call at most triplets.size() times.
  TripletInput next();
  std::size_t size() const { return triplets_.size(); }

 private:
  TripletInput prepare(const TripletFrames& t) const;

  const FramePreparer& preparer_;
  InputResolution resolution_;
  bool channels_last_ = false;
  std::vector<TripletFrames> triplets_;
  ReorderQueue<TripletInput> queue_;
  std::vector<std::thread> workers_;
};

}  // namespace lcpr
