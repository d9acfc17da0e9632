// Our writer's files read by Python's torch.load (and load_state_dict, strictly), and by our
// reader: every node equal to what was written.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "CheckpointTestUtil.hpp"
#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/CheckpointWriter.hpp"
#include "checkpoint/ReferenceCheckpoint.hpp"
#include "checkpoint/StateDict.hpp"
#include "core/Error.hpp"

namespace lcpr {
namespace {

using nlohmann::json;

PyValue str(const std::string& s) {
  return PyValue::string(s);
}
PyValue num(std::int64_t v) {
  return PyValue::integer(v);
}

// StepLR(Adam(lr=1e-5), step_size=1, gamma=0.5).state_dict() after three epochs.
PyValue stepLrState() {
  PyValue::Dict d;
  d.set("step_size", num(1));
  d.set("gamma", PyValue::real(0.5));
  d.set("base_lrs", PyValue::list({PyValue::real(1e-5)}));
  d.set("last_epoch", num(3));
  d.set("verbose", PyValue::boolean(false));
  d.set("_step_count", num(4));
  d.set("_get_lr_called_within_step", PyValue::boolean(false));
  d.set("_last_lr", PyValue::list({PyValue::real(1.25e-6)}));
  return PyValue::dict(std::move(d));
}

json pythonWalk(const std::filesystem::path& file) {
  test::TempDir dir;
  const auto r = test::runCheckpointTool({"walk", file.string(), (dir / "out.json").string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return json::parse(test::readText(dir / "out.json"));
}

TEST(CheckpointWriter, ReferenceLayoutLoadsStrictlyInPyTorch) {
  test::TempDir dir;
  const auto rows = test::lcprKeys();
  auto net = test::keyedModule(rows, 11);
  ReferenceCheckpoint ck;
  ck.epoch = 3;
  ck.net = StateDict::of(*net);
  ck.scheduler = stepLrState();
  ck.write(dir / "lcpr.pth");

  const auto r = test::runCheckpointTool({"load-strict", (dir / "lcpr.pth").string(),
                                          (test::sharedDir() / "parity/state_dict_keys.tsv").string(),
                                          (dir / "out.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json out = json::parse(test::readText(dir / "out.json"));
  EXPECT_EQ(out.at("epoch"), 3);
  EXPECT_EQ(out.at("keys"), 573);
  EXPECT_EQ(out.at("last_epoch"), 3);
  EXPECT_EQ(test::diffDescriptions(test::describe(ck.toValue()), out.at("describe")), "");
  // And ours reads it back.
  const ReferenceCheckpoint back = ReferenceCheckpoint::read(dir / "lcpr.pth");
  EXPECT_EQ(back.epoch, 3);
  EXPECT_EQ(test::diffDescriptions(test::describe(ck.net), test::describe(back.net)), "");
}

// Everything a training state holds: all dtypes, views of one storage, non-contiguous and
// offset tensors, 0-d and empty tensors, the RNG state, int-keyed dicts, tuples, big ints, bytes,
// text, None, bools, special floats, an OrderedDict with _metadata.
PyValue everything() {
  const at::Tensor base = torch::arange(24, torch::kFloat32).reshape({4, 6});
  PyValue::Dict tensors;
  for (auto dtype : {torch::kFloat32, torch::kFloat64, torch::kFloat16, torch::kBFloat16, torch::kInt64,
                     torch::kInt32, torch::kInt16, torch::kInt8, torch::kUInt8, torch::kBool})
    tensors.set(std::string(c10::toString(dtype)),
                PyValue::tensor((torch::arange(-3, 9) * 37).to(dtype).reshape({3, 4})));
  tensors.set("base", PyValue::tensor(base));
  tensors.set("t", PyValue::tensor(base.t()));
  tensors.set("slice", PyValue::tensor(base.slice(0, 1).slice(1, 0, 6, 2)));
  tensors.set("elem", PyValue::tensor(base[3][5]));
  tensors.set("zero_d", PyValue::tensor(torch::tensor(2.5)));
  tensors.set("empty", PyValue::tensor(torch::empty({0, 3})));
  tensors.set("rng", PyValue::tensor(at::detail::getDefaultCPUGenerator().get_state()));
  tensors.set("grad", PyValue::tensor(torch::ones({2}).requires_grad_(true)));
  const double inf = std::numeric_limits<double>::infinity();
  tensors.set("special", PyValue::tensor(torch::tensor({0.0, -0.0, inf, -inf, std::nan(""), 1e-40})));

  PyValue::Dict state;  // an Adam state_dict()['state']: int keys
  for (int i = 0; i < 3; ++i) {
    PyValue::Dict s;
    s.set("step", PyValue::tensor(torch::tensor(5.0)));
    s.set("exp_avg", PyValue::tensor(torch::randn({4})));
    state.set(num(i), PyValue::dict(std::move(s)));
  }
  PyValue::Dict meta;
  meta.ordered = true;
  PyValue::Dict v1;
  v1.set("version", num(1));
  meta.set("", PyValue::dict(v1));
  PyValue::Dict od;
  od.ordered = true;
  od.set("w", PyValue::tensor(torch::ones({2, 2})));
  od.attributes.emplace_back("_metadata", PyValue::dict(meta));

  PyValue::Dict root;
  root.set("tensors", PyValue::dict(std::move(tensors)));
  root.set("state", PyValue::dict(std::move(state)));
  root.set("param_groups",
           PyValue::list({PyValue::tuple({PyValue::real(0.9), PyValue::real(0.999)}), PyValue::none()}));
  root.set("ints", PyValue::list({num(0), num(255), num(256), num(65535), num(65536), num(-1), num(INT32_MIN),
                                  num(std::int64_t{1} << 31), num(INT64_MAX), num(INT64_MIN)}));
  root.set("big", PyValue::bigInt(std::string("\x00\x00\x00\x00\x00\x00\x00\x00\x01", 9)));  // 2**64
  root.set("floats", PyValue::list({PyValue::real(0.1), PyValue::real(-0.0), PyValue::real(INFINITY),
                                    PyValue::real(NAN), PyValue::real(5e-324)}));
  root.set("text", PyValue::list({str(""), str("ünïcödé ✓"), str("a\nb")}));
  root.set("bytes", PyValue::list({PyValue::bytes(""), PyValue::bytes(std::string("\x00\x7f\x80\xff", 4))}));
  root.set("flags", PyValue::tuple({PyValue::boolean(true), PyValue::boolean(false), PyValue::none()}));
  root.set("empty", PyValue::tuple({}));
  root.set("ordered", PyValue::dict(std::move(od)));
  std::vector<PyValue> many;  // more than one APPENDS batch
  for (int i = 0; i < 2500; ++i) many.push_back(num(i * 7));
  root.set("many", PyValue::list(std::move(many)));
  return PyValue::dict(std::move(root));
}

TEST(CheckpointWriter, AnyValueTreeRoundTripsThroughPyTorch) {
  test::TempDir dir;
  const PyValue v = everything();
  CheckpointWriter::write(dir / "all.pth", v);
  const json expected = test::describe(v);
  EXPECT_EQ(test::diffDescriptions(expected, pythonWalk(dir / "all.pth")), "");
  EXPECT_EQ(test::diffDescriptions(expected, test::describe(CheckpointReader::read(dir / "all.pth").root)),
            "");
}

TEST(CheckpointWriter, StreamedFilesHoldTheSerializedBytes) {
  test::TempDir dir;
  const PyValue v = everything();
  const std::vector<std::uint8_t> bytes = CheckpointWriter::serialize(v);
  std::vector<std::uint8_t> streamed;
  std::size_t pieces = 0;
  CheckpointWriter::serializeTo(v, [&](const void* data, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(data);
    streamed.insert(streamed.end(), b, b + n);
    ++pieces;
  });
  EXPECT_TRUE(streamed == bytes);
  EXPECT_GT(pieces, 2u);  // headers and records as they come, not one buffer
  const std::vector<std::filesystem::path> paths{dir / "epoch.pth", dir / "last.pth"};
  CheckpointWriter::write(paths, v);
  for (const auto& p : paths)
    EXPECT_TRUE(test::readBytes(p) == std::vector<char>(bytes.begin(), bytes.end())) << p;
}

TEST(CheckpointWriter, WritesTheStateDictInPyTorchOrder) {
  const auto rows = test::lcprKeys();
  auto net = test::keyedModule(rows);
  const PyValue sd = StateDict::of(*net);
  ASSERT_EQ(sd.asDict().size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    ASSERT_EQ(sd.asDict().items[i].first.asString(), rows[i].key) << i;
}

TEST(CheckpointWriter, RefusesTwoDtypesOnOneStorage) {
  test::TempDir dir;
  const at::Tensor a = torch::arange(4, torch::kFloat32);
  PyValue::Dict d;
  d.set("a", PyValue::tensor(a));
  d.set("b", PyValue::tensor(a.view(torch::kInt32)));
  try {
    CheckpointWriter::write(dir / "x.pth", PyValue::dict(d));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.pth"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("different dtypes"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x.pth"));
}

TEST(CheckpointWriter, ReplacesAnExistingFileAtomically) {
  test::TempDir dir;
  CheckpointWriter::write(dir / "c.pth", PyValue::integer(1));
  CheckpointWriter::write(dir / "c.pth", PyValue::integer(2));
  EXPECT_EQ(CheckpointReader::read(dir / "c.pth").root.asInt(), 2);
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);  // no temporary left behind
}

}  // namespace
}  // namespace lcpr

namespace lcpr {
namespace {

TEST(CheckpointWriter, RefusesTextPythonCouldNotLoad) {
  PyValue::Dict d;
  d.set("name", PyValue::string("\xff\xfe"));
  try {
    CheckpointWriter::serialize(PyValue::dict(d));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not valid UTF-8"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lcpr
