// The layout cache file (--layout measured): where it lives, what it reads and refuses. The kind
// here stands for the inference layouts (its candidates are three of their names).
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "data/LayoutCache.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

/// Sets (or with nullopt unsets) an environment variable for the object's lifetime.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::optional<std::string>& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value)
      setenv(name, value->c_str(), 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

bool isTestCandidate(const std::string& name) {
  return name == "none" || name == "BN folded" || name == "BN folded + channels-last";
}
const LayoutCacheKind kKind{"inference-layouts.json", "inference layout", isTestCandidate};

nlohmann::json goodCache() {
  return {{"format", "lcpr-layout-cache"},
          {"version", 1},
          {"entries",
           {{"cpu | lcpr fp32 | image 32x96 range 8x144 | batch 1 | threads 2",
             {{"layout", "BN folded"}, {"ms", {{"none", 12.5}, {"BN folded", 11.0}}}}}}}};
}

TEST(LayoutCache, LivesInLcprCacheDirElseXdgCacheHomeElseHome) {
  {
    ScopedEnv a("LCPR_CACHE_DIR", "/tmp/a"), b("XDG_CACHE_HOME", "/tmp/b"), c("HOME", "/tmp/c");
    EXPECT_EQ(LayoutCache::defaultPath(kKind), "/tmp/a/inference-layouts.json");
  }
  {
    ScopedEnv a("LCPR_CACHE_DIR", ""), b("XDG_CACHE_HOME", "/tmp/b"), c("HOME", "/tmp/c");
    EXPECT_EQ(LayoutCache::defaultPath(kKind), "/tmp/b/lcpr/inference-layouts.json");
  }
  {
    ScopedEnv a("LCPR_CACHE_DIR", std::nullopt), b("XDG_CACHE_HOME", std::nullopt), c("HOME", "/tmp/c");
    EXPECT_EQ(LayoutCache::defaultPath(kKind), "/tmp/c/.cache/lcpr/inference-layouts.json");
  }
  {
    ScopedEnv a("LCPR_CACHE_DIR", std::nullopt), b("XDG_CACHE_HOME", std::nullopt), c("HOME", std::nullopt);
    EXPECT_TRUE(LayoutCache::defaultPath(kKind).empty());
  }
}

TEST(LayoutCache, WritesAndReadsBackAndAMissingFileIsEmpty) {
  test::TempDir dir;
  const auto path = dir / "sub" / "inference-layouts.json";
  EXPECT_TRUE(LayoutCache::read(path, kKind).entries.empty());
  const LayoutCache c = LayoutCache::fromJsonText(goodCache().dump(), "good", kKind);
  ASSERT_EQ(c.entries.size(), 1u);
  c.write(path);  // creates the folder
  const LayoutCache back = LayoutCache::read(path, kKind);
  EXPECT_EQ(back.toJsonText(), c.toJsonText());
  const LayoutCache::Entry& e = back.entries.begin()->second;
  EXPECT_EQ(e.layout, "BN folded");
  EXPECT_DOUBLE_EQ(e.ms.at("none"), 12.5);
  EXPECT_DOUBLE_EQ(e.ms.at("BN folded"), 11.0);
}

TEST(LayoutCache, AFullCacheGivesUpItsFirstEntryForANewKeyOnly) {
  LayoutCache c;
  for (std::size_t i = 0; i < LayoutCache::kMaxEntries; ++i)
    c.add("k" + std::to_string(1000 + i), {"none", {{"none", 1.0}}});
  ASSERT_EQ(c.entries.size(), LayoutCache::kMaxEntries);
  c.add("k1500", {"BN folded", {{"BN folded", 2.0}}});  // a key it holds: replaced in place
  EXPECT_EQ(c.entries.size(), LayoutCache::kMaxEntries);
  EXPECT_TRUE(c.entries.count("k1000"));
  EXPECT_EQ(c.entries.at("k1500").layout, "BN folded");
  c.add("new", {"none", {{"none", 3.0}}});  // a new key: the first in key order goes
  EXPECT_EQ(c.entries.size(), LayoutCache::kMaxEntries);
  EXPECT_FALSE(c.entries.count("k1000"));
  EXPECT_TRUE(c.entries.count("k1001"));
  EXPECT_DOUBLE_EQ(c.entries.at("new").ms.at("none"), 3.0);
}

TEST(LayoutCache, RefusesACorruptFileNamingItAndHowToRecover) {
  test::TempDir dir;
  const std::string key = goodCache()["entries"].begin().key();
  const auto with = [&](const std::string& pointer, const nlohmann::json& value) {
    nlohmann::json j = goodCache();
    j[nlohmann::json::json_pointer(pointer)] = value;
    return j.dump();
  };
  const std::string entry = "/entries/" + key;
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"not json", "not JSON"},
      {std::string(100, '[') + std::string(100, ']'), "nested deeper"},
      {with("/format", 32), "not a layout cache"},
      {with("/format", "lcpr-int8-calibration"), "not a layout cache"},
      {with("/version", 2), "layout cache version 2"},
      {with("/version", "1"), "layout cache version \"1\""},
      {with("/entries", nlohmann::json::array()), "\"entries\" is missing or not an object"},
      {with(entry, 5), "is not {\"layout\""},
      {with(entry + "/layout", 5), "is not {\"layout\""},
      {with(entry + "/layout", "channels-last"), "names no inference layout (\"channels-last\")"},
      {with(entry + "/ms/fast", 1.0), "times no inference layout (\"fast\")"},
      {with(entry + "/ms/none", -1.0), "time of \"none\" is not a positive number"},
      {with(entry + "/ms/none", "12"), "time of \"none\" is not a positive number"},
      {with(entry + "/layout", "BN folded + channels-last"), "has no time of the layout it chose"},
  };
  for (const Case& c : cases) {
    const auto path = dir / "cache.json";
    test::writeText(path, c.text);
    test::expectError([&] { LayoutCache::read(path, kKind); },
                      {path.string(), c.expect, "remove it to measure"});
  }
  nlohmann::json many = goodCache();
  for (int i = 0; i < 1001; ++i) many["entries"]["k" + std::to_string(i)] = many["entries"][key];
  test::expectError([&] { LayoutCache::fromJsonText(many.dump(), "many.json", kKind); },
                    {"many.json", "1002 entries (at most 1000)"});
  const auto big = dir / "big.json";
  test::writeText(big, std::string((1 << 20) + 1, ' '));
  test::expectError([&] { LayoutCache::read(big, kKind); }, {big.string(), "larger than any layout cache"});
}

}  // namespace
}  // namespace lcpr
