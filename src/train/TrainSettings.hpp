#pragma once
// Torch-free, so that the CLI and the config reader build without LibTorch.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "model/InputResolution.hpp"
#include "model/ModelConfig.hpp"
#include "train/DistributedSettings.hpp"
#include "train/TrainingSpeedups.hpp"
#include "train/TripletMiner.hpp"

namespace lcpr {

/// Everything `lcpr train` does. Defaults are the reference's config/config.yaml and
/// tools/runner.py (docs/PROTOCOL.md "Training"); README "Training" lists the config-file keys.
struct TrainSettings {
  // Data.
  std::filesystem::path dataroot;  ///< nuScenes dataroot (holding v1.0-*/)
  std::filesystem::path splits;    ///< the splits file of `lcpr prepare` (database, train, val roles)
  std::filesystem::path out;       ///< output folder: checkpoints/, last.pth.tar, metrics.jsonl

  // Network and its initialisation.
  ModelConfig model;                 ///< variant, circular padding
  InputResolution resolution;        ///< image and range-image sizes (paper: 256x704, 32x1056)
  std::filesystem::path pretrained;  ///< torchvision ResNet-18 state dict ("": random initialisation)
  std::filesystem::path init;        ///< start from this checkpoint's weights ("": none)
  /// With `init`: also continue its epoch count and learning-rate schedule (the reference's
  /// resume_path + resume_scheduler: true); otherwise epoch 1 with the initial learning rate.
  bool init_scheduler = false;

  // The protocol.
  double positive_radius_m = 9.0;   ///< nonTrivPosDistThres: the positive lies within this, metres
  double negative_radius_m = 18.0;  ///< posDistThr: negatives lie beyond this, metres
  TripletMiningSettings mining;     ///< nNegSample, nNeg * 10, nNeg, margin

  // Optimisation: Adam, StepLR stepped once per epoch.
  double lr = 1e-5;           ///< Adam's learning rate in epoch 1
  double adam_beta1 = 0.9;    ///< PyTorch's default
  double adam_beta2 = 0.999;  ///< PyTorch's default
  double adam_eps = 1e-8;     ///< PyTorch's default
  int lr_step_size = 6;       ///< StepLR step_size, epochs (the reference's config.yaml at HEAD)
  double lr_gamma = 0.5;      ///< StepLR gamma
  /// Epochs to run, numbered 1 .. epochs. The reference's num_epochs: 120 runs epochs 1 .. 119
  /// (range(starting_epoch + 1, num_epochs)), hence 119; the config key num_epochs keeps that meaning.
  int epochs = 119;
  /// Queries per optimiser step on each process (gradients summed, then averaged over all the
  /// queries of the step on every process). 1: the reference.
  int accumulate = 1;

  // The run.
  std::uint64_t seed = 1;      ///< LibTorch's generator (weight initialisation) and TrainRng (order, draws)
  int threads = 0;             ///< LibTorch intra-op threads; 0: the cores available (divided among --nproc)
  int loader_threads = 2;      ///< threads reading and preprocessing frames ahead of the network
  int prefetch_steps = 2;      ///< training steps prepared ahead (bounds memory: 8 frames each)
  int cache_batch = 4;         ///< frames per forward pass in the descriptor cache and validation
  bool optimise_cache = true;  ///< cache and validation with folded BatchNorm (within 1e-4; faster)
  /// Channels-last maps and convolution weights in the training forward/backward; unset: this
  /// CPU's choice (TrainingSpeedups::forCpu). Changes rounding only.
  std::optional<bool> channels_last;
  /// The layout and the attention's products timed on this CPU at the run's sizes before the first
  /// step (train/TrainingLayoutChoice.hpp; cached per machine), the fastest taken: instead of
  /// channels_last and of this CPU's choice. Rounding only.
  bool measure_layout = false;
  /// bf16 autocast of the training forward (TrainPrecision); fp32 is the reference's arithmetic.
  TrainPrecision precision = TrainPrecision::Fp32;
  bool fused_adam = true;  ///< FusedAdam (one pass over memory) instead of LibTorch's Adam; rounding only
  /// The attention's products as oneDNN convolutions where this CPU's choice takes them
  /// (TrainingSpeedups::conv_attention); false: LibTorch's matrix products. Rounding only.
  bool conv_attention = true;
  /// The speed-ups these settings take on this CPU (channels_last, precision, fused_adam,
  /// conv_attention); lcpr::Error where the precision cannot run here.
  TrainingSpeedups speedups() const;
  /// BatchNorm in training: false (the reference) normalises each step's batch (query, positive,
  /// negatives) with its own statistics and updates the running ones; true keeps every BatchNorm
  /// in eval mode (running statistics fixed, scale and shift still learnt), so that training
  /// optimises exactly the function that is evaluated (docs/LEARNING.md).
  bool freeze_batchnorm = false;
  /// Negative controls for experiments and tests, never for real training (docs/LEARNING.md).
  /// shuffled_positives: every triplet gets the positive of the next triplet in the epoch's random
  /// order (a frame of another place); the negatives stay true ones.
  bool shuffled_positives = false;
  /// shuffled_places: the positions of the database frames, and of the training queries, are
  /// permuted among themselves before mining (validation keeps the true ones), so positives and
  /// negatives are chosen by wrong places: the recipe keeps its form but loses all of its signal,
  /// and a network trained so must not learn to recognise places.
  bool shuffled_places = false;
  bool validate = true;            ///< validation Recall@N after every epoch (needs val queries)
  bool strict = false;             ///< a frame that cannot be read stops the run (default: reported, skipped)
  int checkpoint_every_steps = 0;  ///< also write last.pth.tar every N steps (0: only per epoch)
  /// Also write last.pth.tar mid-epoch once this many minutes have passed since the last
  /// checkpoint (0: never), so a killed run loses at most this much work. Where it happens does
  /// not change what is computed.
  double checkpoint_every_minutes = 10.0;
  /// Stop after this many optimiser steps in this invocation, writing last.pth.tar (0: no limit);
  /// --resume continues from there (tests, step-time measurements, time-boxed jobs).
  int max_steps = 0;
  int keep_checkpoints = 0;  ///< epoch checkpoints kept (oldest removed first); 0: all
  bool resume = false;       ///< continue <out>/last.pth.tar exactly
  /// Which of lr, step_size and gamma were given (option or config file) rather than left at
  /// their defaults: a resumed run refuses given values that differ from the schedule it continues.
  struct ScheduleGiven {
    bool lr = false, step_size = false, gamma = false;
  } schedule_given;
  DistributedSettings distributed;

  /// Throws lcpr::Error naming the first setting out of range, or above the bounds of this
  /// machine (threads, memory: docs/LIMITS.md).
  void check() const;
  /// Estimated peak memory of one training process with these settings, bytes.
  std::uint64_t memoryBytes() const;
};

}  // namespace lcpr
