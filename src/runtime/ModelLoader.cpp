#include "runtime/ModelLoader.hpp"

#include <cstdio>
#include <filesystem>
#include <optional>
#include <vector>

#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/StateDict.hpp"
#include "core/CpuFeatures.hpp"
#include "core/Error.hpp"
#include "model/Precision.hpp"
#include "runtime/Int8Calibration.hpp"

namespace lcpr {
namespace {

bool hasKeyPrefix(const PyValue& state, const std::string& prefix) {
  for (const auto& [key, value] : state.asDict().items) {
    if (!key.isString()) continue;
    std::string k = key.asString();
    if (k.rfind("module.", 0) == 0) k = k.substr(7);
    if (k.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

Variant variantOf(const PyValue& root, const std::string& source) {
  const PyValue& state = StateDict::locate(root, source);
  const bool fusion = hasKeyPrefix(state, "fusion1."), image = hasKeyPrefix(state, "conv1_i."),
             lidar = hasKeyPrefix(state, "conv_l.");
  if (fusion && image && lidar) return Variant::Lcpr;
  if (image && !lidar && !fusion) return Variant::LcprI;
  if (lidar && !image && !fusion) return Variant::LcprL;
  throw Error::at(source,
                  "cannot tell the network variant from its keys (no conv1_i / conv_l / fusion1 entries as "
                  "LCPR, LCPR-I or LCPR-L have); give --variant");
}

std::uint64_t fnvBytes(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// Sets a calibration's ranges on `net` after checking that they were made for its weights and
/// variant (lcpr::Error naming `source` otherwise).
void applyCalibration(const Int8Calibration& c, LcprNet& net, const std::string& source) {
  const std::string variant = variantName(net->config().variant);
  if (c.variant != variant)
    throw Error::at(source, "calibrates an " + c.variant + " network, the checkpoint is " + variant);
  const std::string digest = weightsDigest(net);
  if (c.weights_digest != digest)
    throw Error::at(source, "was made for other weights (digest " + c.weights_digest + ", the checkpoint's " +
                                digest + "): run lcpr calibrate for this checkpoint");
  try {
    net->setActivationRanges(c.ranges);
  } catch (const Error& e) {
    throw Error::at(source, e.what());
  }
}

/// Auto with a calibration: the fastest of the precisions that run here and meet their accuracy
/// bar (bf16: the tests' cosine 0.999; int8: the calibration's measured minimum cosine), by the
/// calibration's timings where they were measured on this CPU model, else int8 before bf16
/// before fp32 (the order measured on the CPUs in BENCHMARKS.md).
Precision autoPrecision(const Int8Calibration& c, std::string& reason) {
  std::vector<Precision> candidates = {Precision::Fp32};
  if (cpuHasAvx512Bf16()) candidates.push_back(Precision::Bf16);
  if (c.min_cosine >= Int8Calibration::kAutoMinCosine) candidates.push_back(Precision::Int8);
  bool timed = c.cpu == CpuFeatures::current().identity();
  for (const Precision p : candidates) timed = timed && c.ms_per_frame.count(precisionName(p)) > 0;
  if (!timed) {
    reason = "int8 before bf16 before fp32 (no timing of this CPU model in the calibration)";
    return candidates.back();
  }
  Precision best = candidates.front();
  for (const Precision p : candidates)
    if (c.ms_per_frame.at(precisionName(p)) < c.ms_per_frame.at(precisionName(best))) best = p;
  reason = "the fastest on this CPU model by the calibration's timings";
  return best;
}

/// The calibration file, read (and checked as a file) before the checkpoint, so that a bad one
/// fails before a large checkpoint is read; none for "".
std::optional<Int8Calibration> readCalibration(Precision arithmetic, const std::string& calibration) {
  if (arithmetic == Precision::Int8 && calibration.empty())
    throw Error::at("precision int8", "needs --calibration FILE (made by lcpr calibrate for these weights)");
  if (calibration.empty()) return std::nullopt;
  return Int8Calibration::read(calibration);
}

/// Sets the network's precision; with a calibration its ranges first (checked against the
/// weights), and an int8 network quantised at once, so that a bad calibration fails before any
/// frame is read.
void applyPrecision(LoadedModel& m, Precision arithmetic, const std::optional<Int8Calibration>& cal,
                    const std::string& calibration) {
  Precision chosen = arithmetic;
  if (cal) {
    const Int8Calibration& c = *cal;
    applyCalibration(c, m.net, calibration);
    m.info["calibration"] = calibration;
    m.info["calibration_min_cosine"] = c.min_cosine;
    if (arithmetic == Precision::Auto) {
      std::string reason;
      chosen = autoPrecision(c, reason);
      m.info["precision_choice"] = reason;
    }
  }
  m.net->setPrecision(chosen);
  if (m.net->precision() == Precision::Int8) m.net->optimiseForInference();
  m.info["precision"] = precisionName(m.net->precision());
}

}  // namespace

Variant detectVariant(const std::string& checkpoint) {
  return variantOf(CheckpointReader::read(checkpoint).root, checkpoint);
}

LoadedModel loadModel(const std::string& checkpoint, const std::string& variant, bool circular_padding,
                      const std::string& precision, const std::string& calibration) {
  const Precision arithmetic = parsePrecision(precision);  // a bad name before reading the file
  const std::optional<Int8Calibration> cal = readCalibration(arithmetic, calibration);
  const CheckpointReader::Result ck = CheckpointReader::read(checkpoint);
  ModelConfig config;
  config.variant = variant.empty() ? variantOf(ck.root, checkpoint) : parseVariant(variant);
  config.circular_padding = circular_padding;
  LoadedModel m;
  m.net = LcprNet(config);
  m.checkpoint = checkpoint;
  const StateDict::LoadReport report = StateDict::load(*m.net, ck.root, checkpoint);
  m.info = {{"layout", report.layout},
            {"stripped_module_prefix", report.stripped_module_prefix},
            {"tensors", report.loaded.size()},
            {"converted", report.converted.size()},
            {"format", CheckpointReader::formatName(ck.format)},
            {"file_bytes", std::filesystem::file_size(checkpoint)},
            {"variant_from", variant.empty() ? "checkpoint keys" : "--variant"}};
  if (const PyValue* epoch = ck.root.find("epoch"); epoch && epoch->type() == PyValue::Type::Int) {
    m.info["epoch"] = epoch->asInt();
  }
  m.net->eval();
  applyPrecision(m, arithmetic, cal, calibration);
  return m;
}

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

LoadedModel randomModel(const std::string& variant, bool circular_padding, const std::string& precision) {
  const Precision arithmetic = parsePrecision(precision);
  if (arithmetic == Precision::Int8)
    throw Error::at("precision int8", "needs trained weights and their calibration, not a random network");
  ModelConfig config;
  config.variant = variant.empty() ? Variant::Lcpr : parseVariant(variant);
  config.circular_padding = circular_padding;
  LoadedModel m;
  m.net = LcprNet(config);
  m.info = {{"weights", "random initialisation (the reference's init), for timing"}};
  m.net->eval();
  m.net->setPrecision(arithmetic);
  m.info["precision"] = precisionName(m.net->precision());
  return m;
}

}  // namespace lcpr
