#include "core/SplitCounts.hpp"

#include <string>

namespace lcpr {

std::string SplitCounts::summary(bool location_trains) const {
  auto n = [&](std::size_t v) { return location_trains ? std::to_string(v) : std::string("-"); };
  std::string s = "samples / database / train / val / test = " + std::to_string(samples) + " / " +
                  std::to_string(database) + " / " + n(train) + " / " + n(validation) + " / " +
                  std::to_string(test);
  s += "; dropped " + std::to_string(dropped);
  if (dropped)
    s += " (train " + std::to_string(dropped_train) + ", val " + std::to_string(dropped_validation) +
         ", test " + std::to_string(dropped_test) + ")";
  return s;
}

}  // namespace lcpr
