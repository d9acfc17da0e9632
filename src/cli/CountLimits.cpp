#include "cli/CountLimits.hpp"

#include <cerrno>
#include <cstdlib>

#include "core/MachineLimits.hpp"

namespace lcpr::cli {
namespace {

/// The value as an integer, or false (non-numbers are reported by the option's own conversion).
bool integerOf(const std::string& text, long long& value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  value = std::strtoll(text.c_str(), &end, 10);
  return errno == 0 && end != nullptr && *end == '\0';
}

/// A check of min .. max(), where max() and why() are evaluated when the option is validated
/// (reading the machine's limits may fail, and must fail inside the command's error handling).
template <typename Max, typename Why>
CLI::Validator lazyRange(long long min, Max max, Why why, const std::string& description) {
  return CLI::Validator(
      [min, max, why](std::string& text) -> std::string {
        long long v = 0;
        if (!integerOf(text, v)) return "'" + text.substr(0, 40) + "' is not a whole number";
        if (v < min) return std::to_string(v) + " is below the minimum of " + std::to_string(min);
        const long long limit = max();
        if (v > limit)
          return std::to_string(v) + " is above the limit of " + std::to_string(limit) + " (" + why() + ")";
        return "";
      },
      description);
}

}  // namespace

CLI::Validator countRange(long long min, long long max, const std::string& why) {
  return lazyRange(
      min, [max] { return max; }, [why] { return why; },
      "INT in [" + std::to_string(min) + " - " + std::to_string(max) + "]");
}

CLI::Validator threadCount(int min) {
  return lazyRange(
      min, [] { return static_cast<long long>(MachineLimits::current().maxThreads()); },
      [] { return MachineLimits::current().maxThreadsReason(); },
      "INT in [" + std::to_string(min) + " - 4 x cores]");
}

CLI::Validator loaderThreadCount() {
  return lazyRange(
      1, [] { return static_cast<long long>(MachineLimits::current().maxLoaderThreads()); },
      [] { return MachineLimits::current().maxLoaderThreadsReason(); }, "INT in [1 - 4 x cores, at most 64]");
}

}  // namespace lcpr::cli
