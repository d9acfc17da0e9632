#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace lcpr {

/// One row (a flat JSON object) of a nuScenes table, as JsonTableReader streams it. Values are
/// kept only as far as the tables need: scalars, and arrays of numbers nested at most two deep
/// (translation, rotation, camera_intrinsic). The typed getters throw lcpr::Error naming the
/// file, the row, its token and the field.
class JsonRow {
 public:
  enum class Kind { Null, Bool, Integer, Float, String, Array, Object };

  struct Field {
    std::string key;
    Kind kind = Kind::Null;
    bool boolean = false;
    std::int64_t integer = 0;     ///< Kind::Integer (values above 2^63 - 1 are Kind::Float)
    double number = 0.0;          ///< Kind::Float, and Kind::Integer converted
    std::string text;             ///< Kind::String
    std::vector<double> numbers;  ///< Kind::Array: every number, flattened in order
    int outer = 0;                ///< Kind::Array: number of elements
    int inner = -1;               ///< Kind::Array of arrays: their common length; -2 if ragged; -1 if flat
    bool numeric = true;          ///< Kind::Array: every leaf is a number, depth <= 2
  };

  JsonRow(std::string source, std::size_t index) : source_(std::move(source)), index_(index) {}

  /// "<file>: row <i> (token <t>)", the prefix of every error about this row (i counts from 0).
  std::string where() const;
  const std::string& source() const { return source_; }
  std::size_t index() const { return index_; }

  bool has(std::string_view key) const { return find(key) != nullptr; }
  const std::string& string(std::string_view key) const;
  std::int64_t integer(std::string_view key) const;
  bool boolean(std::string_view key) const;
  /// A flat array of exactly N finite numbers (integers accepted).
  template <std::size_t N>
  std::array<double, N> numbers(std::string_view key) const {
    std::array<double, N> out{};
    const Field& f = flatNumbers(key, N);
    for (std::size_t i = 0; i < N; ++i) out[i] = f.numbers[i];
    return out;
  }
  /// An array of `rows` arrays of `cols` finite numbers, row-major; or [] when `allow_empty`
  /// (then the result is empty).
  std::vector<double> matrix(std::string_view key, int rows, int cols, bool allow_empty) const;

  /// Throws "<where>: <problem>".
  [[noreturn]] void fail(const std::string& problem) const;

  // Building (JsonTableReader).
  Field& addField(const std::string& key);
  Field* lastField() { return count_ ? &fields_[count_ - 1] : nullptr; }
  std::size_t fieldCount() const { return count_; }
  void reset(std::size_t index) {
    count_ = 0;
    index_ = index;
  }

 private:
  const Field* find(std::string_view key) const;
  const Field& require(std::string_view key, Kind kind, const char* what) const;
  const Field& flatNumbers(std::string_view key, std::size_t n) const;

  std::string source_;
  std::size_t index_ = 0;
  std::vector<Field> fields_;  ///< reused from row to row (only count_ are live)
  std::size_t count_ = 0;
};

}  // namespace lcpr
