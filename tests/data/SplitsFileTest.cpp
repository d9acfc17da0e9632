#include <gtest/gtest.h>

#include <cstring>

#include "data/NuScenesDataset.hpp"
#include "data/SplitsFile.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/NuScenesFixture.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;
using test::FixturePose;
using test::FixtureScene;
using test::NuScenesFixture;

constexpr std::int64_t kT0 = 1533000000000000;
constexpr std::int64_t kDayUs = 86400000000LL;

// boston-seaport: scene-1 drives x = 0, 0.5, ..., 4.5 on day 0 (database 0, 1.5, 3, 4.5; 6 training
// queries); scene-2 drives it again 0.3 m aside on day 200 (10 later queries -> 2 val, 8 test).
// singapore-onenorth: the real keyframe alone.
std::vector<FixtureScene> scenes() {
  std::vector<FixturePose> a, b;
  for (int i = 0; i < 10; ++i) {
    a.push_back({0.5 * i, 0.0, 0.0, kT0 + 500000LL * i});
    b.push_back({0.5 * i, 0.3, 0.0, kT0 + 200 * kDayUs + 500000LL * i});
  }
  return {{"scene-1", "boston-seaport", a}, {"scene-2", "boston-seaport", b}};
}

class SplitsFileTest : public ::testing::Test {
 protected:
  SplitsFileTest() : fixture(dir / "nuscenes") {
    fixture.write("v1.0-trainval", fixture.tables(scenes(), true));
    NuScenesOptions o;
    o.dataroot = fixture.dataroot();
    dataset = NuScenesDataset::load(o);
  }
  test::TempDir dir;
  NuScenesFixture fixture;
  NuScenesDataset dataset;
};

TEST_F(SplitsFileTest, MakeCountsTheFixtureByHand) {
  const SplitsFile s = SplitsFile::make(dataset, "boston-seaport", SplitSettings{});
  EXPECT_EQ(s.counts.samples, 20u);
  EXPECT_EQ(s.counts.database, 4u);
  EXPECT_EQ(s.counts.train, 6u);
  EXPECT_EQ(s.counts.validation, 2u);
  EXPECT_EQ(s.counts.test, 8u);
  EXPECT_EQ(s.counts.dropped, 0u);
  EXPECT_EQ(s.versions, std::vector<std::string>{"v1.0-trainval"});
  ASSERT_EQ(s.samples.size(), 20u);
  EXPECT_EQ(s.samples[0].token, NuScenesFixture::sampleToken("scene-1", 0));
  EXPECT_EQ(s.samples[3].role, SplitRole::Database);
  EXPECT_EQ(s.samples[4].role, SplitRole::Train);
  EXPECT_EQ(s.indicesOf(SplitRole::Database), (std::vector<std::size_t>{0, 3, 6, 9}));
  const SplitsFile son = SplitsFile::make(dataset, "singapore-onenorth", SplitSettings{});
  EXPECT_EQ(son.counts.samples, 1u);
  EXPECT_EQ(son.samples[0].token, test::RealKeyframe::kSampleToken);
  test::expectError([&] { SplitsFile::make(dataset, "singapore-queenstown", SplitSettings{}); },
                    {"no samples at location 'singapore-queenstown'", "singapore-onenorth, boston-seaport"});
}

TEST_F(SplitsFileTest, WriteReadRoundTrip) {
  SplitSettings settings;
  settings.positive_radius_m = 0.45;  // the 6 training queries are 0.5 m from the database: dropped
  settings.validation_seed = 0xfedcba9876543210ULL;  // above 2^63
  SplitsFile s = SplitsFile::make(dataset, "boston-seaport", settings);
  EXPECT_EQ(s.counts.dropped_train, 6u);
  EXPECT_GT(s.counts.dropped, 6u);
  s.samples[1].x = 0.1 + 0.2;  // not exactly representable in short decimal
  s.write(dir / "splits.json");
  const SplitsFile r = SplitsFile::read(dir / "splits.json");
  EXPECT_EQ(r.location, "boston-seaport");
  EXPECT_EQ(r.dataroot, fixture.dataroot().string());
  EXPECT_EQ(r.versions, s.versions);
  EXPECT_EQ(r.counts, s.counts);
  EXPECT_EQ(r.settings.positive_radius_m, 0.45);
  EXPECT_EQ(r.settings.validation_seed, 0xfedcba9876543210ULL);
  EXPECT_TRUE(r.settings.location_trains);
  EXPECT_TRUE(r.settings.reference_float32);
  ASSERT_EQ(r.samples.size(), s.samples.size());
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    EXPECT_EQ(r.samples[i].token, s.samples[i].token);
    EXPECT_EQ(r.samples[i].x, s.samples[i].x);
    EXPECT_EQ(r.samples[i].y, s.samples[i].y);
    EXPECT_EQ(r.samples[i].timestamp, s.samples[i].timestamp);
    EXPECT_EQ(r.samples[i].role, s.samples[i].role);
    if (s.samples[i].role == SplitRole::Dropped) {
      EXPECT_EQ(r.samples[i].dropped_from, s.samples[i].dropped_from);
    }
  }
}

class SplitsFileErrors : public SplitsFileTest {
 protected:
  SplitsFileErrors() {
    SplitsFile::make(dataset, "boston-seaport", SplitSettings{}).write(path());
    text = test::readText(path());
  }
  fs::path path() const { return dir / "splits.json"; }
  void expectReadError(const std::string& edited, const std::vector<std::string>& pieces) {
    test::writeText(path(), edited);
    std::vector<std::string> all = {path().string()};
    all.insert(all.end(), pieces.begin(), pieces.end());
    test::expectError([&] { SplitsFile::read(path()); }, all);
  }
  std::string replaced(const std::string& from, const std::string& to) const {
    std::string t = text;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  }
  std::string text;
};

TEST_F(SplitsFileErrors, MissingFile) {
  fs::remove(path());
  test::expectError([&] { SplitsFile::read(path()); }, {path().string(), "cannot open"});
}

TEST_F(SplitsFileErrors, MalformedJsonWithByteOffset) {
  const std::size_t at = text.find("\"role\"");
  std::string t = text;
  t[at] = '?';
  expectReadError(t, {"malformed JSON at byte offset " + std::to_string(at)});
  expectReadError(text.substr(0, text.size() / 2), {"malformed JSON at byte offset"});
}

TEST_F(SplitsFileErrors, NotASplitsFile) {
  expectReadError("[1, 2, 3]", {"not an lcpr splits file"});
  expectReadError(replaced("\"lcpr-splits\"", "\"something-else\""), {"not an lcpr splits file"});
  expectReadError(replaced("\"format_version\": 2", "\"format_version\": 9"),
                  {"format_version 9 is not supported"});
  // Files of format version 1 have no checksum: refused, with what to do.
  expectReadError(replaced("\"format_version\": 2", "\"format_version\": 1"),
                  {"format_version 1 has no checksum", "lcpr prepare"});
}

TEST_F(SplitsFileErrors, AnEditedFileFailsItsChecksum) {
  // Each edit leaves a well-formed file with consistent counts: only the checksum can tell.
  const std::string first_token = NuScenesFixture::sampleToken("scene-1", 0);
  const std::vector<std::pair<std::string, std::string>> edits = {
      {"\"x\":0.0,", "\"x\":1000.0,"},  // a database sample moved by 1 km
      {"\"y\":0.0,", "\"y\":0.25,"},    // ... or by 25 cm
      {"\"timestamp\":" + std::to_string(kT0) + ",", "\"timestamp\":" + std::to_string(kT0 + 1) + ","},
      {"\"validation_seed\":1", "\"validation_seed\":2"},  // a protocol setting
      {"\"location\": \"boston-seaport\"", "\"location\": \"boston-seaport \""}};
  for (const auto& [from, to] : edits) {
    SCOPED_TRACE(to);
    expectReadError(replaced(from, to), {"checksum", "does not match the content", "lcpr prepare"});
  }
  // Two roles swapped (counts unchanged).
  std::string swapped = text;
  const std::size_t db = swapped.find("\"role\":\"database\"");
  const std::size_t train = swapped.find("\"role\":\"train\"");
  ASSERT_NE(db, std::string::npos);
  ASSERT_NE(train, std::string::npos);
  swapped.replace(train, std::strlen("\"role\":\"train\""), "\"role\":\"database\"");
  swapped.replace(db, std::strlen("\"role\":\"database\""), "\"role\":\"train\"");
  expectReadError(swapped, {"checksum", "does not match"});
  expectReadError(replaced("\"checksum\"", "\"check_sum\""), {"field 'checksum' is missing"});
  // Whitespace is not content: a re-indented file still reads.
  std::string spaced = text;
  for (std::size_t at = spaced.find("\",\""); at != std::string::npos; at = spaced.find("\",\"", at + 3))
    spaced.replace(at, 3, "\", \"");
  test::writeText(path(), spaced);
  EXPECT_EQ(SplitsFile::read(path()).samples.size(), 20u);
}

TEST_F(SplitsFileErrors, ImpossibleValuesAreRefusedBeforeTheChecksum) {
  expectReadError(replaced("\"x\":0.0,", "\"x\":1e300,"), {"samples[0]", "more than 10 000 km"});
  expectReadError(replaced("\"timestamp\":" + std::to_string(kT0) + ",", "\"timestamp\":-5,"),
                  {"samples[0]", "field 'timestamp' is negative"});
}

TEST_F(SplitsFileErrors, AFileFromAnotherDatarootIsRefusedAgainstThisOne) {
  const SplitsFile good = SplitsFile::read(path());
  EXPECT_NO_THROW(good.checkAgainst(dataset, "splits.json"));
  // The same tokens, one keyframe 1 km elsewhere in this dataroot.
  SplitsFile moved = good;
  moved.samples[3].x += 1000.0;
  test::expectError([&] { moved.checkAgainst(dataset, "splits.json"); },
                    {"splits.json", "samples[3]", "in the file but at", "another dataroot"});
  // A keyframe of the dataroot missing from the file, and an entry that is none of its keyframes.
  SplitsFile fewer = good;
  fewer.samples.pop_back();
  test::expectError([&] { fewer.checkAgainst(dataset, "splits.json"); },
                    {"splits.json", "is not in the file"});
  SplitsFile foreign = good;
  foreign.samples.push_back(good.samples.back());
  foreign.samples.back().token = "0123456789abcdef0123456789abcdef";
  test::expectError([&] { foreign.checkAgainst(dataset, "splits.json"); },
                    {"splits.json", "samples[20]", "is not a keyframe of boston-seaport"});
}

TEST_F(SplitsFileErrors, MissingOrMistypedFields) {
  expectReadError(replaced("\"location\"", "\"place\""), {"field 'location' is missing"});
  expectReadError(replaced("\"train_days\":105.0", "\"train_days\":\"105\""),
                  {"settings", "field 'train_days' must be a number"});
  const std::string first_token = NuScenesFixture::sampleToken("scene-1", 0);
  expectReadError(replaced("{\"token\":\"" + first_token + "\",", "{\"tok\":\"" + first_token + "\","),
                  {"samples[0]", "field 'token' is missing"});
  expectReadError(replaced("\"timestamp\":" + std::to_string(kT0) + ",", "\"timestamp\":1.5,"),
                  {"samples[0]", "field 'timestamp' must be an integer"});
  expectReadError(replaced("\"role\":\"database\"", "\"role\":\"map\""),
                  {"samples[0]", "'map', not database, train"});
  expectReadError(replaced("\"validation_seed\":1", "\"validation_seed\":-1"),
                  {"settings", "'validation_seed' must be a non-negative integer"});
}

TEST_F(SplitsFileErrors, HostileJson) {
  // A literal beyond double is an error of the file (nlohmann reports it as out_of_range, not as
  // a parse_error).
  expectReadError(replaced("\"x\":0.0,", "\"x\":1e400,"), {"number overflow parsing '1e400'"});
  expectReadError(
      replaced("\"timestamp\":" + std::to_string(kT0) + ",", "\"timestamp\":100000000000000000000000,"),
      {"samples[0]", "field 'timestamp' must be an integer"});
  expectReadError(
      replaced("\"timestamp\":" + std::to_string(kT0) + ",", "\"timestamp\":9223372036854775808,"),
      {"samples[0]", "field 'timestamp' is out of range"});
  expectReadError(replaced("\"versions\": [\"v1.0-trainval\"]",
                           "\"versions\":" + std::string(100000, '[') + std::string(100000, ']')),
                  {"field 'versions' must be an array of strings"});
  expectReadError("", {"malformed JSON at byte offset 0"});
  expectReadError(std::string("\x93NUMPY\x01\x00\xff\xfe", 10), {"malformed JSON at byte offset 0"});
}

TEST_F(SplitsFileErrors, CountsThatDisagreeAndDuplicates) {
  expectReadError(replaced("\"role\":\"database\"", "\"role\":\"test\""), {"counts", "disagree"});
  const std::string t0 = NuScenesFixture::sampleToken("scene-1", 0),
                    t1 = NuScenesFixture::sampleToken("scene-1", 1);
  expectReadError(replaced("\"token\":\"" + t1 + "\"", "\"token\":\"" + t0 + "\""),
                  {"samples[1]", "appears twice"});
}

}  // namespace
}  // namespace lcpr
