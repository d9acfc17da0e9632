#include "runtime/Int8Calibration.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "core/Error.hpp"
#include "data/BoundedJson.hpp"
#include "data/FileBytes.hpp"
#include "data/JsonFieldReader.hpp"

namespace lcpr {

namespace {

constexpr const char* kFormat = "lcpr-int8-calibration";
constexpr int kVersion = 1;
/// Far more than any variant's quantised points (LCPR has 14 blocks x 5): a bound on hostile files.
constexpr std::size_t kMaxRanges = 1000;
constexpr std::uintmax_t kMaxFileBytes = 1 << 20;
/// The most frames `lcpr calibrate` takes (--frames, --held-out).
constexpr std::size_t kMaxTokens = 100000;

}  // namespace

std::string Int8Calibration::toJsonText() const {
  nlohmann::json ranges_json = nlohmann::json::object();
  for (const auto& [name, r] : ranges) ranges_json[name] = {r.min, r.max};
  const nlohmann::json j = {
      {"format", kFormat},
      {"version", kVersion},
      {"weights_digest", weights_digest},
      {"variant", variant},
      {"circular_padding", circular_padding},
      {"image_size", image_size},
      {"range_size", range_size},
      {"frames", frames},
      {"frame_tokens", frame_tokens},
      {"held_out_tokens", held_out_tokens},
      {"ranges", ranges_json},
      {"range_method", range_method},
      {"accuracy", {{"frames", accuracy_frames}, {"min_cosine", min_cosine}, {"mean_cosine", mean_cosine}}},
      {"timing", {{"cpu", cpu}, {"ms_per_frame", ms_per_frame}}}};
  return j.dump(1) + "\n";
}

Int8Calibration Int8Calibration::fromJsonText(const std::string& text, const std::string& source) {
  const nlohmann::json j = parseBoundedJson(text.data(), text.size(), source);
  if (!j.is_object()) throw Error::at(source, "not an int8 calibration (a JSON object expected)");
  if (const auto f = j.find("format"); f == j.end() || !f->is_string() || *f != kFormat)
    throw Error::at(source, std::string("not an int8 calibration (\"format\" is not \"") + kFormat + "\")");
  const JsonFieldReader r(source);
  if (r.integer(j, "version") != kVersion)
    throw Error::at(source, "calibration version " + j["version"].dump() + " (this lcpr reads version " +
                                std::to_string(kVersion) + ")");
  const auto tokenCount = [&](const nlohmann::json& obj, const char* key, const std::string& where = "") {
    return static_cast<int>(r.integer(obj, key, 0, static_cast<std::int64_t>(kMaxTokens), where));
  };
  Int8Calibration c;
  c.weights_digest = r.string(j, "weights_digest");
  c.variant = r.string(j, "variant");
  c.circular_padding = r.boolean(j, "circular_padding");
  c.image_size = r.string(j, "image_size");
  c.range_size = r.string(j, "range_size");
  c.frames = tokenCount(j, "frames");
  for (const auto& [key, tokens] :
       {std::pair{"frame_tokens", &c.frame_tokens}, std::pair{"held_out_tokens", &c.held_out_tokens}}) {
    const nlohmann::json& list = r.field(j, key);
    if (!list.is_array() || list.size() > kMaxTokens)
      r.fail("", std::string("field '") + key + "' is not a list of at most " + std::to_string(kMaxTokens) +
                     " tokens");
    for (const nlohmann::json& t : list) {
      if (!t.is_string()) r.fail("", std::string("field '") + key + "' holds a value that is not a token");
      tokens->push_back(t.get<std::string>());
    }
  }
  const nlohmann::json& ranges = r.object(j, "ranges");
  if (ranges.size() > kMaxRanges)
    r.fail("", std::to_string(ranges.size()) + " ranges (at most " + std::to_string(kMaxRanges) + ")");
  for (const auto& [name, v] : ranges.items()) {
    const std::string what = "range \"" + name + "\"";
    if (!v.is_array() || v.size() != 2) r.fail("", what + " is not [min, max]");
    ActivationRange range;
    range.min = r.numberValue(v[0], what + "'s min");
    range.max = r.numberValue(v[1], what + "'s max");
    if (range.min > range.max) r.fail("", what + " has min > max");
    c.ranges[name] = range;
  }
  if (j.contains("range_method")) {
    c.range_method = r.string(j, "range_method");
    if (c.range_method != "min-max" && c.range_method != "least-squares")
      r.fail("", "range_method \"" + c.range_method + "\" (min-max or least-squares expected)");
  }
  const nlohmann::json& accuracy = r.object(j, "accuracy");
  c.accuracy_frames = tokenCount(accuracy, "frames", "accuracy");
  c.min_cosine = r.number(accuracy, "min_cosine", "accuracy");
  c.mean_cosine = r.number(accuracy, "mean_cosine", "accuracy");
  // The timings are optional (a calibration without them still calibrates).
  if (const auto t = j.find("timing"); t != j.end() && t->is_object()) {
    if (const auto cpu = t->find("cpu"); cpu != t->end() && cpu->is_string()) c.cpu = cpu->get<std::string>();
    if (const auto ms = t->find("ms_per_frame"); ms != t->end() && ms->is_object())
      for (const auto& [name, v] : ms->items())
        c.ms_per_frame[name] = r.numberValue(v, "ms_per_frame \"" + name + "\"", "timing");
  }
  return c;
}

Int8Calibration Int8Calibration::read(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxFileBytes)
    throw Error::at(path, std::to_string(size) + " bytes: larger than any int8 calibration (at most " +
                              std::to_string(kMaxFileBytes) + ")");
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  return fromJsonText(std::string(bytes.begin(), bytes.end()), path);
}

}  // namespace lcpr
