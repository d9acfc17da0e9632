// A full disk while a checkpoint is written: the previous checkpoint stays intact and
// loadable, no temporary file is left, and the error names the file and says so.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/CheckpointWriter.hpp"
#include "core/Error.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/FileSizeLimit.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;

// {'epoch': epoch, 'net': {'w': n float32 values}}, the reference's layout in miniature.
PyValue checkpoint(std::int64_t epoch, std::int64_t n) {
  PyValue::Dict net;
  net.ordered = true;
  net.set("w", PyValue::tensor(torch::arange(n, torch::kFloat32)));
  PyValue::Dict root;
  root.set("epoch", PyValue::integer(epoch));
  root.set("net", PyValue::dict(std::move(net)));
  return PyValue::dict(std::move(root));
}

std::size_t filesIn(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

TEST(FullDisk, APreviousCheckpointSurvivesAFailedWrite) {
  test::TempDir dir;
  const fs::path path = dir / "last.pth";
  CheckpointWriter::write(path, checkpoint(3, 1000));  // about 4 KB of weights
  const std::vector<char> before = test::readBytes(path);
  {
    const test::FileSizeLimit full(64 * 1024);  // the next checkpoint (400 KB) does not fit
    test::expectError([&] { CheckpointWriter::write(path, checkpoint(4, 100000)); },
                      {path.string(), "write failed", "the previous file, if any, is intact"});
  }
  EXPECT_EQ(test::readBytes(path), before);
  EXPECT_EQ(filesIn(dir.path()), 1u) << "a temporary file was left behind";
  const CheckpointReader::Result r = CheckpointReader::read(path);
  EXPECT_EQ(r.root.find("epoch")->asInt(), 3);
  EXPECT_EQ(r.root.find("net")->find("w")->asTensor().numel(), 1000);
  // Space again: the next write replaces it.
  CheckpointWriter::write(path, checkpoint(4, 100000));
  EXPECT_EQ(CheckpointReader::read(path).root.find("epoch")->asInt(), 4);
}

TEST(FullDisk, AFailedFirstWriteLeavesNoFile) {
  test::TempDir dir;
  {
    const test::FileSizeLimit full(1024);
    test::expectError([&] { CheckpointWriter::write(dir / "first.pth", checkpoint(0, 10000)); },
                      {(dir / "first.pth").string(), "write failed"});
  }
  EXPECT_EQ(filesIn(dir.path()), 0u);
}

}  // namespace
}  // namespace lcpr
