#include "core/SplitRole.hpp"

#include <array>
#include <utility>

namespace lcpr {
namespace {

constexpr std::array<std::pair<SplitRole, std::string_view>, 5> kNames = {{{SplitRole::Database, "database"},
                                                                           {SplitRole::Train, "train"},
                                                                           {SplitRole::Validation, "val"},
                                                                           {SplitRole::Test, "test"},
                                                                           {SplitRole::Dropped, "dropped"}}};

}  // namespace

std::string_view splitRoleName(SplitRole role) {
  for (const auto& [r, name] : kNames)
    if (r == role) return name;
  return "?";
}

std::optional<SplitRole> splitRoleFromName(std::string_view name) {
  for (const auto& [r, n] : kNames)
    if (n == name) return r;
  return std::nullopt;
}

}  // namespace lcpr
