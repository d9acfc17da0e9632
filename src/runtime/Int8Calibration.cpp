#include "runtime/Int8Calibration.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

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

std::uint64_t fnvBytes(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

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

double finiteNumber(const nlohmann::json& v, const std::string& what, const std::string& source) {
  if (!v.is_number()) throw Error::at(source, what + " is not a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw Error::at(source, what + " is not finite");
  return x;
}

}  // namespace

std::string weightsDigest(const LcprNet& net) {
  torch::NoGradGuard no_grad;
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const auto add = [&](const std::string& name, const torch::Tensor& t) {
    h = fnvBytes(h, name.data(), name.size());
    const torch::Tensor c = t.to(torch::kFloat32).contiguous();
    for (const int64_t s : c.sizes()) h = fnvBytes(h, &s, sizeof s);
    h = fnvBytes(h, c.data_ptr(), static_cast<std::size_t>(c.numel()) * sizeof(float));
  };
  for (const auto& p : net->named_parameters(/*recurse=*/true)) add(p.key(), p.value());
  for (const auto& b : net->named_buffers(/*recurse=*/true)) add(b.key(), b.value());
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return std::string("fnv1a64:") + hex;
}

std::string cpuModelName() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon != std::string::npos && colon + 2 <= line.size()) return line.substr(colon + 2);
  }
  return "unknown CPU";
}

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
      {"ranges", ranges_json},
      {"accuracy", {{"frames", accuracy_frames}, {"min_cosine", min_cosine}, {"mean_cosine", mean_cosine}}},
      {"timing", {{"cpu", cpu}, {"ms_per_frame", ms_per_frame}}}};
  return j.dump(1) + "\n";
}

Int8Calibration Int8Calibration::fromJsonText(const std::string& text, const std::string& source) {
  const nlohmann::json j = parseBoundedJson(text.data(), text.size(), source);
  if (!j.is_object()) throw Error::at(source, "not an int8 calibration (a JSON object expected)");
  if (j.value("format", std::string()) != kFormat)
    throw Error::at(source, std::string("not an int8 calibration (\"format\" is not \"") + kFormat + "\")");
  if (field<int>(j, "version", source) != kVersion)
    throw Error::at(source, "calibration version " + j["version"].dump() + " (this lcpr reads version " +
                                std::to_string(kVersion) + ")");
  Int8Calibration c;
  c.weights_digest = field<std::string>(j, "weights_digest", source);
  c.variant = field<std::string>(j, "variant", source);
  c.circular_padding = field<bool>(j, "circular_padding", source);
  c.image_size = field<std::string>(j, "image_size", source);
  c.range_size = field<std::string>(j, "range_size", source);
  c.frames = field<int>(j, "frames", source);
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
  c.accuracy_frames = field<int>(accuracy, "frames", source);
  c.min_cosine = finiteNumber(field<nlohmann::json>(accuracy, "min_cosine", source), "min_cosine", source);
  c.mean_cosine = finiteNumber(field<nlohmann::json>(accuracy, "mean_cosine", source), "mean_cosine", source);
  if (const auto t = j.find("timing"); t != j.end() && t->is_object()) {
    c.cpu = t->value("cpu", std::string());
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

void Int8Calibration::applyTo(LcprNet& net, const std::string& source) const {
  if (variant != variantName(net->config().variant))
    throw Error::at(source, "calibrates an " + variant + " network, the checkpoint is " +
                                variantName(net->config().variant));
  if (weights_digest != weightsDigest(net))
    throw Error::at(source, "was made for other weights (digest " + weights_digest + ", the checkpoint's " +
                                weightsDigest(net) + "): run lcpr calibrate for this checkpoint");
  try {
    net->setActivationRanges(ranges);
  } catch (const Error& e) {
    throw Error::at(source, e.what());
  }
}

}  // namespace lcpr
