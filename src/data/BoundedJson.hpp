#pragma once
// JSON documents from untrusted files (settings, token lists) with a bound on their nesting.
// nlohmann parses iteratively, but copying, comparing and dumping a value recurse once per level:
// a 1 MB file of nested brackets parses fine and then overflows the stack when it is copied or
// written out, far from the file that caused it. Readers therefore refuse deep documents at once.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

namespace lcpr {

/// The deepest nesting (arrays and objects) a settings document may have; the place database
/// stores and reads its settings with the same bound.
constexpr int kMaxJsonDepth = 32;

/// Parses `size` bytes of JSON text. Throws lcpr::Error naming `where`: "not JSON: <the parser's
/// message>" for a syntax error, "JSON nested deeper than <max_depth>" for deep nesting.
nlohmann::json parseBoundedJson(const void* text, std::size_t size, const std::string& where,
                                int max_depth = kMaxJsonDepth);

/// The nesting depth of a value (a scalar is 0, [] and {} are 1), counted without recursion and
/// stopping early: returns max_depth + 1 for anything deeper than max_depth.
int boundedJsonDepth(const nlohmann::json& value, int max_depth = kMaxJsonDepth);

}  // namespace lcpr
