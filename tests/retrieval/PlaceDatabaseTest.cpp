// The place database file: round trips for every savable index family (bit-exact descriptors,
// identical search results), incremental adds, and hostile files: flipped bytes, every
// truncation, wrong version and magic, and forged contents with valid checksums.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "core/Error.hpp"
#include "data/BoundedJson.hpp"
#include "retrieval/PlaceDatabase.hpp"
#include "retrieval/SyntheticDescriptors.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/FileSizeLimit.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

std::vector<PlaceRecord> makeRecords(std::size_t n, std::size_t first) {
  std::vector<PlaceRecord> r(n);
  for (std::size_t i = 0; i < n; ++i) {
    r[i].token = "sample_" + std::to_string(first + i);
    r[i].xy = {1.5 * double(first + i), -0.25 * double(first + i)};
    r[i].timestamp_us = 1533151603547590LL + 500000LL * std::int64_t(first + i);
  }
  return r;
}

nlohmann::json modelSettings() {
  return {{"checkpoint", {{"path", "LCPR.pth.tar"}, {"sha256", "00ff"}}},
          {"variant", "LCPR"},
          {"image_size", {256, 704}},
          {"range_size", {32, 1056}}};
}

PlaceDatabase makeDatabase(const std::string& factory, std::size_t n, int dim = 64) {
  SyntheticDescriptorSettings s;
  s.num_centres = 100;
  s.dim = dim;
  const std::vector<float> x = SyntheticDescriptors(s).draw(n, 0);
  PlaceIndexSettings is;
  is.factory = factory;
  PlaceDatabase db(dim, is, modelSettings());
  db.add(x.data(), makeRecords(n, 0));
  return db;
}

void expectSameSearch(const PlaceDatabase& a, const PlaceDatabase& b, const std::vector<float>& q,
                      std::size_t nq) {
  for (std::size_t batch : {std::size_t{1}, nq}) {  // the single-query path and the batched one
    const TopK ra = a.search(q.data(), batch, 10);
    const TopK rb = b.search(q.data(), batch, 10);
    EXPECT_EQ(ra.ids, rb.ids);
    EXPECT_EQ(ra.distances, rb.distances);
  }
}

class DatabaseRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(DatabaseRoundTrip, SaveLoadIsExact) {
  const int dim = 64;
  const PlaceDatabase db = makeDatabase(GetParam(), 3000, dim);
  test::TempDir tmp;
  db.save(tmp / "places.lcprdb");
  const PlaceDatabase back = PlaceDatabase::load(tmp / "places.lcprdb");
  ASSERT_EQ(back.size(), db.size());
  ASSERT_EQ(back.dim(), dim);
  EXPECT_EQ(back.index().settings().factory, GetParam());
  EXPECT_EQ(0, std::memcmp(back.descriptors(), db.descriptors(), db.size() * dim * sizeof(float)));
  for (std::size_t i = 0; i < db.size(); i += 97) {
    EXPECT_EQ(back.record(i).token, db.record(i).token);
    EXPECT_EQ(back.record(i).xy.x, db.record(i).xy.x);
    EXPECT_EQ(back.record(i).xy.y, db.record(i).xy.y);
    EXPECT_EQ(back.record(i).timestamp_us, db.record(i).timestamp_us);
  }
  EXPECT_EQ(back.modelSettings(), modelSettings());
  SyntheticDescriptorSettings s;
  s.num_centres = 100;
  s.dim = dim;
  const std::vector<float> q = SyntheticDescriptors(s).draw(50, 9);
  expectSameSearch(db, back, q, 50);
  // Saving the loaded database gives the same bytes.
  EXPECT_EQ(back.serialize(), db.serialize());

  // Incremental add after loading continues the ids and keeps the results of a database that
  // was built in one go (exact) or at least finds the new entries (approximate).
  const std::vector<float> more = SyntheticDescriptors(s).draw(200, 5);
  PlaceDatabase grown = PlaceDatabase::load(tmp / "places.lcprdb");
  grown.add(more.data(), makeRecords(200, 3000));
  ASSERT_EQ(grown.size(), 3200u);
  const std::vector<PlaceMatch> hit = grown.query(more.data() + 17 * dim, 10);
  ASSERT_EQ(hit.size(), 10u);
  if (GetParam().find("PQ") == std::string::npos) {  // lossless codes: the entry itself, at distance 0
    EXPECT_EQ(hit[0].id, 3017);
    EXPECT_EQ(hit[0].record.token, "sample_3017");
    EXPECT_NEAR(hit[0].distance, 0.0f, 1e-5f);
  } else {  // PQ distances are approximate: among the nearest
    bool found = false;
    for (const PlaceMatch& m : hit) found = found || m.record.token == "sample_3017";
    EXPECT_TRUE(found);
  }
  grown.save(tmp / "grown.lcprdb");
  expectSameSearch(grown, PlaceDatabase::load(tmp / "grown.lcprdb"), q, 50);
}

INSTANTIATE_TEST_SUITE_P(Families, DatabaseRoundTrip,
                         ::testing::Values("Flat", "HNSW16", "HNSW32,Flat", "IVF32,Flat", "IVF32,PQ8",
                                           "IVF16,PQ16x4"),
                         [](const auto& param_info) {
                           std::string name = param_info.param;
                           for (char& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return name;
                         });

TEST(PlaceDatabase, IncrementalAddEqualsOneAdd) {
  SyntheticDescriptorSettings s;
  s.dim = 32;
  const std::vector<float> x = SyntheticDescriptors(s).draw(500, 0);
  PlaceDatabase once(32), twice(32);
  once.add(x.data(), makeRecords(500, 0));
  twice.add(x.data(), makeRecords(300, 0));
  twice.add(x.data() + 300 * 32, makeRecords(200, 300));
  EXPECT_EQ(once.serialize(), twice.serialize());
  const std::vector<PlaceMatch> m = twice.query(x.data() + 420 * 32, 3);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].id, 420);
  EXPECT_EQ(m[0].record.token, "sample_420");
  EXPECT_EQ(m[0].record.xy.x, 1.5 * 420);
  EXPECT_LE(m[0].distance, m[1].distance);
}

TEST(PlaceDatabase, BadRecordsAndUnsavableIndexes) {
  PlaceDatabase db(4);
  const std::vector<float> x{1, 0, 0, 0};
  std::vector<PlaceRecord> r = makeRecords(1, 0);
  r[0].token.clear();
  EXPECT_THROW(db.add(x.data(), r), Error);
  r = makeRecords(1, 0);
  r[0].xy.x = NAN;
  EXPECT_THROW(db.add(x.data(), r), Error);
  EXPECT_EQ(db.size(), 0u);
  EXPECT_THROW(PlaceDatabase(4, {}, nlohmann::json::array()), Error);
  PlaceIndexSettings pq;
  pq.factory = "PQ2";  // searchable, not savable
  PlaceDatabase p(4, pq);
  test::TempDir tmp;
  try {
    p.save(tmp / "p.lcprdb");
    FAIL() << "saved an unsavable index";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be saved"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("p.lcprdb"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PlaceDatabase::load(tmp / "missing.lcprdb"), Error);
}

// ---- hostile files -------------------------------------------------------------------------

std::string loadError(const std::vector<std::uint8_t>& bytes) {
  try {
    PlaceDatabase::parse(bytes.data(), bytes.size(), "evil.lcprdb");
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("evil.lcprdb", 0), 0u) << what;  // names the file
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  }
  ADD_FAILURE() << "loaded a bad file";
  return {};
}

std::vector<std::uint8_t> smallImage(const std::string& factory) {
  return makeDatabase(factory, 40, 8).serialize();
}

TEST(PlaceDatabaseFile, AFullDiskLeavesThePreviousFileIntact) {
  test::TempDir tmp;
  const std::filesystem::path path = tmp / "places.lcprdb";
  makeDatabase("Flat", 40, 8).save(path);
  const std::vector<char> before = test::readBytes(path);
  const PlaceDatabase bigger = makeDatabase("HNSW8", 3000, 64);  // about 1 MB
  {
    const test::FileSizeLimit full(128 * 1024);
    test::expectError([&] { bigger.save(path); },
                      {path.string(), "write failed", "the previous file, if any, is intact"});
  }
  EXPECT_EQ(test::readBytes(path), before);
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path())) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1u) << "a temporary file was left behind";
  EXPECT_EQ(PlaceDatabase::load(path).size(), 40u);
  bigger.save(path);
  EXPECT_EQ(PlaceDatabase::load(path).size(), 3000u);
}

TEST(PlaceDatabaseFile, ModelSettingsAsDeepAsTheFileAllowsAndNoDeeper) {
  // The file keeps the model settings inside {"model": ...} and reads it back with a depth bound;
  // settings that could be stored but not loaded again (or whose copy overflows the stack) are
  // refused when they are set.
  nlohmann::json deepest = 1;
  for (int i = 0; i < kMaxJsonDepth - 1; ++i) deepest = nlohmann::json{{"k", deepest}};
  PlaceDatabase db = makeDatabase("Flat", 10, 8);
  db.setModelSettings(deepest);
  const std::vector<std::uint8_t> bytes = db.serialize();
  EXPECT_EQ(PlaceDatabase::parse(bytes.data(), bytes.size(), "deep.lcprdb").modelSettings(), deepest);
  test::expectError(
      [&] {
        db.setModelSettings(nlohmann::json{{"k", deepest}});
      },
      {"model settings nested deeper than 31"});
}

TEST(PlaceDatabaseFile, EveryFlippedByteIsAnError) {
  for (const char* factory : {"Flat", "HNSW8", "IVF4,PQ2x4"}) {
    const std::vector<std::uint8_t> good = smallImage(factory);
    for (std::size_t i = 0; i < good.size(); ++i) {
      std::vector<std::uint8_t> bad = good;
      bad[i] ^= static_cast<std::uint8_t>(1u << (i % 8));
      const std::string e = loadError(bad);
      EXPECT_TRUE(e.find("checksum") != std::string::npos || e.find("magic") != std::string::npos ||
                  e.find("version") != std::string::npos)
          << factory << " byte " << i << ": " << e;
    }
  }
}

TEST(PlaceDatabaseFile, EveryTruncationIsAnError) {
  const std::vector<std::uint8_t> good = smallImage("HNSW8");
  for (std::size_t len = 0; len < good.size(); ++len) {
    const std::vector<std::uint8_t> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(len));
    const std::string e = loadError(cut);
    if (len >= 64) {
      EXPECT_NE(e.find("truncated"), std::string::npos) << len << ": " << e;
    }
  }
  std::vector<std::uint8_t> longer = good;
  longer.push_back(0);
  EXPECT_NE(loadError(longer).find("beyond the declared end"), std::string::npos);
}

TEST(PlaceDatabaseFile, WrongMagicAndVersion) {
  std::vector<std::uint8_t> bytes = smallImage("Flat");
  std::vector<std::uint8_t> v2 = bytes;
  v2[8] = 2;  // a future version: said so, even though its header checksum no longer matches
  EXPECT_NE(loadError(v2).find("format version 2 is not supported"), std::string::npos);
  std::vector<std::uint8_t> npy = bytes;
  std::memcpy(npy.data(), "\x93NUMPY\x01\x00", 8);
  EXPECT_NE(loadError(npy).find("not an lcpr place database"), std::string::npos);
  EXPECT_NE(loadError({}).find("not an lcpr place database"), std::string::npos);
}

/// Patches a header field or payload byte and reseals the checksums: only the validation of the
/// contents stands between the forged file and the FAISS objects.
template <typename T>
std::vector<std::uint8_t> forge(std::vector<std::uint8_t> bytes, std::size_t offset, T value) {
  std::memcpy(bytes.data() + offset, &value, sizeof value);
  PlaceDatabase::resealChecksums(bytes);
  return bytes;
}

std::size_t stateOffset(const std::vector<std::uint8_t>& bytes) {
  std::uint64_t state;
  std::memcpy(&state, bytes.data() + 48, 8);
  return bytes.size() - state;
}

TEST(PlaceDatabaseFile, ForgedSizesAreCaughtBeforeAllocating) {
  const std::vector<std::uint8_t> good = smallImage("Flat");
  EXPECT_NE(loadError(forge<std::uint64_t>(good, 16, 1ull << 30)).find("truncated"), std::string::npos);  // n
  EXPECT_NE(loadError(forge<std::uint64_t>(good, 16, ~0ull)).find("more than lcpr supports"),
            std::string::npos);
  EXPECT_NE(loadError(forge<std::uint32_t>(good, 24, 0)).find("dimension"), std::string::npos);
  EXPECT_NE(loadError(forge<std::uint64_t>(good, 32, ~0ull - 100)).find("overflow"), std::string::npos);
  EXPECT_NE(loadError(forge<std::uint64_t>(good, 40, 1ull << 40)).find("truncated"), std::string::npos);
  // A NaN descriptor.
  EXPECT_NE(loadError(forge<float>(good, 64, NAN)).find("non-finite"), std::string::npos);
  // A token length pointing past its section.
  const std::size_t tokens = 64 + 40 * 8 * 4 + 40 * 24;
  EXPECT_FALSE(loadError(forge<std::uint32_t>(good, tokens, 1000000)).empty());
}

TEST(PlaceDatabaseFile, ForgedIndexStatesAreCaught) {
  // HNSW: the neighbour table starts after tag, M, entry, max level, 40 levels and the count.
  const std::vector<std::uint8_t> hnsw = smallImage("HNSW8");
  const std::size_t table = stateOffset(hnsw) + 4 * 4 + 40 * 4 + 8;
  EXPECT_NE(loadError(forge<std::int32_t>(hnsw, table, 40)).find("does not exist"), std::string::npos);
  EXPECT_NE(loadError(forge<std::int32_t>(hnsw, table, -7)).find("does not exist"), std::string::npos);
  EXPECT_NE(loadError(forge<std::int32_t>(hnsw, stateOffset(hnsw) + 8, 39)).find("entry point"),
            std::string::npos);
  EXPECT_NE(loadError(forge<std::int32_t>(hnsw, stateOffset(hnsw) + 16, 99)).find("level"),
            std::string::npos);
  EXPECT_FALSE(loadError(forge<std::uint64_t>(hnsw, table - 8, 1ull << 50)).empty());
  // IVF: after tag, nlist, code size, 4 x 8 centroids, code kind, PQ M, bits and codebooks,
  // the first list's size and ids.
  const std::vector<std::uint8_t> ivf = smallImage("IVF4,PQ2x4");
  const std::size_t lists = stateOffset(ivf) + 4 + 16 + 4 * 8 * 4 + 4 + 16 + 16 * 8 * 4;
  std::uint64_t first_size;
  std::memcpy(&first_size, ivf.data() + lists, 8);
  ASSERT_GT(first_size, 1u);
  EXPECT_NE(loadError(forge<std::int64_t>(ivf, lists + 8, 40)).find("out of range"), std::string::npos);
  std::int64_t id0;
  std::memcpy(&id0, ivf.data() + lists + 8, 8);
  EXPECT_NE(loadError(forge<std::int64_t>(ivf, lists + 16, id0)).find("twice"), std::string::npos);
  EXPECT_FALSE(loadError(forge<std::uint64_t>(ivf, lists, 1ull << 40)).empty());
  EXPECT_NE(loadError(forge<float>(ivf, stateOffset(ivf) + 20, NAN)).find("non-finite"), std::string::npos);
}

TEST(PlaceDatabaseFile, ForgedSettingsAreCaught) {
  // Rebuild a file whose JSON says something else, with consistent sizes and checksums.
  const auto withJson = [](const std::string& json) {
    std::vector<std::uint8_t> b = smallImage("Flat");
    std::uint64_t tokens_bytes, json_bytes;
    std::memcpy(&tokens_bytes, b.data() + 32, 8);
    std::memcpy(&json_bytes, b.data() + 40, 8);
    const std::size_t at = 64 + 40 * 8 * 4 + 40 * 24 + tokens_bytes;
    b.erase(b.begin() + static_cast<std::ptrdiff_t>(at),
            b.begin() + static_cast<std::ptrdiff_t>(at + json_bytes));
    b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), json.begin(), json.end());
    return forge<std::uint64_t>(b, 40, json.size());
  };
  const std::string index =
      R"("hnsw_ef_construction":40,"hnsw_ef_search":64,"ivf_nprobe":8,"exact_blas_min_batch":20)";
  EXPECT_NE(loadError(withJson("{nope")).find("JSON"), std::string::npos);
  EXPECT_NE(loadError(withJson(std::string(100, '[') + std::string(100, ']'))).find("nested"),
            std::string::npos);
  EXPECT_NE(
      loadError(
          withJson(R"({"format":"lcpr place database","model":{},"index":{"factory":"IVF999999999,Flat",)" +
                   index + "}}"))
          .find("nlist"),
      std::string::npos);
  EXPECT_NE(loadError(withJson(R"({"format":"lcpr place database","model":{},"index":{"factory":"HNSW32",)" +
                               index + "}}"))
                .find("index kind"),
            std::string::npos);
  EXPECT_NE(loadError(withJson(R"({"format":"lcpr place database","model":{},"index":{"factory":"LSH",)" +
                               index + "}}"))
                .find("cannot be saved"),
            std::string::npos);
  EXPECT_NE(loadError(withJson(R"({"format":"lcpr place database","model":{},"index":{"factory":"Flat"}})"))
                .find("missing"),
            std::string::npos);
  // Fields of the wrong JSON type are errors of the file, not JSON library exceptions.
  EXPECT_NE(loadError(withJson(R"({"format":1,"model":{},"index":{"factory":"Flat",)" + index + "}}"))
                .find("lacks format"),
            std::string::npos);
  EXPECT_NE(loadError(withJson(R"({"format":"lcpr place database","model":{},"index":{"factory":7,)" + index +
                               "}}"))
                .find("factory"),
            std::string::npos);
  EXPECT_NE(loadError(withJson(R"({"format":"lcpr place database","model":{},"index":[1,2]})"))
                .find("settings: field 'index' must be an object"),
            std::string::npos);
  // The untouched JSON loads (the helper itself is sound).
  std::vector<std::uint8_t> b = smallImage("Flat");
  EXPECT_NO_THROW(PlaceDatabase::parse(b.data(), b.size(), "good"));
}

}  // namespace
}  // namespace lcpr
