#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "model/LcprNet.hpp"
#include "model/StateDictEntry.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

struct ReferenceEntry {
  std::string key, shape, dtype;
};

std::vector<ReferenceEntry> referenceKeys() {
  std::ifstream in(test::sharedDir() / "parity" / "state_dict_keys.tsv");
  std::vector<ReferenceEntry> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    ReferenceEntry e;
    std::getline(ss, e.key, '\t');
    std::getline(ss, e.shape, '\t');
    std::getline(ss, e.dtype, '\t');
    out.push_back(e);
  }
  return out;
}

/// "[64, 3, 7, 7]" as state_dict_keys.tsv writes shapes.
std::string shapeText(const torch::Tensor& t) {
  std::string s = "[";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

std::string dtypeText(const torch::Tensor& t) {
  return t.scalar_type() == torch::kFloat32 ? "torch.float32"
         : t.scalar_type() == torch::kInt64 ? "torch.int64"
                                            : c10::toString(t.scalar_type());
}

TEST(StateDict, EqualsTheReferenceKeysShapesDtypesAndOrder) {
  LcprNet net;
  const auto ours = stateDictEntries(*net);
  const auto ref = referenceKeys();
  ASSERT_EQ(ref.size(), 573u);
  ASSERT_EQ(ours.size(), ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_EQ(ours[i].key, ref[i].key) << "entry " << i;
    EXPECT_EQ(shapeText(ours[i].value), ref[i].shape) << ref[i].key;
    EXPECT_EQ(dtypeText(ours[i].value), ref[i].dtype) << ref[i].key;
  }
}

TEST(StateDict, NamedParametersPlusNamedBuffersAreTheReferenceEntries) {
  LcprNet net;
  std::map<std::string, std::string> ref;
  for (const auto& e : referenceKeys()) ref[e.key] = e.shape;
  std::size_t seen = 0;
  for (const auto& p : net->named_parameters()) {
    ASSERT_TRUE(ref.count(p.key())) << p.key();
    EXPECT_EQ(shapeText(p.value()), ref[p.key()]) << p.key();
    ++seen;
  }
  for (const auto& b : net->named_buffers()) {
    ASSERT_TRUE(ref.count(b.key())) << b.key();
    EXPECT_EQ(shapeText(b.value()), ref[b.key()]) << b.key();
    ++seen;
  }
  EXPECT_EQ(seen, ref.size());
}

TEST(StateDict, ParameterCountIsTheReferences) {
  LcprNet net;
  EXPECT_EQ(parameterCount(*net), 31139651);
}

}  // namespace
}  // namespace lcpr
