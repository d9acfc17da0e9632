#pragma once
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "core/PlaceXY.hpp"
#include "eval/PlaceRecognizer.hpp"
#include "loop/RegistrationResult.hpp"
#include "retrieval/PlaceMatch.hpp"

namespace lcpr {

/// How loop closures are detected along a drive.
struct LoopClosureSettings {
  /// Places seen in the last N seconds are not candidates (the trivial "loop" with the frames just
  /// before); a frame becomes searchable once the drive is this much past it.
  double exclude_recent_s = 30.0;
  double positive_radius_m = 9.0;  ///< a candidate within this distance of the frame is a true loop
  /// Accept a candidate when its squared L2 descriptor distance is <= this (a frozen threshold,
  /// chosen on other drives); < 0: chosen afterwards with this drive's ground truth, for reporting
  /// (an oracle figure): the one that reaches target_precision with the most recall, or without
  /// a target the one that maximises F1.
  double threshold = -1.0;
  double target_precision = -1.0;  ///< in (0, 1]; < 0: maximise F1 instead
};

/// Whether a candidate's LiDAR sweeps were registered (SweepRegistration) and agreed.
enum class LoopVerification {
  NotRun,  ///< no geometric check (the candidate counts on its descriptor distance alone)
  Passed,
  Failed,  ///< registration rejected it: never accepted, whatever its descriptor distance
};

/// One frame of the drive and its best loop-closure candidate.
struct LoopCandidate {
  std::size_t frame = 0;          ///< position along the drive
  PlaceRecord record;             ///< the frame's token, position, time
  bool has_candidate = false;     ///< false while no place is old enough to be searched
  PlaceMatch match;               ///< the nearest searchable place in descriptor space
  double match_distance_m = 0.0;  ///< metres between the frame and that place
  bool true_match = false;        ///< match_distance_m <= positive radius
  bool revisit = false;           ///< some searchable place lies within the radius (ground truth)
  double nearest_place_m = -1.0;  ///< metres to the nearest searchable place (-1: none)
  LoopVerification verification = LoopVerification::NotRun;
  RegistrationResult registration;  ///< when verification != NotRun
  bool accepted = false;            ///< distance passes the threshold and no check failed (set by summary())
};

/// Precision and recall of the detector over the drive. TP: accepted and true; FP: accepted and
/// false; FN: a revisit was possible but no true loop was accepted; TN: the rest.
struct LoopClosureSummary {
  double threshold = 0.0;  ///< squared L2 threshold applied
  bool threshold_from_max_f1 = false;
  bool threshold_from_target_precision = false;  ///< chosen for LoopClosureSettings::target_precision
  std::size_t frames = 0, frames_with_candidate = 0, frames_with_revisit = 0;
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  double precision = 0.0, recall = 0.0, f1 = 0.0;
};

/// Loop-closure detection over a drive: frames in time order; each is described,
/// searched among the places older than `exclude_recent_s`, then inserted into the recognizer's
/// database for later frames.
class LoopClosureDetector {
 public:
  LoopClosureDetector(PlaceRecognizer& recognizer, LoopClosureSettings settings = {});

  /// The next frame, already described (dim floats) with its record. Timestamps must not decrease.
  const LoopCandidate& step(const std::vector<float>& descriptor, const PlaceRecord& record);
  /// The next frame: described by the recognizer; its record from the frame (token, ego x/y, time).
  const LoopCandidate& step(const Frame& frame);

  /// Records the geometric check of frame `frame`'s candidate.
  void setVerification(std::size_t frame, const RegistrationResult& registration);

  /// Applies the threshold (fixed, or chosen: see LoopClosureSettings::threshold) to every frame
  /// so far and counts. With a target precision no threshold may reach, the result has
  /// threshold -1 and accepts nothing.
  LoopClosureSummary summary();
  const std::vector<LoopCandidate>& candidates() const { return candidates_; }
  const LoopClosureSettings& settings() const { return settings_; }

 private:
  struct Pending {
    std::vector<float> descriptor;
    PlaceRecord record;
  };
  void admitUpTo(std::int64_t timestamp_us);
  LoopClosureSummary count(double threshold) const;

  PlaceRecognizer& recognizer_;
  LoopClosureSettings settings_;
  std::deque<Pending> pending_;
  std::vector<LoopCandidate> candidates_;
};

}  // namespace lcpr
