// Loading state dicts written by PyTorch into a module, as load_state_dict does.
#include <gtest/gtest.h>

#include "CheckpointTestUtil.hpp"
#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/StateDict.hpp"
#include "core/Error.hpp"

namespace lcpr {
namespace {

using nlohmann::json;

// The manifest record of a tensor at a path ("s:key" tokens).
const json& manifestTensor(const std::string& file, const json& path) {
  for (const json& rec : test::pytorchManifest().at("files").at(file))
    if (rec.at("path") == path) return rec;
  throw std::runtime_error("no record " + path.dump() + " in " + file);
}

// Every module tensor equals the file's tensor of that key, bit for bit.
void expectModuleEqualsFile(const torch::nn::Module& m, const std::string& file, const std::string& container,
                            const std::string& prefix = "") {
  const PyValue sd = StateDict::of(m);
  for (const auto& [k, v] : sd.asDict().items) {
    json path = json::array();
    if (!container.empty()) path.push_back("s:" + container);
    path.push_back("s:" + prefix + k.asString());
    const json& rec = manifestTensor(file, path);
    EXPECT_EQ(rec.at("crc"), test::tensorCrc(v.asTensor())) << k.asString();
  }
}

std::vector<test::KeyRow> smallKeys() {
  std::vector<test::KeyRow> out;
  for (const auto& r : test::lcprKeys())
    for (const char* p : {"conv1_i.", "bn1_i.", "conv_l.", "layer1_i.0.", "eca."})
      if (r.key.rfind(p, 0) == 0) out.push_back(r);
  return out;
}

std::string loadError(torch::nn::Module& m, const std::string& file, const StateDict::LoadOptions& o = {}) {
  try {
    StateDict::loadFile(m, test::pytorchFiles() / file, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(StateDictLoad, ReferenceLayoutIntoTheLcprKeys) {
  auto net = test::keyedModule(test::lcprKeys(), 5);
  const auto report = StateDict::loadFile(*net, test::pytorchFiles() / "reference.pth");
  EXPECT_EQ(report.layout, "net");
  EXPECT_EQ(report.loaded.size(), 573u);
  EXPECT_TRUE(report.converted.empty());
  EXPECT_FALSE(report.stripped_module_prefix);
  expectModuleEqualsFile(*net, "reference.pth", "net");
}

TEST(StateDictLoad, LegacyReferenceBareAndDataParallel) {
  auto m = test::keyedModule(smallKeys(), 5);
  EXPECT_EQ(StateDict::loadFile(*m, test::pytorchFiles() / "small_reference_legacy.pth").layout, "net");
  expectModuleEqualsFile(*m, "small_reference_legacy.pth", "net");

  auto bare = test::keyedModule(smallKeys(), 6);
  EXPECT_EQ(StateDict::loadFile(*bare, test::pytorchFiles() / "bare_state_dict.pth").layout, "bare");
  expectModuleEqualsFile(*bare, "bare_state_dict.pth", "");

  auto dp = test::keyedModule(smallKeys(), 7);
  const auto r = StateDict::loadFile(*dp, test::pytorchFiles() / "data_parallel.pth");
  EXPECT_TRUE(r.stripped_module_prefix);
  EXPECT_EQ(r.loaded.size(), smallKeys().size());
  expectModuleEqualsFile(*dp, "data_parallel.pth", "", "module.");
  expectModuleEqualsFile(*dp, "bare_state_dict.pth", "");
}

TEST(StateDictLoad, Float16AndFloat64FilesConvertLikeCopy) {
  auto m = test::keyedModule(smallKeys(), 8);
  const auto r = StateDict::loadFile(*m, test::pytorchFiles() / "fp16_state_dict.pth");
  EXPECT_EQ(r.converted.size(), 18u);  // all but the 3 int64 counters
  EXPECT_EQ(r.converted.front(), "conv1_i.weight (float16 -> float32)");
  // Python's half().float() of the same tensors, bit for bit.
  expectModuleEqualsFile(*m, "fp16_state_dict.pth.float", "");
  const PyValue loaded = StateDict::of(*m);
  for (const auto& kv : loaded.asDict().items)
    if (kv.first.asString().find("num_batches_tracked") == std::string::npos) {
      EXPECT_EQ(kv.second.asTensor().scalar_type(), torch::kFloat32);
    }

  const auto r64 = StateDict::loadFile(*m, test::pytorchFiles() / "f64_state_dict.pth");
  EXPECT_EQ(r64.converted.size(), 18u);
  const PyValue f64 = CheckpointReader::read(test::pytorchFiles() / "f64_state_dict.pth").root;
  const at::Tensor w = StateDict::of(*m).at("conv1_i.weight").asTensor();
  EXPECT_TRUE(torch::equal(w, f64.at("conv1_i.weight").asTensor().to(torch::kFloat32)));
}

TEST(StateDictLoad, EveryProblemIsListedAndNothingIsCopied) {
  auto m = test::keyedModule(smallKeys(), 9);
  const at::Tensor before = StateDict::of(*m).at("bn1_i.weight").asTensor().clone();
  const std::string e = loadError(*m, "mismatch.pth");
  EXPECT_NE(e.find("mismatch.pth"), std::string::npos) << e;
  EXPECT_NE(e.find("1 missing: bn1_i.running_var [64]"), std::string::npos) << e;
  EXPECT_NE(e.find("1 unexpected: extra.weight [2, 2]"), std::string::npos) << e;
  EXPECT_NE(e.find("conv1_i.weight [64, 3, 5, 5] vs [64, 3, 7, 7]"), std::string::npos) << e;
  EXPECT_NE(e.find("not a tensor: bn1_i.bias (int)"), std::string::npos) << e;
  EXPECT_TRUE(torch::equal(before, StateDict::of(*m).at("bn1_i.weight").asTensor()));
}

TEST(StateDictLoad, NonFiniteWeightsAreNamedAndNothingIsCopied) {
  // A diverged run's checkpoint (NaN / inf weights) would give NaN descriptors that the place
  // database refuses much later; loading it is the error, naming the tensors.
  auto m = test::keyedModule(smallKeys(), 9);
  PyValue sd = StateDict::of(*m);
  const at::Tensor before = sd.at("bn1_i.weight").asTensor().clone();
  PyValue::Dict d = sd.asDict();
  for (auto& [k, v] : d.items) {
    if (k.asString() == "conv1_i.weight" || k.asString() == "bn1_i.running_var") {
      at::Tensor t = v.asTensor().clone();
      t.view(-1)[5] = k.asString() == "conv1_i.weight" ? NAN : INFINITY;
      v = PyValue::tensor(t);
    } else if (k.asString() == "bn1_i.weight") {
      v = PyValue::tensor(v.asTensor() + 1);
    }
  }
  auto target = test::keyedModule(smallKeys(), 9);
  try {
    StateDict::load(*target, PyValue::dict(d), "diverged.pth");
    FAIL() << "loaded non-finite weights";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("diverged.pth"), std::string::npos) << msg;
    EXPECT_NE(msg.find("2 not finite (NaN or inf): conv1_i.weight, bn1_i.running_var"), std::string::npos)
        << msg;
  }
  EXPECT_TRUE(torch::equal(before, StateDict::of(*target).at("bn1_i.weight").asTensor()));
}

TEST(StateDictLoad, NonStrictReportsMissingAndUnexpectedButNotShapes) {
  auto m = test::keyedModule(smallKeys(), 9);
  StateDict::LoadOptions o;
  o.strict = false;
  const std::string e = loadError(*m, "mismatch.pth", o);
  EXPECT_EQ(e.find("missing"), std::string::npos) << e;
  EXPECT_NE(e.find("mis-shaped"), std::string::npos) << e;
  auto ok = test::keyedModule(smallKeys(), 9);
  const auto r = StateDict::loadFile(*ok, test::pytorchFiles() / "reference.pth", o);
  EXPECT_EQ(r.loaded.size(), smallKeys().size());
  EXPECT_EQ(r.unexpected.size(), 573u - smallKeys().size());
  EXPECT_TRUE(r.missing.empty());
}

TEST(StateDictLoad, OldBatchNormCountersBecomeZeroAsInPyTorch) {
  auto m = test::keyedModule(smallKeys(), 10);
  const auto r = StateDict::loadFile(*m, test::pytorchFiles() / "no_counters.pth");
  EXPECT_EQ(r.defaulted,
            (std::vector<std::string>{"bn1_i.num_batches_tracked", "layer1_i.0.bn1.num_batches_tracked",
                                      "layer1_i.0.bn2.num_batches_tracked"}));
  EXPECT_EQ(StateDict::of(*m).at("bn1_i.num_batches_tracked").asTensor().item<std::int64_t>(), 0);
}

TEST(StateDictLoad, NoStateDictNamesTheTopLevelKeys) {
  auto m = test::keyedModule(smallKeys());
  const std::string e = loadError(*m, "adam.pth");  // an optimiser state_dict: no tensors at the top
  EXPECT_NE(e.find("no state dict found"), std::string::npos) << e;
  EXPECT_NE(e.find("'state', 'param_groups'"), std::string::npos) << e;
}

}  // namespace
}  // namespace lcpr
