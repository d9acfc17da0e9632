#include "support/ParityFixtures.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "model/StateDictEntry.hpp"
#include "support/TestEnv.hpp"

namespace lcpr::test {

namespace {

std::vector<int64_t> parseShape(const std::string& text) {
  std::vector<int64_t> shape;
  if (text == "scalar") return shape;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, 'x')) shape.push_back(std::stoll(part));
  return shape;
}

torch::Tensor descriptorTensor(const nlohmann::json& rows) {
  std::vector<float> values;
  for (const auto& row : rows)
    for (const auto& v : row) values.push_back(v.get<float>());
  const int64_t n = static_cast<int64_t>(rows.size());
  return torch::from_blob(values.data(), {n, static_cast<int64_t>(values.size()) / n}, torch::kFloat32)
      .clone();
}

nlohmann::json readJson(const std::string& name) {
  return nlohmann::json::parse(readText(sharedDir() / "parity" / name));
}

}  // namespace

std::vector<ParityCase> loadParityCases() {
  std::vector<ParityCase> cases;
  const nlohmann::json json = readJson("cases.json");
  for (const auto& c : json.at("cases")) {
    ParityCase pc;
    pc.name = c.at("name").get<std::string>();
    pc.weight_seed = c.at("weight_seed").get<int64_t>();
    pc.input_seed = c.at("input_seed").get<int64_t>();
    pc.image_shape = c.at("image_shape").get<std::vector<int64_t>>();
    pc.lidar_shape = c.at("lidar_shape").get<std::vector<int64_t>>();
    pc.descriptor = descriptorTensor(c.at("descriptor"));
    cases.push_back(std::move(pc));
  }
  return cases;
}

void makeParityWeights(torch::nn::Module& module, int64_t seed) {
  std::map<std::string, torch::Tensor> entries;
  for (const auto& e : stateDictEntries(module)) entries.emplace(e.key, e.value);

  std::ifstream plan(sharedDir() / "parity" / "init_plan.tsv");
  if (!plan) throw std::runtime_error("cannot open init_plan.tsv");
  std::string line;
  std::getline(plan, line);  // header: key shape kind scale offset
  torch::NoGradGuard no_grad;
  torch::manual_seed(static_cast<uint64_t>(seed));
  std::size_t assigned = 0;
  while (std::getline(plan, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string key, shape_text, kind, scale_text, offset_text;
    std::getline(ss, key, '\t');
    std::getline(ss, shape_text, '\t');
    std::getline(ss, kind, '\t');
    std::getline(ss, scale_text, '\t');
    std::getline(ss, offset_text, '\t');
    const auto it = entries.find(key);
    if (it == entries.end()) throw std::runtime_error("init_plan key not in the model: " + key);
    const auto shape = parseShape(shape_text);
    if (it->second.sizes() != c10::IntArrayRef(shape))
      throw std::runtime_error("init_plan shape " + shape_text + " differs for " + key);
    const double scale = std::stod(scale_text), offset = std::stod(offset_text);
    if (kind == "randn") {
      it->second.copy_(torch::randn(shape) * scale + offset);
    } else if (kind == "rand") {
      it->second.copy_(torch::rand(shape) * scale + offset);
    } else if (kind == "skip") {
      it->second.zero_();
    } else {
      throw std::runtime_error("init_plan kind '" + kind + "' unknown for " + key);
    }
    ++assigned;
  }
  if (assigned != entries.size())
    throw std::runtime_error("init_plan assigned " + std::to_string(assigned) + " of " +
                             std::to_string(entries.size()) + " state-dict entries");
}

ParityInputs makeParityInputs(const ParityCase& c) {
  torch::manual_seed(static_cast<uint64_t>(c.input_seed));
  ParityInputs in;
  in.images = torch::randn(c.image_shape);
  in.lidar = torch::randn(c.lidar_shape);
  return in;
}

ParitySampleFiles loadParitySample() {
  ParitySampleFiles s;
  const auto dir = sharedDir() / "parity";
  const auto img = readBytes(dir / "images_6x256x704x3.u8");
  const auto rng = readBytes(dir / "range_image_32x1056.f32");
  if (img.size() != 6u * 256 * 704 * 3 || rng.size() != 32u * 1056 * 4)
    throw std::runtime_error("parity sample files have unexpected sizes");
  s.images.assign(img.begin(), img.end());
  s.range.resize(32 * 1056);
  std::memcpy(s.range.data(), rng.data(), rng.size());
  const auto json = readJson("real_sample.json");
  s.weight_seed = json.at("weight_seed").get<int64_t>();
  const nlohmann::json rows = nlohmann::json::array({json.at("descriptor")});
  s.descriptor = descriptorTensor(rows);
  return s;
}

InputBatch paritySampleBatch(const ParitySampleFiles& s, bool channels_last) {
  std::array<ImageU8, kNumCameras> cams;
  const std::size_t bytes = 256u * 704 * 3;
  for (std::size_t i = 0; i < kNumCameras; ++i) {
    cams[i] = ImageU8(256, 704, 3);
    std::memcpy(cams[i].data.data(), s.images.data() + i * bytes, bytes);
  }
  RangeImage range(32, 1056);
  range.data = s.range;
  return InputBatch::fromFrame(cams, range, channels_last);
}

float maxAbsDiff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<float>();
}

double minRowCosine(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor a64 = a.to(torch::kFloat64), b64 = b.to(torch::kFloat64);
  return ((a64 * b64).sum(1) / (a64.norm(2, 1) * b64.norm(2, 1))).min().item<double>();
}

double expectCosineToReference(const char* label, const std::string& what, const torch::Tensor& d,
                               const torch::Tensor& reference, double min_cosine) {
  const double cosine = minRowCosine(d, reference);
  std::printf("[%s] %s: min cosine to the float32 reference %.6f, max abs difference %.3g\n", label,
              what.c_str(), cosine, maxAbsDiff(d, reference));
  EXPECT_GE(cosine, min_cosine) << what;
  return cosine;
}

}  // namespace lcpr::test
