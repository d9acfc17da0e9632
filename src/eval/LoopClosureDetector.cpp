#include "eval/LoopClosureDetector.hpp"

#include <algorithm>
#include <cmath>

#include "core/Error.hpp"

namespace lcpr {
namespace {

double metres(const PlaceXY& a, const PlaceXY& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

}  // namespace

LoopClosureDetector::LoopClosureDetector(PlaceRecognizer& recognizer, LoopClosureSettings settings)
    : recognizer_(recognizer), settings_(settings) {
  if (!std::isfinite(settings_.exclude_recent_s) || settings_.exclude_recent_s < 0.0) {
    throw Error("loop closure: the excluded recent time must be >= 0 seconds");
  }
  if (!(settings_.positive_radius_m > 0.0)) throw Error("loop closure: the positive radius must be > 0 m");
  if (settings_.target_precision > 1.0)
    throw Error("loop closure: the target precision must be in (0, 1], got " +
                std::to_string(settings_.target_precision));
}

void LoopClosureDetector::admitUpTo(std::int64_t t) {
  const auto window = static_cast<std::int64_t>(std::llround(settings_.exclude_recent_s * 1e6));
  while (!pending_.empty() && pending_.front().record.timestamp_us <= t - window) {
    recognizer_.insert(pending_.front().descriptor, pending_.front().record);
    pending_.pop_front();
  }
}

const LoopCandidate& LoopClosureDetector::step(const std::vector<float>& descriptor,
                                               const PlaceRecord& record) {
  if (!candidates_.empty() && record.timestamp_us < candidates_.back().record.timestamp_us) {
    throw Error("loop closure: frame " + record.token +
                " is older than the frame before it (frames must come in time order)");
  }
  admitUpTo(record.timestamp_us);
  LoopCandidate c;
  c.frame = candidates_.size();
  c.record = record;
  const PlaceDatabase& db = recognizer_.database();
  for (const PlaceRecord& r : db.records()) {
    const double d = metres(r.xy, record.xy);
    if (c.nearest_place_m < 0.0 || d < c.nearest_place_m) c.nearest_place_m = d;
  }
  c.revisit = c.nearest_place_m >= 0.0 && c.nearest_place_m <= settings_.positive_radius_m;
  const std::vector<PlaceMatch> top = recognizer_.query(descriptor, 1);
  if (!top.empty()) {
    c.has_candidate = true;
    c.match = top.front();
    c.match_distance_m = metres(c.match.record.xy, record.xy);
    c.true_match = c.match_distance_m <= settings_.positive_radius_m;
  }
  pending_.push_back({descriptor, record});
  candidates_.push_back(std::move(c));
  return candidates_.back();
}

const LoopCandidate& LoopClosureDetector::step(const Frame& frame) {
  PlaceRecord record;
  record.token = frame.token.empty() ? "frame-" + std::to_string(candidates_.size()) : frame.token;
  record.xy = {frame.ego_pose.translation[0], frame.ego_pose.translation[1]};
  record.timestamp_us = frame.timestamp;
  return step(recognizer_.describe(frame), record);
}

LoopClosureSummary LoopClosureDetector::count(double threshold) const {
  LoopClosureSummary s;
  s.threshold = threshold;
  s.frames = candidates_.size();
  for (const LoopCandidate& c : candidates_) {
    const bool accepted =
        c.has_candidate && c.match.distance <= threshold && c.verification != LoopVerification::Failed;
    s.frames_with_candidate += c.has_candidate ? 1 : 0;
    s.frames_with_revisit += c.revisit ? 1 : 0;
    if (accepted && c.true_match) {
      ++s.tp;
    } else if (accepted) {
      ++s.fp;
    }
    if (c.revisit && !(accepted && c.true_match)) {
      ++s.fn;
    } else if (!accepted && !c.revisit) {
      ++s.tn;
    }
  }
  s.precision = s.tp + s.fp ? static_cast<double>(s.tp) / static_cast<double>(s.tp + s.fp) : 0.0;
  s.recall = s.tp + s.fn ? static_cast<double>(s.tp) / static_cast<double>(s.tp + s.fn) : 0.0;
  s.f1 = s.precision + s.recall > 0.0 ? 2.0 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  return s;
}

void LoopClosureDetector::setVerification(std::size_t frame, const RegistrationResult& registration) {
  LoopCandidate& c = candidates_.at(frame);
  c.registration = registration;
  c.verification = registration.accepted ? LoopVerification::Passed : LoopVerification::Failed;
}

LoopClosureSummary LoopClosureDetector::summary() {
  LoopClosureSummary best = count(settings_.threshold >= 0.0 ? settings_.threshold : -1.0);
  if (settings_.threshold < 0.0) {
    // Every distinct candidate distance is a possible threshold; keep the one with the most recall
    // at or above the target precision, or without a target the best F1 (the lowest threshold
    // among ties).
    const bool for_precision = settings_.target_precision > 0.0;
    std::vector<float> distances;
    for (const LoopCandidate& c : candidates_)
      if (c.has_candidate) distances.push_back(c.match.distance);
    std::sort(distances.begin(), distances.end());
    distances.erase(std::unique(distances.begin(), distances.end()), distances.end());
    for (float d : distances) {
      const LoopClosureSummary s = count(d);
      const bool better = for_precision ? s.tp > 0 && s.precision >= settings_.target_precision - 1e-12 &&
                                              s.recall > best.recall
                                        : s.f1 > best.f1;
      if (better) best = s;
    }
    best.threshold_from_target_precision = for_precision;
    best.threshold_from_max_f1 = !for_precision;
  }
  for (LoopCandidate& c : candidates_)
    c.accepted =
        c.has_candidate && c.match.distance <= best.threshold && c.verification != LoopVerification::Failed;
  return best;
}

}  // namespace lcpr
