#include "data/JsonFieldReader.hpp"

#include <cmath>
#include <sstream>

#include "core/Error.hpp"

namespace lcpr {
namespace {

std::string fieldName(const char* key) {
  return std::string("field '") + key + "'";
}

std::string shortNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

void JsonFieldReader::fail(const std::string& where, const std::string& problem) const {
  throw Error::at(file_, (where.empty() ? "" : where + ": ") + problem);
}

const nlohmann::json& JsonFieldReader::field(const nlohmann::json& obj, const char* key,
                                             const std::string& where) const {
  const nlohmann::json* v = optionalField(obj, key, where);
  if (!v) fail(where, fieldName(key) + " is missing");
  return *v;
}

const nlohmann::json* JsonFieldReader::optionalField(const nlohmann::json& obj, const char* key,
                                                     const std::string& where) const {
  if (!obj.is_object()) fail(where, "must be an object");
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const nlohmann::json& JsonFieldReader::object(const nlohmann::json& obj, const char* key,
                                              const std::string& where) const {
  const nlohmann::json& v = field(obj, key, where);
  if (!v.is_object()) fail(where, fieldName(key) + " must be an object");
  return v;
}

std::string JsonFieldReader::string(const nlohmann::json& obj, const char* key,
                                    const std::string& where) const {
  const nlohmann::json& v = field(obj, key, where);
  if (!v.is_string()) fail(where, fieldName(key) + " must be a string");
  return v.get<std::string>();
}

bool JsonFieldReader::boolean(const nlohmann::json& obj, const char* key, const std::string& where) const {
  const nlohmann::json& v = field(obj, key, where);
  if (!v.is_boolean()) fail(where, fieldName(key) + " must be true or false");
  return v.get<bool>();
}

double JsonFieldReader::number(const nlohmann::json& obj, const char* key, const std::string& where) const {
  return numberValue(field(obj, key, where), fieldName(key), where);
}

double JsonFieldReader::number(const nlohmann::json& obj, const char* key, double lo, double hi,
                               const std::string& where) const {
  const double v = number(obj, key, where);
  if (v < lo || v > hi)
    fail(where, fieldName(key) + " is " + shortNumber(v) + ", outside [" + shortNumber(lo) + ", " +
                    shortNumber(hi) + "]");
  return v;
}

std::int64_t JsonFieldReader::integer(const nlohmann::json& obj, const char* key,
                                      const std::string& where) const {
  const nlohmann::json& v = field(obj, key, where);
  if (!v.is_number_integer()) fail(where, fieldName(key) + " must be an integer");
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
    fail(where, fieldName(key) + " is out of range");
  return v.get<std::int64_t>();
}

std::int64_t JsonFieldReader::integer(const nlohmann::json& obj, const char* key, std::int64_t lo,
                                      std::int64_t hi, const std::string& where) const {
  const std::int64_t v = integer(obj, key, where);
  if (v < lo || v > hi)
    fail(where, fieldName(key) + " is " + std::to_string(v) + ", outside [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "]");
  return v;
}

std::size_t JsonFieldReader::count(const nlohmann::json& obj, const char* key,
                                   const std::string& where) const {
  const std::int64_t v = integer(obj, key, where);
  if (v < 0) fail(where, fieldName(key) + " must not be negative");
  return static_cast<std::size_t>(v);
}

double JsonFieldReader::numberValue(const nlohmann::json& value, const std::string& what,
                                    const std::string& where) const {
  if (!value.is_number()) fail(where, what + " must be a number");
  const double d = value.get<double>();
  if (!std::isfinite(d)) fail(where, what + " is not finite");
  return d;
}

}  // namespace lcpr
