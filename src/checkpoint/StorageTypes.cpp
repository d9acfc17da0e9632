#include "checkpoint/StorageTypes.hpp"

#include <array>

#include "core/Error.hpp"

namespace lcpr {
namespace {

struct Entry {
  const char* storage;
  const char* python;
  c10::ScalarType dtype;
};

constexpr std::array<Entry, 10> kTypes{{
    {"FloatStorage", "float32", c10::ScalarType::Float},
    {"DoubleStorage", "float64", c10::ScalarType::Double},
    {"HalfStorage", "float16", c10::ScalarType::Half},
    {"BFloat16Storage", "bfloat16", c10::ScalarType::BFloat16},
    {"LongStorage", "int64", c10::ScalarType::Long},
    {"IntStorage", "int32", c10::ScalarType::Int},
    {"ShortStorage", "int16", c10::ScalarType::Short},
    {"CharStorage", "int8", c10::ScalarType::Char},
    {"ByteStorage", "uint8", c10::ScalarType::Byte},
    {"BoolStorage", "bool", c10::ScalarType::Bool},
}};

}  // namespace

std::optional<c10::ScalarType> StorageTypes::fromStorageName(std::string_view name) {
  for (const Entry& e : kTypes)
    if (name == e.storage) return e.dtype;
  if (name == "UntypedStorage") return c10::ScalarType::Byte;
  return std::nullopt;
}

std::string StorageTypes::storageName(c10::ScalarType dtype) {
  for (const Entry& e : kTypes)
    if (dtype == e.dtype) return e.storage;
  throw Error(std::string("tensors of dtype ") + c10::toString(dtype) + " cannot be stored in a checkpoint");
}

std::string StorageTypes::dtypeName(c10::ScalarType dtype) {
  for (const Entry& e : kTypes)
    if (dtype == e.dtype) return e.python;
  return c10::toString(dtype);
}

}  // namespace lcpr
