#include "loop/LoopThresholds.hpp"

#include <nlohmann/json.hpp>

#include "core/Error.hpp"
#include "data/BoundedJson.hpp"
#include "data/FileBytes.hpp"
#include "data/JsonFieldReader.hpp"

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
  const JsonFieldReader f(where);
  LoopThresholds t;
  t.threshold = f.number(j, "threshold", 0.0, 1e6);
  t.verify = f.boolean(j, "verify");
  t.exclude_recent_s = f.number(j, "exclude_recent_s", 0.0, 1e7);
  t.positive_radius_m = f.number(j, "positive_radius_m", 1e-3, 1e4);
  t.weights_digest = f.string(j, "weights_digest");
  t.variant = f.string(j, "variant");
  t.circular_padding = f.boolean(j, "circular_padding");
  const nlohmann::json& r = f.object(j, "registration");
  const std::string rw = "registration";
  RegistrationSettings& s = t.registration;
  s.min_range_m = f.number(r, "min_range_m", 0.0, 1e3, rw);
  s.max_range_m = f.number(r, "max_range_m", s.min_range_m, 1e4, rw);
  s.voxel_m = f.number(r, "voxel_m", 0.0, 100.0, rw);
  s.yaw_hypotheses = static_cast<int>(f.integer(r, "yaw_hypotheses", 1, 360, rw));
  s.coarse_correspondence_m = f.number(r, "coarse_correspondence_m", 1e-3, 100.0, rw);
  s.max_correspondence_m = f.number(r, "max_correspondence_m", 1e-3, 100.0, rw);
  s.coarse_iterations = static_cast<int>(f.integer(r, "coarse_iterations", 0, 1000, rw));
  s.max_iterations = static_cast<int>(f.integer(r, "max_iterations", 1, 1000, rw));
  s.min_fitness = f.number(r, "min_fitness", 0.0, 1.0, rw);
  s.max_rmse_m = f.number(r, "max_rmse_m", 0.0, 100.0, rw);
  if (j.contains("chosen") && j["chosen"].is_object()) {
    // What the thresholds were chosen on (informational, each field optional).
    const nlohmann::json& c = j["chosen"];
    const std::string cw = "chosen";
    const auto optional = [&](const char* key, double lo, double hi, double fallback) {
      return c.contains(key) ? f.number(c, key, lo, hi, cw) : fallback;
    };
    const auto optionalCount = [&](const char* key) {
      return c.contains(key)
                 ? static_cast<std::uint64_t>(f.integer(c, key, 0, std::int64_t{1000000000000000}, cw))
                 : std::uint64_t{0};
    };
    if (c.contains("on")) t.chosen_on = f.string(c, "on", cw);
    t.target_precision = optional("target_precision", 0.0, 1.0, 1.0);
    t.precision = optional("precision", 0.0, 1.0, 0.0);
    t.recall = optional("recall", 0.0, 1.0, 0.0);
    t.true_loops = optionalCount("true_loops");
    t.false_loops = optionalCount("false_loops");
  }
  return t;
}

}  // namespace lcpr
