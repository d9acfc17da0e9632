#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core/LocationPolicy.hpp"
#include "core/PointGrid2D.hpp"
#include "core/PythonRandom.hpp"
#include "core/SplitProtocol.hpp"
#include "core/TokenHash.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

constexpr std::int64_t kT0 = 1533000000000000;  // 2018-07-31, microseconds
constexpr double kDay = 86400e6;

std::string token(std::size_t i) {
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(splitMix64(i)),
                static_cast<unsigned long long>(splitMix64(i + 1000003)));
  return buf;
}

SplitSample at(std::size_t i, double x, double y, std::int64_t t = kT0) {
  return {token(i), x, y, t};
}

SplitSettings exact() {
  SplitSettings s;
  s.reference_float32 = false;
  return s;
}

std::vector<std::size_t> range(std::size_t a, std::size_t b) {
  std::vector<std::size_t> v;
  for (std::size_t i = a; i < b; ++i) v.push_back(i);
  return v;
}

TEST(SplitProtocol, PointsOnALineHalfAMetreApart) {
  // x = 0, 0.5, ..., 10: kept when > 1 m from every kept one -> 0, 1.5, 3, ..., 9 (7 samples).
  std::vector<SplitSample> s;
  for (std::size_t i = 0; i <= 20; ++i) s.push_back(at(i, 0.5 * static_cast<double>(i), 7.0));
  for (bool f32 : {false, true}) {
    SplitSettings settings;
    settings.reference_float32 = f32;
    const SplitResult r = SplitProtocol::run(s, settings);
    EXPECT_EQ(r.database, (std::vector<std::size_t>{0, 3, 6, 9, 12, 15, 18}));
    EXPECT_EQ(r.counts.samples, 21u);
    EXPECT_EQ(r.counts.database, 7u);
    EXPECT_EQ(r.counts.train, 14u);  // all on day 0
    EXPECT_EQ(r.counts.validation + r.counts.test + r.counts.dropped, 0u);
  }
}

TEST(SplitProtocol, ExactlyOneMetreIsNotFarther) {
  std::vector<SplitSample> s;
  for (std::size_t i = 0; i < 4; ++i) s.push_back(at(i, static_cast<double>(i), 0.0));
  EXPECT_EQ(SplitProtocol::run(s, exact()).database, (std::vector<std::size_t>{0, 2}));
}

TEST(SplitProtocol, RevisitsBecomeQueries) {
  // Pass 1 at y = 0 (x = 0, 3, 6, 9): all database. Pass 2 at y = 0.4: within 0.4 m -> queries.
  // Pass 3 at y = 1.2: 1.2 m from pass 1 (and 0.8 m from pass 2, which is not in the database) -> database.
  std::vector<SplitSample> s;
  std::size_t i = 0;
  for (double y : {0.0, 0.4, 1.2})
    for (double x : {0.0, 3.0, 6.0, 9.0}) s.push_back(at(i++, x, y));
  const SplitResult r = SplitProtocol::run(s, exact());
  EXPECT_EQ(r.database, (std::vector<std::size_t>{0, 1, 2, 3, 8, 9, 10, 11}));
  EXPECT_EQ(r.train, (std::vector<std::size_t>{4, 5, 6, 7}));
}

TEST(SplitProtocol, Day105Boundary) {
  // One database sample, then queries within 1 m of it at these days.
  const std::vector<std::int64_t> offsets = {0,
                                             static_cast<std::int64_t>(104.999 * kDay),
                                             static_cast<std::int64_t>(105 * kDay) - 1,
                                             static_cast<std::int64_t>(105 * kDay),
                                             static_cast<std::int64_t>(105 * kDay) + 1,
                                             static_cast<std::int64_t>(200 * kDay)};
  std::vector<SplitSample> s = {at(0, 0.0, 0.0, kT0)};
  for (std::size_t k = 0; k < offsets.size(); ++k)
    s.push_back(at(1 + k, 0.1 * static_cast<double>(k), 0.0, kT0 + offsets[k]));
  const SplitResult r = SplitProtocol::run(s, exact());
  EXPECT_EQ(r.database, std::vector<std::size_t>{0});
  EXPECT_EQ(r.train, (std::vector<std::size_t>{1, 2, 3}));
  EXPECT_EQ(r.test, (std::vector<std::size_t>{4, 5, 6}));  // floor(3 * 0.25) = 0 validation
  EXPECT_TRUE(r.validation.empty());
  // Day 0 is the earliest sample of the location, whichever position it has in the walk: with
  // the last sample one day before the others, every other day grows by one.
  std::vector<SplitSample> late_first = s;
  late_first[6].timestamp = kT0 - static_cast<std::int64_t>(kDay);
  const SplitResult r2 = SplitProtocol::run(late_first, exact());
  EXPECT_EQ(r2.train, (std::vector<std::size_t>{1, 6}));  // days 1 and 0; 104.999 became 105.999
}

TEST(SplitProtocol, ValidationIsFloorOfAQuarterOfTheLaterQueries) {
  for (std::size_t n : {0u, 1u, 3u, 4u, 7u, 40u, 401u}) {
    std::vector<SplitSample> s = {at(0, 0.0, 0.0, kT0)};
    for (std::size_t k = 0; k < n; ++k)
      s.push_back(
          at(1 + k, 0.5, 0.5, kT0 + static_cast<std::int64_t>(106 * kDay) + static_cast<std::int64_t>(k)));
    const SplitResult r = SplitProtocol::run(s, SplitSettings{});
    EXPECT_EQ(r.counts.validation, n / 4) << n;
    EXPECT_EQ(r.counts.test, n - n / 4) << n;
    EXPECT_EQ(r.counts.train, 0u);
  }
}

TEST(SplitProtocol, PositiveRadiusDropsQueriesWithoutANearDatabaseSample) {
  // 10 m database spacing: 0 and 20 join the database; 8.9, 9.0, 30 and 11.5 are queries.
  // Nearest database sample: 8.9 m (kept), 9.0 m (dropped: not closer than 9), 10 m (dropped), 8.5 m (kept).
  std::vector<SplitSample> s;
  std::size_t i = 0;
  for (double x : {0.0, 20.0, 8.9, 9.0, 30.0, 11.5}) s.push_back(at(i++, x, 0.0));
  SplitSettings settings = exact();
  settings.database_spacing_m = 10.0;
  const SplitResult r = SplitProtocol::run(s, settings);
  EXPECT_EQ(r.database, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(r.train, (std::vector<std::size_t>{2, 5}));
  EXPECT_EQ(r.dropped, (std::vector<std::size_t>{3, 4}));
  EXPECT_EQ(r.counts.dropped, 2u);
  EXPECT_EQ(r.counts.dropped_train, 2u);
  EXPECT_EQ(r.query_role[3], SplitRole::Train);
  EXPECT_EQ(r.roles[3], SplitRole::Dropped);
}

TEST(SplitProtocol, WithTheReferenceSettingsNoQueryIsEverDropped) {
  // Every non-database sample lies within 1 m of a database one, hence within 9 m.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> step(0.0, 0.7);
  std::vector<SplitSample> s;
  double x = 0, y = 0;
  for (std::size_t i = 0; i < 3000; ++i) {
    x += step(rng);
    y += step(rng);
    s.push_back(at(i, x, y, kT0 + static_cast<std::int64_t>(i) * 5000000000LL));
  }
  const SplitResult r = SplitProtocol::run(s, SplitSettings{});
  EXPECT_EQ(r.counts.dropped, 0u);
  EXPECT_GT(r.counts.train, 0u);
  EXPECT_GT(r.counts.validation, 0u);
  EXPECT_EQ(r.counts.database + r.counts.train + r.counts.validation + r.counts.test, 3000u);
}

TEST(SplitProtocol, TestOnlyLocation) {
  std::vector<SplitSample> s;
  for (std::size_t i = 0; i <= 20; ++i)
    s.push_back(at(i, 0.5 * static_cast<double>(i), 0.0, kT0 + static_cast<std::int64_t>(i * 10 * kDay)));
  SplitSettings settings;
  settings.location_trains = false;
  const SplitResult r = SplitProtocol::run(s, settings);
  EXPECT_EQ(r.counts.database, 7u);
  EXPECT_EQ(r.counts.test, 14u);
  EXPECT_EQ(r.counts.train + r.counts.validation, 0u);
  EXPECT_TRUE(locationTrainsByDefault("boston-seaport"));
  EXPECT_FALSE(locationTrainsByDefault("singapore-onenorth"));
  EXPECT_FALSE(locationTrainsByDefault("singapore-hollandvillage"));
  EXPECT_FALSE(locationTrainsByDefault("singapore-queenstown"));
  EXPECT_TRUE(locationTrainsByDefault("pittsburgh"));
}

// Samples around one database sample, on both sides of day 105.
std::vector<SplitSample> clusteredQueries(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-0.6, 0.6);
  std::vector<SplitSample> s = {at(0, 0.0, 0.0, kT0)};
  for (std::size_t k = 1; k <= n; ++k)
    s.push_back(
        at(k, pos(rng), pos(rng),
           kT0 + static_cast<std::int64_t>((k % 2 ? 50 : 150) * kDay) + static_cast<std::int64_t>(k)));
  return s;
}

TEST(SplitProtocol, TheTokenHashDrawIsIdenticalAcrossRunsAndIndependentOfQueryOrder) {
  const std::vector<SplitSample> s = clusteredQueries(200, 11);
  SplitSettings hash;
  hash.validation_draw = ValidationDraw::TokenHash;
  const SplitResult a = SplitProtocol::run(s, hash);
  const SplitResult b = SplitProtocol::run(s, hash);
  EXPECT_EQ(a.roles, b.roles);
  EXPECT_EQ(a.counts, b.counts);
  EXPECT_EQ(a.counts.validation, 25u);  // floor(100 * 0.25)
  // The database sample stays first (so the database is the same); the queries are shuffled.
  std::vector<SplitSample> shuffled = s;
  std::shuffle(shuffled.begin() + 1, shuffled.end(), std::mt19937_64(5));
  const SplitResult c = SplitProtocol::run(shuffled, hash);
  for (std::size_t i = 0; i < shuffled.size(); ++i) {
    const auto orig =
        std::find_if(s.begin(), s.end(), [&](const SplitSample& x) { return x.token == shuffled[i].token; });
    EXPECT_EQ(c.roles[i], a.roles[static_cast<std::size_t>(orig - s.begin())]) << shuffled[i].token;
  }
  // Another seed draws another validation set of the same size.
  SplitSettings other = hash;
  other.validation_seed = 2;
  const SplitResult d = SplitProtocol::run(s, other);
  EXPECT_EQ(d.counts, a.counts);
  EXPECT_NE(d.validation, a.validation);
}

TEST(SplitProtocol, SelectValidationDependsOnlyOnTheTokenSet) {
  std::vector<std::string> tokens;
  for (std::size_t i = 0; i < 1000; ++i) tokens.push_back(token(i));
  auto chosen = [](const std::vector<std::string>& t, const std::vector<std::size_t>& idx) {
    std::vector<std::string> out;
    for (std::size_t i : idx) out.push_back(t[i]);
    std::sort(out.begin(), out.end());
    return out;
  };
  const auto a = SplitProtocol::selectValidation(tokens, 0.25, 1);
  EXPECT_EQ(a.size(), 250u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  std::vector<std::string> rev(tokens.rbegin(), tokens.rend());
  EXPECT_EQ(chosen(tokens, a), chosen(rev, SplitProtocol::selectValidation(rev, 0.25, 1)));
  EXPECT_EQ(SplitProtocol::selectValidation(tokens, 0.0, 1).size(), 0u);
  EXPECT_EQ(SplitProtocol::selectValidation(tokens, 1.0, 1), range(0, 1000));
}

TEST(SplitProtocol, ValidationRuleMatchesTheDocumentedFormulaInPython) {
  // README "Preparing splits" states the rule; an independent Python implementation of it must
  // pick the same tokens.
  std::vector<std::string> tokens;
  std::string list;
  for (std::size_t i = 0; i < 301; ++i) {
    tokens.push_back(token(7 * i + 1));
    list += tokens.back() + "\n";
  }
  test::TempDir dir;
  test::writeText(dir / "tokens.txt", list);
  const auto r = test::runPython(R"PY(
import sys
M = (1 << 64) - 1
def fnv1a64(s):
    h = 0xcbf29ce484222325
    for c in s.encode():
        h = ((h ^ c) * 0x100000001b3) & M
    return h
def splitmix64(x):
    x = (x + 0x9e3779b97f4a7c15) & M
    x = ((x ^ (x >> 30)) * 0xbf58476d1ce4e5b9) & M
    x = ((x ^ (x >> 27)) * 0x94d049bb133111eb) & M
    return x ^ (x >> 31)
tokens = open(sys.argv[1]).read().split()
seed = int(sys.argv[2])
key = lambda t: (splitmix64(fnv1a64(t) ^ splitmix64(seed)), t)
n_val = int(len(tokens) * 0.25)
chosen = sorted(sorted(range(len(tokens)), key=lambda i: key(tokens[i]))[:n_val])
print(" ".join(str(i) for i in chosen))
)PY",
                                 {(dir / "tokens.txt").string(), "1"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string expect;
  for (std::size_t i : SplitProtocol::selectValidation(tokens, 0.25, 1))
    expect += (expect.empty() ? "" : " ") + std::to_string(i);
  EXPECT_EQ(r.output, expect + "\n");
}

// Drives over a loop on several days, as a location's logs are: positions jittered around a
// route, so that later drives are mostly queries.
std::vector<SplitSample> drives(std::size_t first_token, int logs, int frames, double span_days,
                                std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> jitter(0.0, 0.7);
  std::vector<SplitSample> s;
  for (int l = 0; l < logs; ++l)
    for (int f = 0; f < frames; ++f) {
      const double a = 0.02 * f;
      s.push_back(
          at(first_token + s.size(), 300.0 * std::cos(a) + jitter(rng), 200.0 * std::sin(a) + jitter(rng),
             kT0 + static_cast<std::int64_t>(span_days * kDay * l / std::max(1, logs - 1)) + 500000LL * f));
    }
  return s;
}

TEST(SplitProtocol, TheReferenceDrawEqualsGenIndexPyOnTwoLocations) {
  // gen_index.py's own steps in Python (numpy float32 arrays, the database walk, np.where on the
  // float32 day numbers, the set differences, random.seed(1), the boston-seaport validation draw
  // and then the singapore-queenstown training draw from the same generator) against
  // SplitProtocol with one PythonRandom passed to both locations.
  const std::vector<SplitSample> bs = drives(0, 9, 260, 160.0, 3);
  const std::vector<SplitSample> sq = drives(100000, 4, 300, 60.0, 4);
  test::TempDir dir;
  std::string text;
  for (const auto* loc : {&bs, &sq}) {
    for (const SplitSample& x : *loc)
      text += std::to_string(x.x) + " " + std::to_string(x.y) + " " + std::to_string(x.timestamp) + "\n";
    text += "end\n";
  }
  test::writeText(dir / "locations.txt", text);
  const auto r = test::runPython(R"PY(
import random, sys
import numpy as np
random.seed(1)
blocks = open(sys.argv[1]).read().split("end\n")[:2]
def parse(b):
    rows = [l.split() for l in b.strip().split("\n")]
    return (np.array([[float(r[0]), float(r[1])] for r in rows], dtype=np.float32),
            np.array([int(r[2]) for r in rows], dtype=np.float32).reshape(-1, 1))
def database(pos):
    whole = np.concatenate((np.arange(len(pos), dtype=np.int32).reshape(-1, 1), pos), axis=1).astype(np.float32)
    db = whole[0, :].reshape(1, -1)
    for i in range(1, whole.shape[0]):
        d = np.sqrt(((db[:, 1:3].astype(np.float64) - whole[i, 1:3].astype(np.float64)) ** 2).sum(1)).min()
        if d > 1:
            db = np.concatenate((db, whole[i, :].reshape(1, -1)), axis=0)
    return whole, db
(pos_bs, t_bs), (pos_sq, _) = parse(blocks[0]), parse(blocks[1])
whole_bs, db_bs = database(pos_bs)
timestamps = np.array(t_bs - min(t_bs)) / (3600 * 24 * 1e6)
fi_bs_testval, _ = np.where(timestamps >= 105)
fi_bs_db = db_bs[:, 0].astype(int)
fi_bs_testval_query = list(set(fi_bs_testval) - set(fi_bs_db))
fi_bs_val_query = random.sample(fi_bs_testval_query, int(len(fi_bs_testval_query) * 0.25))
whole_sq, db_sq = database(pos_sq)
fi_sq_query = list(set(whole_sq[:, 0].astype(int)) - set(db_sq[:, 0].astype(int)))
fi_sq_train_query = random.sample(fi_sq_query, int(len(fi_sq_query) * 0.10))
print(" ".join(str(i) for i in sorted(fi_bs_val_query)))
print(" ".join(str(i) for i in sorted(fi_sq_train_query)))
print(len(fi_bs_testval_query), len(fi_sq_query))
)PY",
                                 {(dir / "locations.txt").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  PythonRandom draws(1);
  SplitSettings bs_settings;
  const SplitResult a = SplitProtocol::run(bs, bs_settings, &draws);
  SplitSettings sq_settings;
  sq_settings.location_trains = false;
  sq_settings.sampled_train_fraction = 0.10;
  const SplitResult b = SplitProtocol::run(sq, sq_settings, &draws);
  // Dropped queries (no database sample within 9 m) are none here: every drive follows the route.
  ASSERT_EQ(a.counts.dropped + b.counts.dropped, 0u);
  const auto line = [](const std::vector<std::size_t>& v) {
    std::string out;
    for (std::size_t i : v) out += (out.empty() ? "" : " ") + std::to_string(i);
    return out;
  };
  const std::size_t a_later = a.counts.validation + a.counts.test, b_queries = b.counts.train + b.counts.test;
  EXPECT_EQ(r.output, line(a.validation) + "\n" + line(b.train) + "\n" + std::to_string(a_later) + " " +
                          std::to_string(b_queries) + "\n");
  std::printf(
      "[reference draw] boston-seaport-like: %zu validation of %zu later queries; queenstown-like: %zu "
      "training of %zu queries\n",
      a.counts.validation, a_later, b.counts.train, b_queries);
  EXPECT_GT(a.counts.validation, 21u) << "the set branch of random.sample must be exercised";
  // The token-hash rule draws other members.
  SplitSettings hash;
  hash.validation_draw = ValidationDraw::TokenHash;
  EXPECT_NE(SplitProtocol::run(bs, hash).validation, a.validation);
}

TEST(SplitProtocol, Float32TimeMatchesTheReferenceNumpyArithmetic) {
  // The reference holds timestamps in a numpy float32 array; near day 105 that moves samples
  // across the boundary by up to ~67 s. Compare the training flags with numpy's own.
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<std::int64_t> jitter(-400000000, 400000000);  // +- 400 s
  std::vector<SplitSample> s = {at(0, 0.0, 0.0, kT0 + 12345)};
  std::string list = std::to_string(s[0].timestamp) + "\n";
  for (std::size_t k = 1; k <= 400; ++k) {
    s.push_back(at(k, 0.3, 0.3, kT0 + 12345 + static_cast<std::int64_t>(105 * kDay) + jitter(rng)));
    list += std::to_string(s.back().timestamp) + "\n";
  }
  test::TempDir dir;
  test::writeText(dir / "t.txt", list);
  const auto r = test::runPython(R"PY(
import sys
import numpy as np
t = np.array([int(v) for v in open(sys.argv[1]).read().split()], dtype=np.float32).reshape(-1, 1)
day = np.array(t - min(t)) / (3600 * 24 * 1e6)
print(" ".join(str(i) for i in np.where(day < 105)[0] if i != 0))
)PY",
                                 {(dir / "t.txt").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const SplitResult f32 = SplitProtocol::run(s, SplitSettings{});
  std::string got;
  for (std::size_t i : f32.train) got += (got.empty() ? "" : " ") + std::to_string(i);
  EXPECT_EQ(r.output, got + "\n");
  // The exact-time rule puts some of them on the other side.
  EXPECT_NE(SplitProtocol::run(s, exact()).train, f32.train);
}

TEST(SplitProtocol, GridDatabaseEqualsBruteForce) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  std::vector<double> x(3000), y(3000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = u(rng);
    y[i] = u(rng);
  }
  std::vector<std::size_t> brute;
  for (std::size_t i = 0; i < x.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k : brute)
      best = std::min(best, std::sqrt((x[k] - x[i]) * (x[k] - x[i]) + (y[k] - y[i]) * (y[k] - y[i])));
    if (best > 1.0) brute.push_back(i);
  }
  EXPECT_EQ(SplitProtocol::selectDatabase(x, y, 1.0), brute);

  PointGrid2D grid(9.0);
  for (std::size_t i = 0; i < 300; ++i) grid.add(x[i], y[i], static_cast<std::uint32_t>(i));
  for (std::size_t q = 300; q < 1300; ++q) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < 300; ++k)
      best = std::min(best, std::sqrt((x[k] - x[q]) * (x[k] - x[q]) + (y[k] - y[q]) * (y[k] - y[q])));
    const double got = grid.nearestWithin(x[q], y[q], 9.0);
    if (best <= 9.0)
      EXPECT_EQ(got, best);
    else
      EXPECT_TRUE(std::isinf(got));
  }
}

TEST(SplitProtocol, BadInputIsAnError) {
  std::vector<SplitSample> s = {at(0, 0, 0), at(1, 1, 1)};
  s[1].token = s[0].token;
  test::expectError([&] { SplitProtocol::run(s, SplitSettings{}); },
                    {"token " + s[0].token, "appears twice"});
  s[1] = at(1, std::nan(""), 0);
  test::expectError([&] { SplitProtocol::run(s, SplitSettings{}); }, {"split sample 1", "not finite"});
  s[1] = at(1, 1, 1);
  SplitSettings bad;
  bad.database_spacing_m = 0;
  test::expectError([&] { SplitProtocol::run(s, bad); }, {"database spacing"});
  bad = SplitSettings{};
  bad.validation_fraction = 1.5;
  test::expectError([&] { SplitProtocol::run(s, bad); }, {"validation fraction"});
  const SplitResult empty = SplitProtocol::run({}, SplitSettings{});
  EXPECT_EQ(empty.counts, SplitCounts{});
}

TEST(SplitCounts, SummaryInThePublishedTableForm) {
  SplitCounts c;
  c.samples = 22103;
  c.database = 9686;
  c.train = 8407;
  c.validation = 1002;
  c.test = 3008;
  EXPECT_EQ(c.summary(true),
            "samples / database / train / val / test = 22103 / 9686 / 8407 / 1002 / 3008; dropped 0");
  SplitCounts son;
  son.samples = 8104;
  son.database = 4796;
  son.test = 3308;
  son.dropped = 2;
  son.dropped_test = 2;
  EXPECT_EQ(son.summary(false),
            "samples / database / train / val / test = 8104 / 4796 / - / - / 3308; dropped 2 (train 0, val "
            "0, test 2)");
}

}  // namespace
}  // namespace lcpr
