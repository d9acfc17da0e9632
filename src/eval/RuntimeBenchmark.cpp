#include "eval/RuntimeBenchmark.hpp"

#include <algorithm>
#include <numeric>

#include "core/Error.hpp"

namespace lcpr {
namespace {

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

RuntimeResult measureRuntime(PlaceRecognizer& recognizer, const std::vector<PreparedFrame>& frames,
                             const RuntimeSettings& settings,
                             const std::function<void(std::size_t, std::size_t)>& progress) {
  if (frames.empty()) throw Error("runtime benchmark: no query frames");
  if (recognizer.database().size() == 0) throw Error("runtime benchmark: the database is empty");
  if (settings.timed == 0) throw Error("runtime benchmark: time at least one query");
  const std::size_t n = settings.warmup + settings.timed;
  std::vector<double> describe, search;
  for (std::size_t i = 0; i < n; ++i) {
    const RecognizedPlace r = recognizer.recognize(frames[i % frames.size()], settings.k);
    if (i >= settings.warmup) {
      describe.push_back(r.describe_ms);
      search.push_back(r.search_ms);
    }
    if (progress) progress(i + 1, n);
  }
  RuntimeResult out;
  out.warmup = settings.warmup;
  out.timed = settings.timed;
  out.database_size = recognizer.database().size();
  out.k = settings.k;
  out.describe_ms_mean = mean(describe);
  out.describe_ms_median = median(describe);
  out.search_ms_mean = mean(search);
  out.search_ms_median = median(search);
  out.total_ms_mean = out.describe_ms_mean + out.search_ms_mean;
  return out;
}

}  // namespace lcpr
