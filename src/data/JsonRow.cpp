#include "data/JsonRow.hpp"

#include <cmath>

#include "core/Error.hpp"

namespace lcpr {
namespace {

const char* kindName(JsonRow::Kind k) {
  switch (k) {
    case JsonRow::Kind::Null:
      return "null";
    case JsonRow::Kind::Bool:
      return "a boolean";
    case JsonRow::Kind::Integer:
      return "an integer";
    case JsonRow::Kind::Float:
      return "a number";
    case JsonRow::Kind::String:
      return "a string";
    case JsonRow::Kind::Array:
      return "an array";
    case JsonRow::Kind::Object:
      return "an object";
  }
  return "?";
}

}  // namespace

std::string JsonRow::where() const {
  std::string w = source_ + ": row " + std::to_string(index_);
  const Field* t = find("token");
  if (t && t->kind == Kind::String) w += " (token " + t->text + ")";
  return w;
}

void JsonRow::fail(const std::string& problem) const {
  throw Error(where() + ": " + problem);
}

JsonRow::Field& JsonRow::addField(const std::string& key) {
  if (count_ == fields_.size()) fields_.emplace_back();
  Field& f = fields_[count_++];
  f.key = key;
  f.kind = Kind::Null;
  f.text.clear();
  f.numbers.clear();
  f.outer = 0;
  f.inner = -1;
  f.numeric = true;
  return f;
}

const JsonRow::Field* JsonRow::find(std::string_view key) const {
  // JSON objects may repeat a key; as in Python's json, the last one wins.
  for (std::size_t i = count_; i-- > 0;)
    if (fields_[i].key == key) return &fields_[i];
  return nullptr;
}

const JsonRow::Field& JsonRow::require(std::string_view key, Kind kind, const char* what) const {
  const Field* f = find(key);
  if (!f) fail("field '" + std::string(key) + "' is missing");
  if (f->kind != kind)
    fail("field '" + std::string(key) + "' must be " + what + ", not " + kindName(f->kind));
  return *f;
}

const std::string& JsonRow::string(std::string_view key) const {
  return require(key, Kind::String, "a string").text;
}

std::int64_t JsonRow::integer(std::string_view key) const {
  return require(key, Kind::Integer, "an integer").integer;
}

bool JsonRow::boolean(std::string_view key) const {
  return require(key, Kind::Bool, "a boolean").boolean;
}

const JsonRow::Field& JsonRow::flatNumbers(std::string_view key, std::size_t n) const {
  const Field& f = require(key, Kind::Array, "an array");
  if (!f.numeric || f.inner != -1 || f.numbers.size() != n)
    fail("field '" + std::string(key) + "' must be an array of " + std::to_string(n) + " numbers");
  for (double v : f.numbers)
    if (!std::isfinite(v)) fail("field '" + std::string(key) + "' holds a non-finite number");
  return f;
}

std::vector<double> JsonRow::matrix(std::string_view key, int rows, int cols, bool allow_empty) const {
  const Field& f = require(key, Kind::Array, "an array");
  if (allow_empty && f.outer == 0) return {};
  if (!f.numeric || f.outer != rows || f.inner != cols)
    fail("field '" + std::string(key) + "' must be " + (allow_empty ? "[] or " : "") + "an array of " +
         std::to_string(rows) + " arrays of " + std::to_string(cols) + " numbers");
  for (double v : f.numbers)
    if (!std::isfinite(v)) fail("field '" + std::string(key) + "' holds a non-finite number");
  return f.numbers;
}

}  // namespace lcpr
