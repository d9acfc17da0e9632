#pragma once
// Checked reads of the fields of a JSON document from an untrusted file. nlohmann's own accessors
// throw their own exception for a field of another type (value(), get()) and convert a number
// out of the target's range with undefined behaviour (get<int>() of 1e98); these check the type
// and the range first, and every problem is an lcpr::Error naming the file and the field's place:
// "<file>: <where>: field '<key>' must be a number".
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

namespace lcpr {

class JsonFieldReader {
 public:
  /// `file` names the document in every error.
  explicit JsonFieldReader(std::string file) : file_(std::move(file)) {}

  /// Throws lcpr::Error "<file>: <where>: <problem>" (without "<where>: " when where is empty).
  [[noreturn]] void fail(const std::string& where, const std::string& problem) const;

  /// The value of `key` in `obj`; fails when obj is not an object or has no such field.
  const nlohmann::json& field(const nlohmann::json& obj, const char* key,
                              const std::string& where = "") const;
  /// The value of `key` in the object `obj`, or nullptr when it has none.
  const nlohmann::json* optionalField(const nlohmann::json& obj, const char* key,
                                      const std::string& where = "") const;
  /// The field as an object (fails for another type).
  const nlohmann::json& object(const nlohmann::json& obj, const char* key,
                               const std::string& where = "") const;

  std::string string(const nlohmann::json& obj, const char* key, const std::string& where = "") const;
  bool boolean(const nlohmann::json& obj, const char* key, const std::string& where = "") const;
  /// A finite number.
  double number(const nlohmann::json& obj, const char* key, const std::string& where = "") const;
  /// A finite number within [lo, hi].
  double number(const nlohmann::json& obj, const char* key, double lo, double hi,
                const std::string& where = "") const;
  /// An integer (a JSON number without fraction or exponent) that fits int64.
  std::int64_t integer(const nlohmann::json& obj, const char* key, const std::string& where = "") const;
  /// An integer within [lo, hi].
  std::int64_t integer(const nlohmann::json& obj, const char* key, std::int64_t lo, std::int64_t hi,
                       const std::string& where = "") const;
  /// A non-negative integer.
  std::size_t count(const nlohmann::json& obj, const char* key, const std::string& where = "") const;

  /// `value` itself (an array element, say) as a finite number; `what` names it in the error.
  double numberValue(const nlohmann::json& value, const std::string& what,
                     const std::string& where = "") const;

 private:
  std::string file_;
};

}  // namespace lcpr
