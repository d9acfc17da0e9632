#pragma once
#include <optional>
#include <string_view>

namespace lcpr {

/// What a sample is in the splits of one location.
enum class SplitRole {
  Database,    ///< a database (map) sample
  Train,       ///< a training query
  Validation,  ///< a validation query
  Test,        ///< a test query
  Dropped,     ///< a query without any database sample within the positive radius
};

/// The names used in splits files: "database", "train", "val", "test", "dropped".
std::string_view splitRoleName(SplitRole role);
/// The role of a name above, or nothing.
std::optional<SplitRole> splitRoleFromName(std::string_view name);

}  // namespace lcpr
