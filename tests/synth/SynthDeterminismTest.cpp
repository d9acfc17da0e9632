// Same seed, same bytes (whatever the number of threads); another seed, another city; the
// locations of one dataset are separate cities.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "data/FileBytes.hpp"
#include "support/TestEnv.hpp"
#include "synth/CityBuilder.hpp"
#include "synth/DrivePlanner.hpp"
#include "synth/SynthTestSupport.hpp"

namespace lcpr::synth {
namespace {

namespace fs = std::filesystem;

SynthSettings tiny(const fs::path& out, std::uint64_t seed, int threads) {
  SynthSettings s = test::smallSettings(out);
  s.seed = seed;
  s.logs = 2;
  s.frames = 2;
  s.width = 48;
  s.height = 27;
  s.threads = threads;
  return s;
}

// Relative path -> FNV-1a hash of the contents, for every file under root.
std::map<std::string, std::uint64_t> fileHashes(const fs::path& root) {
  std::map<std::string, std::uint64_t> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const auto bytes = readFileBytes(e.path());
    std::uint64_t h = 0xCBF29CE484222325ull;
    for (std::uint8_t b : bytes) h = (h ^ b) * 0x100000001B3ull;
    out[fs::relative(e.path(), root).string()] = h;
  }
  return out;
}

// Footprint centres of the buildings' main boxes, rounded to decimetres.
std::set<std::pair<long, long>> buildingCentres(const CityLayout& city) {
  std::set<std::pair<long, long>> c;
  for (const Primitive& p : city.primitives)
    if (p.material == Material::Facade) c.insert({std::lround(p.cx * 10), std::lround(p.cy * 10)});
  return c;
}

double overlap(const std::set<std::pair<long, long>>& a, const std::set<std::pair<long, long>>& b) {
  std::size_t common = 0;
  for (const auto& x : a) common += b.count(x);
  return static_cast<double>(common) / std::max<std::size_t>(1, std::min(a.size(), b.size()));
}

TEST(SynthDeterminism, SameSeedGivesTheSameBytesWithOneOrTwoThreads) {
  lcpr::test::TempDir dir;
  SynthGenerator::run(tiny(dir / "one", 7, 1));
  SynthGenerator::run(tiny(dir / "two", 7, 2));
  const auto a = fileHashes(dir / "one"), b = fileHashes(dir / "two");
  EXPECT_GT(a.size(), 2u * 2u * 2u * 2u * 7u) << "tables, map masks and 7 files per sample";
  EXPECT_EQ(a, b);
}

// One digest of every file's name and contents (FNV-1a over the sorted list).
std::uint64_t worldDigest(const std::map<std::string, std::uint64_t>& hashes) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  auto mix = [&h](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) h = (h ^ ((v >> (8 * i)) & 0xFF)) * 0x100000001B3ull;
  };
  for (const auto& [name, file_hash] : hashes) {
    for (char c : name) mix(static_cast<unsigned char>(c));
    mix(file_hash);
  }
  return h;
}

// The same seed gives the same world whatever compiler and optimisation built lcpr: the Release
// build (GCC -O3) and the sanitizer build (clang -O1) run this test against one recorded digest.
// (Found by that run: random draws in one expression, such as two arguments of one call, are
// unsequenced in C++, and GCC and clang draw them in opposite orders.) The digest holds for
// Debian 12's toolchain (glibc's libm, libjpeg-turbo 2.1); change it only with a change to the world.
TEST(SynthDeterminism, SameBytesWhateverCompilerBuiltIt) {
  lcpr::test::TempDir dir;
  SynthGenerator::run(tiny(dir / "w", 7, 1));
  const std::uint64_t digest = worldDigest(fileHashes(dir / "w"));
  EXPECT_EQ(digest, 0x297b9599e8b0a10ull) << "world digest 0x" << std::hex << digest;
}

TEST(SynthDeterminism, AnotherSeedIsAnotherCity) {
  lcpr::test::TempDir dir;
  SynthGenerator::run(tiny(dir / "s1", 1, 2));
  SynthGenerator::run(tiny(dir / "s2", 2, 2));
  const auto a = fileHashes(dir / "s1"), b = fileHashes(dir / "s2");
  int same = 0;
  for (const auto& [path, hash] : a) same += b.count(path) && b.at(path) == hash;
  // Only the empty annotation tables and the sensor table can agree.
  EXPECT_LE(same, 6);
  const SynthPlan p1 = DrivePlanner::plan(tiny(dir / "s1", 1, 2)),
                  p2 = DrivePlanner::plan(tiny(dir / "s2", 2, 2));
  for (std::size_t li = 0; li < p1.locations.size(); ++li) {
    const CityLayout c1 = CityBuilder::build(p1.locations[li].style, p1.locations[li].seed);
    const CityLayout c2 = CityBuilder::build(p2.locations[li].style, p2.locations[li].seed);
    EXPECT_GT(c1.buildings, 50);
    EXPECT_LT(overlap(buildingCentres(c1), buildingCentres(c2)), 0.05) << "the buildings stand elsewhere";
    ASSERT_FALSE(c1.network.nodes.empty());
    EXPECT_NE(c1.network.nodes[0].position.x, c2.network.nodes[0].position.x);
  }
}

TEST(SynthDeterminism, LocationsAreSeparateCitiesWithTheirOwnStyle) {
  lcpr::test::TempDir dir;
  const SynthPlan plan = DrivePlanner::plan(tiny(dir / "x", 1, 2));
  ASSERT_EQ(plan.locations.size(), 2u);
  EXPECT_EQ(plan.locations[0].name, "synth-city-a");
  EXPECT_EQ(plan.locations[1].name, "synth-city-b");
  EXPECT_NE(plan.locations[0].style.name, plan.locations[1].style.name);
  const CityLayout a = CityBuilder::build(plan.locations[0].style, plan.locations[0].seed);
  const CityLayout b = CityBuilder::build(plan.locations[1].style, plan.locations[1].seed);
  EXPECT_LT(overlap(buildingCentres(a), buildingCentres(b)), 0.05);
  // The same seed and names always give the same city.
  const CityLayout again = CityBuilder::build(plan.locations[0].style, plan.locations[0].seed);
  EXPECT_EQ(buildingCentres(a), buildingCentres(again));
}

TEST(SynthDeterminism, ParkedCarsChangeFromDayToDay) {
  lcpr::test::TempDir dir;
  const SynthPlan plan = DrivePlanner::plan(tiny(dir / "x", 1, 2));
  const CityLayout city = CityBuilder::build(plan.locations[0].style, plan.locations[0].seed);
  ASSERT_GT(city.parking.size(), 50u);
  const auto d0 = CityBuilder::parkedCars(city, 0), d1 = CityBuilder::parkedCars(city, 1);
  EXPECT_GT(d0.size(), city.parking.size() / 4);
  std::set<std::pair<long, long>> c0, c1;
  for (const Primitive& p : d0) c0.insert({std::lround(p.cx * 10), std::lround(p.cy * 10)});
  for (const Primitive& p : d1) c1.insert({std::lround(p.cx * 10), std::lround(p.cy * 10)});
  EXPECT_LT(overlap(c0, c1), 0.2);
  EXPECT_EQ(CityBuilder::parkedCars(city, 0).size(), d0.size()) << "but the same day is the same";
}

}  // namespace
}  // namespace lcpr::synth
