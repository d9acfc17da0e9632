// Writing and reading an LCPR checkpoint in the reference layout (the 573 entries of
// ../shared/parity/state_dict_keys.tsv, 124.7 MB): CheckpointWriter::serialize and
// CheckpointReader::parse, in memory (no disk). Python's torch.save / torch.load of the same dict
// to io.BytesIO is the comparison (command in BENCHMARKS.md). Then the same checkpoint written to a
// file in the system's temporary folder (with its fsync), serialised into a buffer first or streamed
// into the file (CheckpointWriter::write).
#include <benchmark/benchmark.h>
#include <torch/torch.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "GoogleBenchmarkMain.hpp"
#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/CheckpointWriter.hpp"
#include "checkpoint/ReferenceCheckpoint.hpp"
#include "data/FileBytes.hpp"

namespace {

lcpr::PyValue referenceCheckpoint() {
  const char* env = std::getenv("LCPR_SHARED_DIR");
  std::ifstream in(std::string(env && *env ? env : LCPR_DEFAULT_SHARED_DIR) + "/parity/state_dict_keys.tsv");
  if (!in) throw std::runtime_error("state_dict_keys.tsv not found (set LCPR_SHARED_DIR)");
  lcpr::PyValue::Dict net;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string key, shape, dtype;
    std::getline(f, key, '\t');
    std::getline(f, shape, '\t');
    std::getline(f, dtype, '\t');
    const auto dims = nlohmann::json::parse(shape).get<std::vector<std::int64_t>>();
    net.items.emplace_back(lcpr::PyValue::string(key),
                           lcpr::PyValue::tensor(dtype == "torch.int64" ? torch::zeros(dims, torch::kLong)
                                                                        : torch::randn(dims)));
  }
  lcpr::ReferenceCheckpoint ck;
  ck.epoch = 1;
  ck.net = lcpr::PyValue::dict(std::move(net));
  return ck.toValue();
}

void BM_WriteReferenceCheckpoint(benchmark::State& state) {
  const lcpr::PyValue ck = referenceCheckpoint();
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto out = lcpr::CheckpointWriter::serialize(ck);
    bytes = out.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_WriteReferenceCheckpoint)->Unit(benchmark::kMillisecond);

void BM_ReadReferenceCheckpoint(benchmark::State& state) {
  const auto file = lcpr::CheckpointWriter::serialize(referenceCheckpoint());
  for (auto _ : state) {
    auto r = lcpr::CheckpointReader::parse(file.data(), file.size(), "bench.pth");
    benchmark::DoNotOptimize(r.storages);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * file.size()));
}
BENCHMARK(BM_ReadReferenceCheckpoint)->Unit(benchmark::kMillisecond);

std::filesystem::path benchFile() {
  return std::filesystem::temp_directory_path() /
         ("lcpr_bench_checkpoint." + std::to_string(::getpid()) + ".pth");
}

void BM_WriteCheckpointFileBuffered(benchmark::State& state) {
  const lcpr::PyValue ck = referenceCheckpoint();
  const std::filesystem::path path = benchFile();
  for (auto _ : state) {
    const auto bytes = lcpr::CheckpointWriter::serialize(ck);
    lcpr::writeFileAtomic(path, bytes.data(), bytes.size());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * std::filesystem::file_size(path)));
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteCheckpointFileBuffered)->Unit(benchmark::kMillisecond);

void BM_WriteCheckpointFileStreamed(benchmark::State& state) {
  const lcpr::PyValue ck = referenceCheckpoint();
  const std::filesystem::path path = benchFile();
  for (auto _ : state) lcpr::CheckpointWriter::write(path, ck);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * std::filesystem::file_size(path)));
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteCheckpointFileStreamed)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return lcpr::bench::googleBenchmarkMain("bench_checkpoint_io", argc, argv);
}
