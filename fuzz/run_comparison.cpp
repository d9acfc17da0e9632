// libFuzzer target: what lcpr report reads and renders. The input is a results.json (of lcpr
// eval) and a metrics.jsonl (of lcpr train), separated by the first NUL byte; both are read as
// the command reads them (parseBoundedJson, parseTrainingLog), compared (compareRuns) and
// written out as the Markdown table and the HTML page with its training charts.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "data/BoundedJson.hpp"
#include "eval/RunComparison.hpp"
#include "eval/TrainingLog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const std::string input(reinterpret_cast<const char*>(data), size);
    const std::size_t nul = input.find('\0');
    const std::string results = input.substr(0, nul);
    const std::string metrics = nul == std::string::npos ? std::string() : input.substr(nul + 1);
    std::vector<lcpr::RunRecord> runs(1);
    runs[0].label = "fuzz";
    runs[0].source = "fuzz/results.json";
    if (!results.empty())
      runs[0].results = lcpr::parseBoundedJson(results.data(), results.size(), runs[0].source);
    if (!metrics.empty()) runs[0].training = lcpr::parseTrainingLog(metrics, "fuzz/metrics.jsonl");
    // A second run with the training alone, as a training folder beside an evaluation gives.
    runs.push_back(runs[0]);
    runs[1].label = "fuzz-training";
    runs[1].results = nullptr;
    if (runs[1].training.is_null()) runs.pop_back();
    const nlohmann::json rows = lcpr::compareRuns(runs);
    const std::string table = lcpr::runComparisonMarkdown(rows);
    const std::string page = lcpr::renderRunComparisonHtml(runs, rows);
    if (table.empty() || page.empty()) __builtin_trap();
  } catch (const lcpr::Error&) {
  }
  return 0;
}
