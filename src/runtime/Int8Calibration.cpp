#include "runtime/Int8Calibration.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "core/Error.hpp"
#include "data/BoundedJson.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {

namespace {

constexpr const char* kFormat = "lcpr-int8-calibration";
constexpr int kVersion = 1;
/// Far more than any variant's quantised points (LCPR has 14 blocks x 5): a bound on hostile files.
constexpr std::size_t kMaxRanges = 1000;
constexpr std::uintmax_t kMaxFileBytes = 1 << 20;
/// The most frames `lcpr calibrate` takes (--frames, --held-out).
constexpr std::size_t kMaxTokens = 100000;

template <class T>
T field(const nlohmann::json& j, const char* key, const std::string& source) {
  const auto it = j.find(key);
  if (it == j.end()) throw Error::at(source, std::string("no \"") + key + "\" field");
  try {
    return it->get<T>();
  } catch (const nlohmann::json::exception&) {
    throw Error::at(source, std::string("\"") + key + "\" has the wrong type");
  }
}

/// An integer field within [lo, hi]. Not field<int>: nlohmann converts a float such as 1e98 to
/// int with undefined behaviour.
int integerField(const nlohmann::json& j, const char* key, int lo, int hi, const std::string& source) {
  const auto it = j.find(key);
  if (it == j.end()) throw Error::at(source, std::string("no \"") + key + "\" field");
  if (!it->is_number_integer() ||
      (it->is_number_unsigned() ? it->get<std::uint64_t>() > static_cast<std::uint64_t>(hi)
                                : it->get<std::int64_t>() < lo || it->get<std::int64_t>() > hi))
    throw Error::at(source, std::string("\"") + key + "\" is not an integer in [" + std::to_string(lo) +
                                ", " + std::to_string(hi) + "]");
  return static_cast<int>(it->get<std::int64_t>());
}

double finiteNumber(const nlohmann::json& v, const std::string& what, const std::string& source) {
  if (!v.is_number()) throw Error::at(source, what + " is not a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw Error::at(source, what + " is not finite");
  return x;
}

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
      {"accuracy", {{"frames", accuracy_frames}, {"min_cosine", min_cosine}, {"mean_cosine", mean_cosine}}},
      {"timing", {{"cpu", cpu}, {"ms_per_frame", ms_per_frame}}}};
  return j.dump(1) + "\n";
}

Int8Calibration Int8Calibration::fromJsonText(const std::string& text, const std::string& source) {
  const nlohmann::json j = parseBoundedJson(text.data(), text.size(), source);
  if (!j.is_object()) throw Error::at(source, "not an int8 calibration (a JSON object expected)");
  // Every field is checked for its type before it is read: nlohmann's value() and get() throw
  // their own exception on a mismatch (a "format" of 32), which callers do not expect.
  if (const auto f = j.find("format"); f == j.end() || !f->is_string() || *f != kFormat)
    throw Error::at(source, std::string("not an int8 calibration (\"format\" is not \"") + kFormat + "\")");
  if (integerField(j, "version", 0, std::numeric_limits<int>::max(), source) != kVersion)
    throw Error::at(source, "calibration version " + j["version"].dump() + " (this lcpr reads version " +
                                std::to_string(kVersion) + ")");
  Int8Calibration c;
  c.weights_digest = field<std::string>(j, "weights_digest", source);
  c.variant = field<std::string>(j, "variant", source);
  c.circular_padding = field<bool>(j, "circular_padding", source);
  c.image_size = field<std::string>(j, "image_size", source);
  c.range_size = field<std::string>(j, "range_size", source);
  c.frames = integerField(j, "frames", 0, static_cast<int>(kMaxTokens), source);
  for (const auto& [key, tokens] :
       {std::pair{"frame_tokens", &c.frame_tokens}, std::pair{"held_out_tokens", &c.held_out_tokens}}) {
    const nlohmann::json list = field<nlohmann::json>(j, key, source);
    if (!list.is_array() || list.size() > kMaxTokens)
      throw Error::at(source, std::string("\"") + key + "\" is not a list of at most " +
                                  std::to_string(kMaxTokens) + " tokens");
    for (const nlohmann::json& t : list) {
      if (!t.is_string())
        throw Error::at(source, std::string("\"") + key + "\" holds a value that is not a token");
      tokens->push_back(t.get<std::string>());
    }
  }
  const nlohmann::json ranges = field<nlohmann::json>(j, "ranges", source);
  if (!ranges.is_object()) throw Error::at(source, "\"ranges\" is not an object");
  if (ranges.size() > kMaxRanges)
    throw Error::at(source,
                    std::to_string(ranges.size()) + " ranges (at most " + std::to_string(kMaxRanges) + ")");
  for (const auto& [name, r] : ranges.items()) {
    const std::string what = "range \"" + name + "\"";
    if (!r.is_array() || r.size() != 2) throw Error::at(source, what + " is not [min, max]");
    ActivationRange range;
    range.min = finiteNumber(r[0], what + "'s min", source);
    range.max = finiteNumber(r[1], what + "'s max", source);
    if (range.min > range.max) throw Error::at(source, what + " has min > max");
    c.ranges[name] = range;
  }
  const nlohmann::json accuracy = field<nlohmann::json>(j, "accuracy", source);
  if (!accuracy.is_object()) throw Error::at(source, "\"accuracy\" is not an object");
  c.accuracy_frames = integerField(accuracy, "frames", 0, static_cast<int>(kMaxTokens), source);
  c.min_cosine = finiteNumber(field<nlohmann::json>(accuracy, "min_cosine", source), "min_cosine", source);
  c.mean_cosine = finiteNumber(field<nlohmann::json>(accuracy, "mean_cosine", source), "mean_cosine", source);
  if (const auto t = j.find("timing"); t != j.end() && t->is_object()) {
    if (const auto cpu = t->find("cpu"); cpu != t->end() && cpu->is_string()) c.cpu = cpu->get<std::string>();
    if (const auto ms = t->find("ms_per_frame"); ms != t->end() && ms->is_object())
      for (const auto& [name, v] : ms->items())
        c.ms_per_frame[name] = finiteNumber(v, "ms_per_frame \"" + name + "\"", source);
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
