#pragma once
// The dtypes a checkpoint may hold and their names in the pickle stream: torch.save names a
// storage's dtype through its legacy class (torch.FloatStorage, torch.HalfStorage, ...).
#include <c10/core/ScalarType.h>

#include <optional>
#include <string>
#include <string_view>

namespace lcpr {

struct StorageTypes {
  /// "FloatStorage" -> float32, ... (the name after "torch."); "UntypedStorage" is uint8 (bytes).
  /// nullopt for any other name.
  static std::optional<c10::ScalarType> fromStorageName(std::string_view name);
  /// float32 -> "FloatStorage". Throws lcpr::Error for dtypes a checkpoint cannot hold here.
  static std::string storageName(c10::ScalarType dtype);
  /// Python's name: float32, float64, float16, bfloat16, int64, int32, int16, int8, uint8, bool.
  static std::string dtypeName(c10::ScalarType dtype);
};

}  // namespace lcpr
