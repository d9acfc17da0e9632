#pragma once
#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/RecallAtN.hpp"
#include "model/LcprNet.hpp"
#include "pipeline/DescriptorPipeline.hpp"
#include "train/CheckpointFiles.hpp"
#include "train/DistributedContext.hpp"
#include "train/GradientSync.hpp"
#include "train/MetricsLog.hpp"
#include "train/QueryNeighbourhoods.hpp"
#include "train/ShardedDescriber.hpp"
#include "train/StepLrSchedule.hpp"
#include "train/TrainRng.hpp"
#include "train/TrainSettings.hpp"
#include "train/TrainState.hpp"
#include "train/TrainingData.hpp"
#include "train/TripletPrefetcher.hpp"

namespace lcpr {

/// What a run achieved.
struct TrainResult {
  std::int64_t completed_epochs = 0;  ///< epochs finished, this run and any it resumed
  nlohmann::json history;             ///< one summary per finished epoch (loss, Recall@N, times, counts)
  std::optional<RecallAtN> initial_recall;  ///< validation before the first step (validate_initial)
  std::optional<RecallAtN> final_recall;    ///< validation after the last epoch
  std::size_t failed_frames = 0;            ///< frames that failed in this invocation (reported and skipped)
  bool checkpoint_failed = false;           ///< the last checkpoint could not be written
  bool stopped_early = false;               ///< max_steps ended the run before its last epoch
  std::filesystem::path last_checkpoint;    ///< the newest checkpoint on disk
};

/// The reference training protocol (docs/PROTOCOL.md "Training"; tools/runner.py and
/// dataset/NuScenesDataset.py of the reference) on one process or as one rank of a
/// data-parallel run:
///   for each epoch: the descriptor cache of the database and the training queries (eval mode,
///   sharded over the ranks) -> planEpoch (order, positives, negatives, negative cache) -> one
///   optimiser step per `world_size * accumulate` queries: negatives, positive and query as ONE
///   batch in train mode (BatchNorm batch statistics), triplet margin loss (PyTorch's
///   triplet_margin_loss: mean over the negatives of [d(q,p) - d(q,n) + m]_+, d Euclidean with
///   eps 1e-6), gradients averaged over the step's queries, Adam -> StepLR.step() -> validation
///   Recall@1/5/10/20 -> checkpoint.
/// Only rank 0 writes files and prints.
class Trainer {
 public:
  /// Reads the data, builds the network (seeded; ResNet-18 or checkpoint initialisation), the
  /// optimiser and the schedule, and with settings.resume restores <out>/last.pth.tar.
  /// `out` receives rank 0's progress and messages, `warnings` one "lcpr: warning: ..." line for
  /// each thing that went wrong without stopping the run (a skipped frame, a checkpoint or log
  /// line that could not be written).
  Trainer(const TrainSettings& settings, DistributedContext& dist, std::ostream& out, std::ostream& warnings);
  ~Trainer();

  /// Validates the weights before training (an "epoch 0" line in the log); part of run() when
  /// validate_initial is set.
  RecallAtN validateInitial();
  /// Runs the remaining epochs.
  TrainResult run(bool validate_initial = false);

  LcprNet net() const { return net_; }
  const TrainState& state() const { return state_; }

 private:
  void buildNetwork();
  /// TrainSettings::measure_layout: rank 0 times the layouts (TrainingLayoutChoice, cached), every
  /// rank takes its choice into speedups_.
  void measureLayout();
  void restore();
  std::string fingerprint() const;
  void beginEpoch(std::int64_t epoch);
  /// Returns false when max_steps stopped it before its last step.
  bool trainEpoch(std::int64_t epoch);
  void trainStep(std::int64_t epoch, std::int64_t step, std::int64_t steps, TripletPrefetcher& prefetcher);
  void finishEpoch(std::int64_t epoch);
  std::optional<RecallAtN> validate(std::int64_t epoch);
  SharedDescriptors describe(const std::vector<const SampleRecord*>& samples, const std::string& label);
  void reportFailures(const std::vector<FrameFailure>& failures, std::int64_t epoch, std::int64_t step,
                      const std::string& phase);
  void writeCheckpoint(bool epoch_end);
  void logLine(const nlohmann::json& line);

  TrainSettings settings_;
  DistributedContext& dist_;
  std::ostream& out_;
  std::ostream& warnings_;
  bool tty_ = false;
  TrainingData data_;
  QueryNeighbourhoods hoods_;
  LcprNet net_{nullptr};
  std::vector<torch::Tensor> params_;
  std::unique_ptr<torch::optim::Adam> optimizer_;  ///< FusedAdam or LibTorch's (speedups_)
  TrainingSpeedups speedups_;                      ///< of the training step, on this CPU
  std::map<std::string, double> layout_ms_;        ///< measureLayout's timings (rank 0), ms a step
  std::unique_ptr<StepLrSchedule> schedule_;
  std::unique_ptr<DescriptorPipeline> pipeline_;
  std::unique_ptr<ShardedDescriber> describer_;
  std::unique_ptr<GradientSync> sync_;
  std::unique_ptr<CheckpointFiles> files_;
  std::unique_ptr<MetricsLog> log_;
  TrainRng rng_;
  TrainState state_;
  /// Database descriptors from the latest validation, while the weights have not changed since:
  /// the next epoch's cache reuses them (computed in the same batches, so the same bits).
  std::optional<SharedDescriptors> fresh_database_;
  std::size_t failed_frames_ = 0;
  bool checkpoint_failed_ = false;
  bool log_failed_ = false;
  std::string last_written_;  ///< what last.pth.tar holds, for messages
  std::chrono::steady_clock::time_point last_checkpoint_time_ = std::chrono::steady_clock::now();
  std::int64_t steps_this_run_ = 0;  ///< optimiser steps taken by this invocation (max_steps)
  bool stopped_ = false;             ///< max_steps reached
  bool stop_requested_ = false;      ///< a rank was asked to stop (core/StopRequest.hpp)
  /// What last.pth.tar holds, for the message of a stopped run.
  std::string keptText() const;
};

}  // namespace lcpr
