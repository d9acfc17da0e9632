// parseBoundedJson / boundedJsonDepth: untrusted JSON with a nesting bound, so that no reader
// hands on a value whose copy or dump would overflow the stack.
#include <gtest/gtest.h>

#include <string>

#include "data/BoundedJson.hpp"
#include "support/ErrorMatchers.hpp"

namespace lcpr {
namespace {

nlohmann::json parseText(const std::string& text, int max_depth) {
  return parseBoundedJson(text.data(), text.size(), "s.json", max_depth);
}

// depth levels of alternating arrays and objects around a number.
std::string nested(int depth) {
  std::string open, close;
  for (int i = 0; i < depth; ++i) {
    open += i % 2 ? "{\"k\":" : "[";
    close = (i % 2 ? "}" : "]") + close;
  }
  return open + "1" + close;
}

TEST(BoundedJson, TheParserAndTheDepthCountAgree) {
  EXPECT_EQ(boundedJsonDepth(parseText("7", 4)), 0);
  EXPECT_EQ(boundedJsonDepth(parseText("[]", 4)), 1);
  EXPECT_EQ(boundedJsonDepth(parseText(R"({"a": [1, {"b": []}], "c": 2})", 4)), 4);
  for (int depth = 1; depth <= 6; ++depth) {
    const nlohmann::json j = parseText(nested(depth), depth);  // exactly at the bound: accepted
    EXPECT_EQ(boundedJsonDepth(j, depth), depth);
    EXPECT_EQ(boundedJsonDepth(j, depth - 1), depth);  // "deeper than depth - 1"
    test::expectError([&] { parseText(nested(depth + 1), depth); },
                      {"s.json", "JSON nested deeper than " + std::to_string(depth)});
  }
}

TEST(BoundedJson, HostileDocumentsAreErrorsNamingTheFile) {
  // 300000 nested arrays: nlohmann would parse them, and a copy of the result overflows the stack.
  const std::string deep = std::string(300000, '[') + std::string(300000, ']');
  test::expectError([&] { parseText(deep, kMaxJsonDepth); }, {"s.json", "JSON nested deeper than 32"});
  test::expectError([&] { parseText("", kMaxJsonDepth); }, {"s.json", "not JSON: "});
  test::expectError([&] { parseText("{\"a\": [1, 2", kMaxJsonDepth); }, {"s.json", "not JSON: "});
  test::expectError([&] { parseText(std::string("\x89PNG\r\n\x1a\n", 8), kMaxJsonDepth); },
                    {"s.json", "not JSON: "});
  test::expectError([&] { parseText("[1e999]", kMaxJsonDepth); }, {"s.json", "not JSON: "});
  test::expectError([&] { parseText("[NaN]", kMaxJsonDepth); }, {"s.json", "not JSON: "});
}

}  // namespace
}  // namespace lcpr
