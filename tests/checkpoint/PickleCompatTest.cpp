// Pickles that other PyTorch versions write (crafted here, since only 1.13 is installed): the
// 7-argument _rebuild_tensor_v2 of PyTorch 2.x, _rebuild_parameter_with_state, the 4-argument
// _rebuild_tensor of PyTorch < 1.0, protocol-0 text opcodes, Python 2 strings.
#include <gtest/gtest.h>

#include "CheckpointTestUtil.hpp"
#include "CraftedFiles.hpp"
#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/Unpickler.hpp"
#include "core/Error.hpp"

namespace lcpr {
namespace {

using namespace test::crafted;
using namespace std::string_literals;

const Bytes kStorage = [] {
  Bytes b;
  for (float f : {1.f, 2.f, 3.f, 4.f}) b.append(reinterpret_cast<const char*>(&f), 4);
  return b;
}();

PyValue loadZip(const Bytes& pickle) {
  const Bytes file = torchZip(kProto + pickle + ".", {{"0", kStorage}});
  return CheckpointReader::parse(reinterpret_cast<const std::uint8_t*>(file.data()), file.size(),
                                 "crafted.pth")
      .root;
}

// ('storage', torch.FloatStorage, '0', 'cpu', 4)
const Bytes kPid =
    "((" + unicode("storage") + "ctorch\nFloatStorage\n" + unicode("0") + unicode("cpu") + int1(4) + "tQ";

TEST(PickleCompat, RebuildTensorV2WithMetadataArgument) {
  const PyValue v =
      loadZip("ctorch._utils\n_rebuild_tensor_v2\n(" + kPid.substr(1) + int1(1) + int1(2) + "\x85" + int1(1) +
              "\x85" + "\x89" + "ccollections\nOrderedDict\n)R" + "}" + "tR");
  EXPECT_TRUE(torch::equal(v.asTensor(), torch::tensor({2.f, 3.f})));
}

TEST(PickleCompat, RebuildParameterWithStateDropsThePythonState) {
  const Bytes tensor = tensorPickle(int1(4), int1(0), int1(2) + int1(2) + "\x86", int1(1) + int1(2) + "\x86");
  const PyValue v = loadZip("ctorch._utils\n_rebuild_parameter_with_state\n(" + tensor + "\x88" +
                            "ccollections\nOrderedDict\n)R" + "}" + unicode("foo") + int1(1) + "s" + "tR");
  EXPECT_TRUE(v.asTensor().requires_grad());
  EXPECT_TRUE(torch::equal(v.asTensor().detach(), torch::tensor({{1.f, 3.f}, {2.f, 4.f}})));
}

TEST(PickleCompat, OldRebuildTensorWithFourArguments) {
  const PyValue v = loadZip("ctorch._utils\n_rebuild_tensor\n(" + kPid.substr(1) + int1(0) + int1(4) +
                            "\x85" + int1(1) + "\x85" + "tR");
  EXPECT_TRUE(torch::equal(v.asTensor(), torch::tensor({1.f, 2.f, 3.f, 4.f})));
  EXPECT_FALSE(v.asTensor().requires_grad());
}

TEST(PickleCompat, ProtocolZeroTextAndPython2Strings) {
  const Bytes p =
      "(lp0\nI42\naL-7L\naF0.25\naI01\naU\x03"
      "abcaT\x02\x00\x00\x00xya(dp1\nI1\nNsag0\n0."s;
  const PyValue v = Unpickler::load(reinterpret_cast<const std::uint8_t*>(p.data()), p.size(), "crafted.pkl",
                                    [](const Unpickler::StorageRef&) -> at::Tensor { throw Error("none"); });
  const auto& items = v.items();
  ASSERT_EQ(items.size(), 7u);
  EXPECT_EQ(items[0].asInt(), 42);
  EXPECT_EQ(items[1].asInt(), -7);
  EXPECT_EQ(items[2].asFloat(), 0.25);
  EXPECT_TRUE(items[3].asBool());
  EXPECT_EQ(items[4].asString(), "abc");
  EXPECT_EQ(items[5].asString(), "xy");
  ASSERT_TRUE(items[6].isDict());
  EXPECT_TRUE(items[6].asDict().find(PyValue::integer(1))->isNone());
}

}  // namespace
}  // namespace lcpr

namespace lcpr {
namespace {

// LibTorch's own writer wraps values in torch.jit._pickle calls (restore_type_tag, build_intlist).
TEST(PickleCompat, ReadsWhatTorchPickleSaveWrites) {
  c10::Dict<std::string, torch::Tensor> net;
  net.insert("w", torch::arange(6, torch::kFloat32).reshape({2, 3}));
  net.insert("n", torch::tensor(7, torch::kLong));
  c10::impl::GenericDict g(c10::StringType::get(), c10::AnyType::get());
  g.insert("net", net);
  g.insert("epoch", 3);
  g.insert("ints", std::vector<std::int64_t>{1, 2, 3});
  g.insert("lr", std::vector<double>{1e-5});
  const std::vector<char> bytes = torch::pickle_save(g);
  const PyValue v = CheckpointReader::parse(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(),
                                            "pickle_save.pt")
                        .root;
  EXPECT_EQ(v.at("epoch").asInt(), 3);
  EXPECT_EQ(v.at("ints").items().size(), 3u);
  EXPECT_EQ(v.at("ints").items()[2].asInt(), 3);
  EXPECT_EQ(v.at("lr").items()[0].asFloat(), 1e-5);
  EXPECT_TRUE(
      torch::equal(v.at("net").at("w").asTensor(), torch::arange(6, torch::kFloat32).reshape({2, 3})));
  EXPECT_EQ(v.at("net").at("n").asTensor().item<std::int64_t>(), 7);
}

}  // namespace
}  // namespace lcpr
