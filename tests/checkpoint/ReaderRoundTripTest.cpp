// Files written by Python's torch.save in every form, read by our reader: every node equal to
// what torch.load returns (containers, keys, ints, float bits, strings, bytes; tensors' dtype,
// shape, strides, offset, storage sharing and the CRC-32 of their bytes).
#include <gtest/gtest.h>

#include "CheckpointTestUtil.hpp"
#include "checkpoint/CheckpointReader.hpp"

namespace lcpr {
namespace {

class ReadsPyTorchFile : public ::testing::TestWithParam<std::string> {};

TEST_P(ReadsPyTorchFile, EveryNodeEqualsTorchLoad) {
  const std::string name = GetParam();
  const auto& files = test::pytorchManifest().at("files");
  ASSERT_TRUE(files.contains(name)) << name;
  const auto result = CheckpointReader::read(test::pytorchFiles() / name);
  const std::string diff = test::diffDescriptions(files.at(name), test::describe(result.root));
  EXPECT_EQ(diff, "") << name;
  const bool legacy = name.find("legacy") != std::string::npos;
  EXPECT_EQ(result.format, legacy ? CheckpointReader::Format::Legacy : CheckpointReader::Format::Zip);
}

std::string testName(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param.substr(0, info.param.find('.'));
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(AllForms, ReadsPyTorchFile,
                         ::testing::Values("reference.pth", "small_reference_legacy.pth",
                                           "small_reference_zip.pth", "bare_state_dict.pth",
                                           "data_parallel.pth", "fp16_state_dict.pth", "f64_state_dict.pth",
                                           "adam.pth", "dtypes.pth", "dtypes_legacy.pth", "one_entry.pth",
                                           "views.pth", "views_legacy.pth", "values.pth", "values_legacy.pth",
                                           "values_protocol4.pth", "views_protocol5.pth", "resnet18.pth",
                                           "resnet18_old.pth", "mismatch.pth", "no_counters.pth",
                                           "zip64.pth"),
                         testName);

TEST(CheckpointReader, ReferenceLayoutHasTheReferenceEntries) {
  const auto r = CheckpointReader::read(test::pytorchFiles() / "reference.pth");
  EXPECT_EQ(r.root.at("epoch").asInt(), 7);
  const PyValue& net = r.root.at("net");
  EXPECT_EQ(net.typeName(), "OrderedDict");
  EXPECT_EQ(net.asDict().size(), 573u);
  const PyValue* meta = net.asDict().attribute("_metadata");
  ASSERT_NE(meta, nullptr);
  EXPECT_EQ(meta->at("").at("version").asInt(), 1);
  EXPECT_EQ(r.root.at("scheduler").at("step_size").asInt(), 1);
  EXPECT_DOUBLE_EQ(r.root.at("scheduler").at("gamma").asFloat(), 0.5);
  EXPECT_EQ(r.storages, 573u);
  EXPECT_EQ(r.storage_bytes,
            124692884u);  // the 573 entries of state_dict_keys.tsv: float32 and 81 int64 counters
}

TEST(CheckpointReader, SharedStoragesStayShared) {
  const PyValue v = CheckpointReader::read(test::pytorchFiles() / "views.pth").root;
  const at::Tensor& base = v.at("base").asTensor();
  const at::Tensor& t = v.at("t").asTensor();
  EXPECT_EQ(base.data_ptr(), t.data_ptr());
  EXPECT_FALSE(t.is_contiguous());
  base.add_(1);  // one storage: a write through one view shows in the others
  EXPECT_EQ(v.at("slice").asTensor()[0][0].item<float>(), 7.0f);
}

TEST(CheckpointReader, ParametersKeepRequiresGrad) {
  const PyValue v = CheckpointReader::read(test::pytorchFiles() / "values.pth").root;
  EXPECT_TRUE(v.at("param").asTensor().requires_grad());
  EXPECT_FALSE(v.at("zero_d").asTensor().requires_grad());
  EXPECT_EQ(v.at("zero_d").asTensor().dim(), 0);
  EXPECT_EQ(v.at("size").typeName(), "tuple");
}

}  // namespace
}  // namespace lcpr
