#include "data/BoundedJson.hpp"

#include <utility>
#include <vector>

#include "core/Error.hpp"

namespace lcpr {

nlohmann::json parseBoundedJson(const void* text, std::size_t size, const std::string& where, int max_depth) {
  const char* begin = static_cast<const char*>(text);
  const nlohmann::json::parser_callback_t limit = [&](int depth, nlohmann::json::parse_event_t,
                                                      nlohmann::json&) {
    if (depth > max_depth) throw Error::at(where, "JSON nested deeper than " + std::to_string(max_depth));
    return true;
  };
  try {
    return nlohmann::json::parse(begin, begin + size, limit);
  } catch (const nlohmann::json::exception& e) {
    throw Error::at(where, std::string("not JSON: ") + e.what());
  }
}

int boundedJsonDepth(const nlohmann::json& value, int max_depth) {
  // Depth-first with an explicit stack of (value, its depth); a container is one level deeper
  // than its parent.
  std::vector<std::pair<const nlohmann::json*, int>> todo{{&value, 0}};
  int deepest = 0;
  while (!todo.empty()) {
    const auto [v, depth] = todo.back();
    todo.pop_back();
    if (!v->is_structured()) continue;
    const int d = depth + 1;
    if (d > max_depth) return max_depth + 1;
    if (d > deepest) deepest = d;
    for (const auto& child : *v) todo.emplace_back(&child, d);
  }
  return deepest;
}

}  // namespace lcpr
