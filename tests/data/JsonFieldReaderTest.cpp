// The checked field reads of untrusted JSON: each value of the right type comes back; a missing
// field, another type, a number out of range, a float where an integer belongs (which nlohmann's
// get<int>() would convert with undefined behaviour) or a non-object is one lcpr::Error line
// naming the file and the place.
#include <gtest/gtest.h>

#include <cstdint>
#include <nlohmann/json.hpp>

#include "data/JsonFieldReader.hpp"
#include "support/ErrorMatchers.hpp"

namespace lcpr {
namespace {

using nlohmann::json;

TEST(JsonFieldReader, ReadsEachTypeAndRefusesEveryOther) {
  const JsonFieldReader r("f.json");
  const json j = json::parse(R"({"s": "x", "b": true, "d": 2.5, "i": -7, "u": 18446744073709551615,
                                  "big": 1e98, "o": {"k": 1}, "n": null})");
  EXPECT_EQ(r.string(j, "s"), "x");
  EXPECT_TRUE(r.boolean(j, "b"));
  EXPECT_DOUBLE_EQ(r.number(j, "d"), 2.5);
  EXPECT_DOUBLE_EQ(r.number(j, "i"), -7.0);
  EXPECT_EQ(r.integer(j, "i"), -7);
  EXPECT_EQ(r.integer(j, "i", -7, -7), -7);
  EXPECT_EQ(r.object(j, "o").size(), 1u);
  EXPECT_EQ(r.optionalField(j, "absent"), nullptr);
  EXPECT_NE(r.optionalField(j, "n"), nullptr);

  test::expectError([&] { r.string(j, "absent", "settings"); },
                    {"f.json: settings: field 'absent' is missing"});
  test::expectError([&] { r.string(j, "d"); }, {"f.json: field 'd' must be a string"});
  test::expectError([&] { r.boolean(j, "i"); }, {"field 'i' must be true or false"});
  test::expectError([&] { r.number(j, "s"); }, {"field 's' must be a number"});
  test::expectError([&] { r.number(j, "n"); }, {"field 'n' must be a number"});
  test::expectError([&] { r.number(j, "d", 0.0, 1.0); }, {"field 'd' is 2.5, outside [0, 1]"});
  test::expectError([&] { r.integer(j, "d"); }, {"field 'd' must be an integer"});
  test::expectError([&] { r.integer(j, "big"); }, {"field 'big' must be an integer"});
  test::expectError([&] { r.integer(j, "u"); }, {"field 'u' is out of range"});
  test::expectError([&] { r.integer(j, "i", 0, 10); }, {"field 'i' is -7, outside [0, 10]"});
  test::expectError([&] { r.count(j, "i"); }, {"field 'i' must not be negative"});
  test::expectError([&] { r.object(j, "s"); }, {"field 's' must be an object"});
  test::expectError([&] { r.field(json::array(), "s", "samples[3]"); }, {"samples[3]: must be an object"});
  test::expectError([&] { r.numberValue(json("1"), "range's min"); }, {"range's min must be a number"});
  test::expectError([&] { r.fail("", "broken"); }, {"f.json: broken"});
}

}  // namespace
}  // namespace lcpr
