#include "loop/LoopThresholds.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/Error.hpp"
#include "data/BoundedJson.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {
namespace {

nlohmann::json registrationJson(const RegistrationSettings& r) {
  return {{"min_range_m", r.min_range_m},
          {"max_range_m", r.max_range_m},
          {"voxel_m", r.voxel_m},
          {"yaw_hypotheses", r.yaw_hypotheses},
          {"coarse_correspondence_m", r.coarse_correspondence_m},
          {"max_correspondence_m", r.max_correspondence_m},
          {"coarse_iterations", r.coarse_iterations},
          {"max_iterations", r.max_iterations},
          {"min_fitness", r.min_fitness},
          {"max_rmse_m", r.max_rmse_m}};
}

/// The value of `key` in `j` as a finite number within [lo, hi].
double number(const nlohmann::json& j, const char* key, double lo, double hi, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw Error::at(where, std::string("'") + key + "' is missing or not a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v) || v < lo || v > hi)
    throw Error::at(where, std::string("'") + key + "' is " + std::to_string(v) + ", outside [" +
                               std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::string text(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_string())
    throw Error::at(where, std::string("'") + key + "' is missing or not a string");
  return j[key].get<std::string>();
}

bool flag(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_boolean())
    throw Error::at(where, std::string("'") + key + "' is missing or not true/false");
  return j[key].get<bool>();
}

}  // namespace

void LoopThresholds::write(const std::filesystem::path& path) const {
  const nlohmann::json doc = {{"format", kFormat},
                              {"version", kVersion},
                              {"threshold", threshold},
                              {"verify", verify},
                              {"registration", registrationJson(registration)},
                              {"exclude_recent_s", exclude_recent_s},
                              {"positive_radius_m", positive_radius_m},
                              {"weights_digest", weights_digest},
                              {"variant", variant},
                              {"circular_padding", circular_padding},
                              {"chosen",
                               {{"on", chosen_on},
                                {"target_precision", target_precision},
                                {"precision", precision},
                                {"recall", recall},
                                {"true_loops", true_loops},
                                {"false_loops", false_loops}}}};
  writeFileAtomic(path, doc.dump(1) + "\n");
}

LoopThresholds LoopThresholds::read(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw Error::at(where, "cannot read the loop thresholds: " + ec.message());
  if (size > (1u << 20))
    throw Error::at(where, "is " + std::to_string(size) + " bytes; a loop-thresholds file is < 1 MiB");
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  const nlohmann::json j = parseBoundedJson(bytes.data(), bytes.size(), where);
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat)
    throw Error::at(where, std::string("is not a loop-thresholds file (no \"format\": \"") + kFormat + "\")");
  if (!j.contains("version") || j["version"] != kVersion)
    throw Error::at(where, "has a loop-thresholds version other than " + std::to_string(kVersion));
  LoopThresholds t;
  t.threshold = number(j, "threshold", 0.0, 1e6, where);
  t.verify = flag(j, "verify", where);
  t.exclude_recent_s = number(j, "exclude_recent_s", 0.0, 1e7, where);
  t.positive_radius_m = number(j, "positive_radius_m", 1e-3, 1e4, where);
  t.weights_digest = text(j, "weights_digest", where);
  t.variant = text(j, "variant", where);
  t.circular_padding = flag(j, "circular_padding", where);
  if (!j.contains("registration") || !j["registration"].is_object())
    throw Error::at(where, "'registration' is missing or not an object");
  const nlohmann::json& r = j["registration"];
  const std::string rw = where + ": registration";
  RegistrationSettings& s = t.registration;
  s.min_range_m = number(r, "min_range_m", 0.0, 1e3, rw);
  s.max_range_m = number(r, "max_range_m", s.min_range_m, 1e4, rw);
  s.voxel_m = number(r, "voxel_m", 0.0, 100.0, rw);
  s.yaw_hypotheses = static_cast<int>(number(r, "yaw_hypotheses", 1, 360, rw));
  s.coarse_correspondence_m = number(r, "coarse_correspondence_m", 1e-3, 100.0, rw);
  s.max_correspondence_m = number(r, "max_correspondence_m", 1e-3, 100.0, rw);
  s.coarse_iterations = static_cast<int>(number(r, "coarse_iterations", 0, 1000, rw));
  s.max_iterations = static_cast<int>(number(r, "max_iterations", 1, 1000, rw));
  s.min_fitness = number(r, "min_fitness", 0.0, 1.0, rw);
  s.max_rmse_m = number(r, "max_rmse_m", 0.0, 100.0, rw);
  if (j.contains("chosen") && j["chosen"].is_object()) {
    // What the thresholds were chosen on (informational, each field optional), read through the
    // checked readers: nlohmann's value() would throw its own exception for a field of another
    // type, and convert an out-of-range number to an integer with undefined behaviour.
    const nlohmann::json& c = j["chosen"];
    const std::string cw = where + ": chosen";
    const auto optional = [&](const char* key, double lo, double hi, double fallback) {
      return c.contains(key) ? number(c, key, lo, hi, cw) : fallback;
    };
    if (c.contains("on")) t.chosen_on = text(c, "on", cw);
    t.target_precision = optional("target_precision", 0.0, 1.0, 1.0);
    t.precision = optional("precision", 0.0, 1.0, 0.0);
    t.recall = optional("recall", 0.0, 1.0, 0.0);
    t.true_loops = static_cast<std::uint64_t>(optional("true_loops", 0.0, 1e15, 0.0));
    t.false_loops = static_cast<std::uint64_t>(optional("false_loops", 0.0, 1e15, 0.0));
  }
  return t;
}

}  // namespace lcpr
