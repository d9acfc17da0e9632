#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "data/JsonTableReader.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

std::size_t rows(const std::string& text, const JsonTableReader::RowCallback& cb) {
  return JsonTableReader::forEachRow(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), cb,
                                     "t.json");
}

TEST(JsonTableReader, ScalarsArraysAndIgnoredValues) {
  const std::string text = R"([
    {"token": "a", "n": -5, "big": 18446744073709551615, "f": 2.5, "b": true, "z": null,
     "translation": [1, 2.5, -3e2], "camera_intrinsic": [[1, 0, 2], [0, 1, 3], [0, 0, 1]],
     "meta": {"nested": [1, {"deep": [2]}], "k": "v"}, "tags": ["x", "y"], "token": "b"},
    {"camera_intrinsic": [], "translation": [[1, 2, 3]]}
  ])";
  std::vector<std::string> seen;
  EXPECT_EQ(rows(text,
                 [&](const JsonRow& r) {
                   if (r.index() == 0) {
                     EXPECT_EQ(r.string("token"), "b");  // a repeated key: the last one wins, as in Python
                     EXPECT_EQ(r.integer("n"), -5);
                     EXPECT_TRUE(r.boolean("b"));
                     EXPECT_TRUE(r.has("z"));
                     EXPECT_TRUE(r.has("meta"));
                     EXPECT_EQ(r.numbers<3>("translation"), (std::array<double, 3>{1, 2.5, -300}));
                     EXPECT_EQ(r.matrix("camera_intrinsic", 3, 3, false),
                               (std::vector<double>{1, 0, 2, 0, 1, 3, 0, 0, 1}));
                     test::expectError([&] { r.integer("big"); },
                                       {"t.json: row 0 (token b)", "'big' must be an integer, not a number"});
                     test::expectError([&] { r.integer("f"); }, {"'f' must be an integer, not a number"});
                     test::expectError([&] { r.string("meta"); }, {"'meta' must be a string, not an object"});
                     test::expectError([&] { r.numbers<2>("tags"); },
                                       {"'tags' must be an array of 2 numbers"});
                     test::expectError([&] { r.string("missing"); }, {"field 'missing' is missing"});
                   } else {
                     EXPECT_TRUE(r.matrix("camera_intrinsic", 3, 3, true).empty());
                     test::expectError([&] { r.matrix("camera_intrinsic", 3, 3, false); },
                                       {"row 1:", "3 arrays of 3 numbers"});
                     test::expectError([&] { r.numbers<3>("translation"); }, {"an array of 3 numbers"});
                   }
                   seen.push_back(std::to_string(r.index()));
                 }),
            2u);
  EXPECT_EQ(seen, (std::vector<std::string>{"0", "1"}));
}

TEST(JsonTableReader, MatrixShapesAreChecked) {
  for (const char* bad :
       {R"([[1, 2, 3], [4, 5], [6, 7, 8]])", R"([[1, 2, 3], [4, 5, 6]])", R"([1, 2, 3, 4, 5, 6, 7, 8, 9])",
        R"([[1, 2, 3], 4, [6, 7, 8]])", R"([[1, 2, [3]], [4, 5, 6], [6, 7, 8]])",
        R"([[1, 2, "3"], [4, 5, 6], [6, 7, 8]])", R"([[1, 2, {}], [4, 5, 6], [6, 7, 8]])"}) {
    const std::string text = std::string(R"([{"token": "t", "k": )") + bad + "}]";
    rows(text, [&](const JsonRow& r) {
      test::expectError([&] { r.matrix("k", 3, 3, true); },
                        {"field 'k' must be [] or an array of 3 arrays of 3 numbers"});
    });
  }
}

TEST(JsonTableReader, EmptyTableAndRowObjectsReused) {
  EXPECT_EQ(rows(" [ ] ", [](const JsonRow&) { FAIL(); }), 0u);
  // Fields of one row do not leak into the next.
  EXPECT_EQ(rows(R"([{"a": "1", "b": [1, 2]}, {"c": 3}])",
                 [](const JsonRow& r) {
                   if (r.index() == 1) {
                     EXPECT_FALSE(r.has("a"));
                     EXPECT_FALSE(r.has("b"));
                     EXPECT_EQ(r.integer("c"), 3);
                   }
                 }),
            2u);
}

TEST(JsonTableReader, StructureErrors) {
  auto none = [](const JsonRow&) {};
  test::expectError([&] { rows("{}", none); }, {"t.json", "must be a JSON array of rows, not an object"});
  test::expectError([&] { rows("7", none); }, {"t.json", "not a single value"});
  test::expectError([&] { rows("[{}, [1]]", none); }, {"t.json", "row 1 is an array, not an object"});
  test::expectError([&] { rows("[{}, \"x\"]", none); }, {"row 1 is a scalar, not an object"});
  test::expectError([&] { rows("[{\"a\": 1}", none); },
                    {"malformed JSON at byte offset 9 (line 1, column 10)", "unexpected end of input"});
  test::expectError([&] { rows("[{\"a\": 1},]", none); }, {"malformed JSON at byte offset 10"});
  test::expectError([&] { rows("[{\"a\": 1}\n,\n{\"a\": 01}]", none); },
                    {"malformed JSON at byte offset 19 (line 3, column 8)"});
  test::expectError([&] { rows("[{\"a\": \"\xff\"}]", none); },
                    {"malformed JSON at byte offset", "invalid string"});
  test::expectError([&] { rows("[{\"a\": NaN}]", none); }, {"malformed JSON at byte offset 7"});
}

TEST(JsonTableReader, CallbackErrorsPropagate) {
  test::expectError([&] { rows(R"([{"token": "x"}])", [](const JsonRow& r) { r.fail("no good"); }); },
                    {"t.json: row 0 (token x): no good"});
}

TEST(JsonTableReader, MissingFile) {
  test::expectError([&] { JsonTableReader::forEachRow("/nonexistent/sample.json", [](const JsonRow&) {}); },
                    {"/nonexistent/sample.json", "table file is missing"});
}

}  // namespace
}  // namespace lcpr
