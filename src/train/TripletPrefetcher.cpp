#include "train/TripletPrefetcher.hpp"

#include <chrono>
#include <exception>

namespace lcpr {

TripletPrefetcher::TripletPrefetcher(const FramePreparer& preparer, const InputResolution& resolution,
                                     bool channels_last, std::vector<TripletFrames> triplets, int threads,
                                     std::size_t ahead)
    : preparer_(preparer),
      resolution_(resolution),
      channels_last_(channels_last),
      triplets_(std::move(triplets)),
      queue_(triplets_.size(), std::max<std::size_t>(ahead, 1)) {
  for (int t = 0; t < std::max(threads, 1); ++t)
    workers_.emplace_back([this] {
      for (std::size_t i = queue_.claim(); i < triplets_.size(); i = queue_.claim())
        queue_.put(i, prepare(triplets_[i]));
    });
}

TripletPrefetcher::~TripletPrefetcher() {
  queue_.stop();
  for (auto& w : workers_) w.join();
}

TripletInput TripletPrefetcher::next() {
  return queue_.take();
}

TripletInput TripletPrefetcher::prepare(const TripletFrames& t) const {
  const auto start = std::chrono::steady_clock::now();
  TripletInput out;
  std::vector<PreparedFrame> frames;
  frames.reserve(t.samples.size());
  for (std::size_t i = 0; i < t.samples.size(); ++i) {
    try {
      frames.push_back(preparer_.prepare(*t.samples[i]));
    } catch (const std::exception& e) {
      out.failures.push_back({i, t.samples[i]->token, e.what()});
    }
  }
  if (out.failures.empty()) {
    InputBatch batch(static_cast<int64_t>(frames.size()), resolution_, channels_last_);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      try {
        batch.setCameras(static_cast<int64_t>(i), frames[i].cameras);
        batch.setRange(static_cast<int64_t>(i), frames[i].range);
      } catch (const std::exception& e) {
        out.failures.push_back({i, t.samples[i]->token, e.what()});
      }
    }
    if (out.failures.empty()) out.batch = std::move(batch);
  }
  out.prepare_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace lcpr
