#include "core/SplitProtocol.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string_view>
#include <unordered_set>

#include "core/Error.hpp"
#include "core/PointGrid2D.hpp"
#include "core/PythonIntSet.hpp"
#include "core/TokenHash.hpp"

namespace lcpr {
namespace {

constexpr double kMicrosecondsPerDay = 86400.0 * 1e6;

void checkSettings(const SplitSettings& s) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(s.database_spacing_m)) throw Error("split settings: database spacing must be > 0 m");
  if (!positive(s.positive_radius_m)) throw Error("split settings: positive radius must be > 0 m");
  if (!std::isfinite(s.train_days)) throw Error("split settings: train days must be finite");
  if (!(s.validation_fraction >= 0.0 && s.validation_fraction <= 1.0))
    throw Error("split settings: validation fraction must lie in [0, 1]");
  if (!(s.sampled_train_fraction >= 0.0 && s.sampled_train_fraction <= 1.0))
    throw Error("split settings: sampled training fraction must lie in [0, 1]");
}

void checkSamples(const std::vector<SplitSample>& samples) {
  std::unordered_set<std::string_view> seen;
  seen.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const SplitSample& s = samples[i];
    if (!std::isfinite(s.x) || !std::isfinite(s.y))
      throw Error("split sample " + std::to_string(i) + " (token " + s.token + "): position is not finite");
    if (!seen.insert(s.token).second) throw Error("split samples: token " + s.token + " appears twice");
  }
}

// The reference keeps positions in numpy float32 arrays.
double positionAsUsed(double v, bool f32) {
  return f32 ? static_cast<double>(static_cast<float>(v)) : v;
}

// Day of each sample since the earliest one. Reference: timestamps in a float32 array, the
// difference and the division by 86400e6 in float32 (86400e6 is exact in float32).
std::vector<double> daysSinceFirst(const std::vector<SplitSample>& samples, bool f32) {
  std::vector<double> days(samples.size());
  if (samples.empty()) return days;
  if (f32) {
    float t0 = std::numeric_limits<float>::infinity();
    for (const auto& s : samples) t0 = std::min(t0, static_cast<float>(static_cast<double>(s.timestamp)));
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const float dt = static_cast<float>(static_cast<double>(samples[i].timestamp)) - t0;
      days[i] = static_cast<double>(dt / static_cast<float>(kMicrosecondsPerDay));
    }
    return days;
  }
  std::int64_t t0 = std::numeric_limits<std::int64_t>::max();
  for (const auto& s : samples) t0 = std::min(t0, s.timestamp);
  for (std::size_t i = 0; i < samples.size(); ++i)
    days[i] = static_cast<double>(samples[i].timestamp - t0) / kMicrosecondsPerDay;
  return days;
}

/// The queries among `candidates` (indices, ascending, database ones included as the reference's
/// day rule includes them) that the draw picks: int(n * fraction) of the n non-database ones.
std::vector<std::size_t> drawQueries(const std::vector<SplitSample>& samples,
                                     const std::vector<std::size_t>& candidates,
                                     const std::vector<std::size_t>& database, double fraction,
                                     const SplitSettings& settings, PythonRandom* draws) {
  if (settings.validation_draw == ValidationDraw::Imported)
    throw Error("split protocol: imported splits are read from the reference's files, not drawn");
  if (settings.validation_draw == ValidationDraw::TokenHash) {
    std::vector<std::size_t> queries;
    std::vector<std::string> tokens;
    std::vector<bool> in_db(samples.size(), false);
    for (std::size_t i : database) in_db[i] = true;
    for (std::size_t i : candidates)
      if (!in_db[i]) {
        queries.push_back(i);
        tokens.push_back(samples[i].token);
      }
    std::vector<std::size_t> out;
    for (std::size_t k : SplitProtocol::selectValidation(tokens, fraction, settings.validation_seed))
      out.push_back(queries[k]);
    return out;
  }
  std::optional<PythonRandom> own;
  if (draws == nullptr) draws = &own.emplace(settings.validation_seed);
  const std::vector<std::int64_t> c(candidates.begin(), candidates.end()),
      d(database.begin(), database.end());
  std::vector<std::size_t> out;
  for (std::int64_t i : SplitProtocol::referenceDraw(c, d, fraction, *draws))
    out.push_back(static_cast<std::size_t>(i));
  return out;
}

void assignQueries(const std::vector<SplitSample>& samples, const std::vector<double>& days,
                   const std::vector<std::size_t>& database, const SplitSettings& settings,
                   PythonRandom* draws, std::vector<SplitRole>& roles) {
  std::vector<std::size_t> later, all;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    all.push_back(i);
    if (settings.location_trains && !(days[i] < settings.train_days)) later.push_back(i);
    if (roles[i] == SplitRole::Database) continue;
    roles[i] = settings.location_trains && days[i] < settings.train_days ? SplitRole::Train : SplitRole::Test;
  }
  if (settings.location_trains) {
    for (std::size_t i : drawQueries(samples, later, database, settings.validation_fraction, settings, draws))
      roles[i] = SplitRole::Validation;
  } else if (settings.sampled_train_fraction > 0.0) {
    for (std::size_t i :
         drawQueries(samples, all, database, settings.sampled_train_fraction, settings, draws))
      roles[i] = SplitRole::Train;
  }
}

void collect(SplitResult& r) {
  for (std::size_t i = 0; i < r.roles.size(); ++i) {
    switch (r.roles[i]) {
      case SplitRole::Database:
        r.database.push_back(i);
        break;
      case SplitRole::Train:
        r.train.push_back(i);
        break;
      case SplitRole::Validation:
        r.validation.push_back(i);
        break;
      case SplitRole::Test:
        r.test.push_back(i);
        break;
      case SplitRole::Dropped:
        r.dropped.push_back(i);
        if (r.query_role[i] == SplitRole::Train) ++r.counts.dropped_train;
        if (r.query_role[i] == SplitRole::Validation) ++r.counts.dropped_validation;
        if (r.query_role[i] == SplitRole::Test) ++r.counts.dropped_test;
        break;
    }
  }
  r.counts.samples = r.roles.size();
  r.counts.database = r.database.size();
  r.counts.train = r.train.size();
  r.counts.validation = r.validation.size();
  r.counts.test = r.test.size();
  r.counts.dropped = r.dropped.size();
}

}  // namespace

std::vector<std::size_t> SplitProtocol::selectDatabase(const std::vector<double>& x,
                                                       const std::vector<double>& y, double spacing_m) {
  PointGrid2D grid(spacing_m);
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (grid.nearestWithin(x[i], y[i], spacing_m) > spacing_m) {
      grid.add(x[i], y[i], static_cast<std::uint32_t>(i));
      kept.push_back(i);
    }
  }
  return kept;
}

std::vector<std::size_t> SplitProtocol::selectValidation(const std::vector<std::string>& tokens,
                                                         double fraction, std::uint64_t seed) {
  const auto n_val = static_cast<std::size_t>(std::floor(static_cast<double>(tokens.size()) * fraction));
  std::vector<std::size_t> order(tokens.size());
  std::vector<std::uint64_t> keys(tokens.size());
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    order[i] = i;
    keys[i] = validationKey(tokens[i], seed);
  }
  auto smaller = [&](std::size_t a, std::size_t b) {
    return keys[a] != keys[b] ? keys[a] < keys[b] : tokens[a] < tokens[b];
  };
  std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n_val), order.end(), smaller);
  order.resize(n_val);
  std::sort(order.begin(), order.end());
  return order;
}

std::vector<std::int64_t> SplitProtocol::referenceDraw(const std::vector<std::int64_t>& candidates,
                                                       const std::vector<std::int64_t>& database,
                                                       double fraction, PythonRandom& draws) {
  const std::vector<std::int64_t> population =
      PythonIntSet::difference(PythonIntSet::fromSequence(candidates), PythonIntSet::fromSequence(database))
          .toList();
  // int(len(population) * fraction): a float product, truncated.
  const auto k = static_cast<std::size_t>(static_cast<double>(population.size()) * fraction);
  return draws.sample(population, k);
}

SplitResult SplitProtocol::run(const std::vector<SplitSample>& samples, const SplitSettings& settings,
                               PythonRandom* draws) {
  checkSettings(settings);
  checkSamples(samples);
  const bool f32 = settings.reference_float32;
  std::vector<double> x(samples.size()), y(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    x[i] = positionAsUsed(samples[i].x, f32);
    y[i] = positionAsUsed(samples[i].y, f32);
  }

  SplitResult r;
  r.roles.assign(samples.size(), SplitRole::Test);
  const std::vector<std::size_t> db = selectDatabase(x, y, settings.database_spacing_m);
  for (std::size_t i : db) r.roles[i] = SplitRole::Database;
  assignQueries(samples, daysSinceFirst(samples, f32), db, settings, draws, r.roles);
  r.query_role = r.roles;

  PointGrid2D grid(settings.positive_radius_m);
  for (std::size_t i : db) grid.add(x[i], y[i], static_cast<std::uint32_t>(i));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (r.roles[i] == SplitRole::Database) continue;
    if (!(grid.nearestWithin(x[i], y[i], settings.positive_radius_m) < settings.positive_radius_m))
      r.roles[i] = SplitRole::Dropped;
  }
  collect(r);
  return r;
}

}  // namespace lcpr
