// `lcpr train` end to end on a small synthetic world at reduced resolution: a killed run resumes
// to the weights of one that never stopped; two data-parallel processes equal one process
// accumulating the same two queries; our checkpoint loads in PyTorch; an unreadable frame is
// reported, counted and skipped unless --strict; a measured layout is reported, cached and read
// back; bad inputs are one line.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <torch/torch.h>

#include <chrono>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "checkpoint/CheckpointReader.hpp"
#include "data/LayoutCache.hpp"
#include "eval/EvalSamples.hpp"
#include "support/TestEnv.hpp"
#include "train/TrainTestWorld.hpp"
#include "train/TrainingLayoutChoice.hpp"

namespace lcpr::test {
namespace {

namespace fs = std::filesystem;

/// The 'net' entry of a checkpoint: name -> tensor.
std::map<std::string, torch::Tensor> netOf(const fs::path& checkpoint) {
  const CheckpointReader::Result r = CheckpointReader::read(checkpoint);
  std::map<std::string, torch::Tensor> out;
  for (const auto& [k, v] : r.root.at("net").asDict().items) out[k.asString()] = v.asTensor();
  return out;
}

/// Adam's exp_avg of each parameter index in a checkpoint's 'optimizer' entry.
std::map<std::string, torch::Tensor> firstMomentsOf(const fs::path& checkpoint) {
  const CheckpointReader::Result r = CheckpointReader::read(checkpoint);
  std::map<std::string, torch::Tensor> out;
  for (const auto& [k, v] : r.root.at("optimizer").at("state").asDict().items)
    out[std::to_string(k.asInt())] = v.at("exp_avg").asTensor();
  return out;
}

bool isBuffer(const std::string& name) {
  for (const char* s : {"running_mean", "running_var", "num_batches_tracked"})
    if (name.size() >= std::strlen(s) &&
        name.compare(name.size() - std::strlen(s), std::string::npos, s) == 0)
      return true;
  return false;
}

/// The largest |a - b| over the entries (parameters only, or parameters and buffers).
double maxDifference(const std::map<std::string, torch::Tensor>& a,
                     const std::map<std::string, torch::Tensor>& b, bool with_buffers) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (const auto& [name, t] : a) {
    if (!with_buffers && isBuffer(name)) continue;
    const auto it = b.find(name);
    if (it == b.end()) {
      ADD_FAILURE() << name << " missing";
      continue;
    }
    worst =
        std::max(worst, (t.to(torch::kFloat64) - it->second.to(torch::kFloat64)).abs().max().item<double>());
  }
  return worst;
}

/// How far the weights moved from `a` to `b` (to show a comparison is not between untouched weights).
double movement(const std::map<std::string, torch::Tensor>& a,
                const std::map<std::string, torch::Tensor>& b) {
  return maxDifference(a, b, false);
}

/// " --config <dir>/few_negatives.yaml": two negatives per triplet instead of the reference's six
/// (nNeg), for the tests whose point is not the mining: a training step costs half as much.
std::string fewNegatives(const fs::path& dir) {
  writeText(dir / "few_negatives.yaml", "nNeg: 2\n");
  return " --config " + shellQuote((dir / "few_negatives.yaml").string());
}

std::size_t countOf(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

/// Waits until the run `pid` writing `metrics` has logged a step after its mid-epoch checkpoint of
/// epoch 2. False if it ended first or took more than 4 minutes.
bool waitForAStepAfterTheEpoch2Checkpoint(pid_t pid, const fs::path& metrics) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(4);
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;  // ended on its own
    const std::string text = fs::exists(metrics) ? readText(metrics) : "";
    const std::size_t at = text.find("\"epoch\":2,\"kind\":\"checkpoint\"");
    if (at != std::string::npos && text.find("\"kind\":\"step\"", at) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

/// Entries under `dir` (recursively) with ".tmp." in their name.
std::vector<std::string> temporaryFilesIn(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(e.path().string());
  return found;
}

/// One line "lcpr: error: ..." containing `what`, exit status 1.
void expectOneLineError(const CommandResult& r, const std::string& what) {
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << r.output;
  EXPECT_EQ(countOf(r.output, "\n"), 1u) << r.output;
  EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
}

TEST(TrainRun, SigkillOrSigtermMidEpochThenResumeEqualsAnUninterruptedRun) {
  const TrainWorld w = smallWorld();
  TempDir dir;
  // Two epochs (the negative cache, the schedule and the RNG cross an epoch boundary), a
  // checkpoint every 3 steps; validation off to keep it short.
  // Three queries per step (5 steps an epoch) keeps it short and covers --accumulate.
  const std::string common =
      "--epochs 2 --no-validate --checkpoint-every 3 --accumulate 3 --seed 3 --lr 1e-4" +
      fewNegatives(dir.path());
  const CommandResult full = runLcpr(trainArgs(w, dir / "full", common));
  ASSERT_EQ(full.exit_code, 0) << full.output;
  const auto a = netOf(dir / "full" / "last.pth.tar");
  const auto first = netOf(dir / "full" / "checkpoints" / "LCPR_epoch_1.pth.tar");
  // last.pth.tar holds the same bytes as the newest epoch file, in a file of its own: damaging
  // one cannot damage the other.
  const fs::path epoch2 = dir / "full" / "checkpoints" / "LCPR_epoch_2.pth.tar";
  EXPECT_TRUE(readBytes(dir / "full" / "last.pth.tar") == readBytes(epoch2));
  EXPECT_EQ(fs::hard_link_count(epoch2), 1u);
  EXPECT_EQ(fs::hard_link_count(dir / "full" / "last.pth.tar"), 1u);
  const std::string full_log = readText(dir / "full" / "metrics.jsonl");

  // The same run, killed (SIGKILL) in epoch 2 after the step that follows a mid-epoch checkpoint:
  // that step's work is lost and must be redone exactly.
  const fs::path log = dir / "killed.log";
  const pid_t pid = spawnLcpr(trainArgs(w, dir / "killed", common), log);
  ASSERT_GT(pid, 0);
  const fs::path metrics = dir / "killed" / "metrics.jsonl";
  ASSERT_TRUE(waitForAStepAfterTheEpoch2Checkpoint(pid, metrics)) << "not killed mid-epoch:\n"
                                                                  << readText(log);
  ::kill(pid, SIGKILL);
  ASSERT_EQ(waitForExit(pid, 60), 128 + SIGKILL);
  const std::string before = readText(metrics);
  const CommandResult resumed = runLcpr(trainArgs(w, dir / "killed", common + " --resume"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming"), std::string::npos) << resumed.output;

  const auto b = netOf(dir / "killed" / "last.pth.tar");
  const double diff = maxDifference(a, b, true);
  std::printf(
      "resumed vs uninterrupted: max |difference| %.3g over weights and buffers (epoch 1 -> 2 moved %.3g)\n",
      diff, movement(first, a));
  EXPECT_LE(diff, 1e-6);
  EXPECT_GT(movement(first, a), 1e-6);  // epoch 2 trained: the equality is not of untouched weights
  // The log of the resumed run reads as the uninterrupted one's: each step once.
  const std::string resumed_log = readText(metrics);
  EXPECT_EQ(countOf(resumed_log, "\"kind\":\"step\""), countOf(full_log, "\"kind\":\"step\""));
  EXPECT_EQ(countOf(resumed_log, "\"kind\":\"epoch\""), 2u);
  EXPECT_LT(countOf(before, "\"kind\":\"step\""), countOf(full_log, "\"kind\":\"step\""));

  // SIGTERM at the same point: the run finishes its step, writes last.pth.tar, says so in one
  // line and exits with 143; no temporary file is left, and --resume ends equal to the full run.
  const fs::path tlog = dir / "terminated.log";
  const pid_t tpid = spawnLcpr(trainArgs(w, dir / "terminated", common), tlog);
  ASSERT_GT(tpid, 0);
  ASSERT_TRUE(waitForAStepAfterTheEpoch2Checkpoint(tpid, dir / "terminated" / "metrics.jsonl"))
      << "not terminated mid-epoch:\n"
      << readText(tlog);
  ::kill(tpid, SIGTERM);
  EXPECT_EQ(waitForExit(tpid, 120), 128 + SIGTERM) << readText(tlog);
  const std::string tout = readText(tlog);
  EXPECT_NE(tout.find("lcpr: SIGTERM: training stopped in epoch 2 after step "), std::string::npos) << tout;
  EXPECT_NE(tout.find("last.pth.tar holds epoch 1 + "), std::string::npos) << tout;
  EXPECT_TRUE(temporaryFilesIn(dir / "terminated").empty());
  const CommandResult tresumed = runLcpr(trainArgs(w, dir / "terminated", common + " --resume"));
  ASSERT_EQ(tresumed.exit_code, 0) << tresumed.output;
  EXPECT_LE(maxDifference(a, netOf(dir / "terminated" / "last.pth.tar"), true), 1e-6);
  EXPECT_EQ(countOf(readText(dir / "terminated" / "metrics.jsonl"), "\"kind\":\"step\""),
            countOf(full_log, "\"kind\":\"step\""));
}

TEST(TrainRun, TwoProcessesEqualOneAccumulatingTheSameTwoQueries) {
  const TrainWorld w = smallWorld();
  TempDir dir;
  const std::string common = "--epochs 1 --no-validate --max-steps 1 --seed 4 --lr 1e-3";
  const CommandResult two = runLcpr(trainArgs(w, dir / "two", common + " --nproc 2"));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const CommandResult one = runLcpr(trainArgs(w, dir / "one", common + " --accumulate 2"));
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const auto a = netOf(dir / "two" / "last.pth.tar");
  const auto b = netOf(dir / "one" / "last.pth.tar");
  const double diff = maxDifference(a, b, false);
  // (BatchNorm running statistics differ by design: each rank updates them from its own batch
  // and rank 0's are kept, as DistributedDataParallel's broadcast_buffers.)
  // Adam's first step moves every weight by about lr whatever the gradient's size, so the
  // averaged gradients themselves are compared too, through Adam's first moment (0.1 g).
  const auto ga = firstMomentsOf(dir / "two" / "last.pth.tar");
  const auto gb = firstMomentsOf(dir / "one" / "last.pth.tar");
  const double gdiff = maxDifference(ga, gb, true);
  double gmax = 0.0;
  for (const auto& [k, t] : gb) gmax = std::max(gmax, t.abs().max().item<double>());
  std::printf(
      "world size 2 vs one process accumulating 2 queries: max |difference| of the weights %.3g, "
      "of the averaged gradients' first moments %.3g (largest moment %.3g)\n",
      diff, gdiff, gmax);
  EXPECT_LE(diff, 1e-5);
  EXPECT_LE(gdiff, 1e-5 * std::max(gmax, 1.0));
  EXPECT_GT(gmax, 1e-6);
  // Both stepped once over two queries.
  for (const fs::path& m : {dir / "two" / "metrics.jsonl", dir / "one" / "metrics.jsonl"}) {
    const std::string text = readText(m);
    EXPECT_EQ(countOf(text, "\"kind\":\"step\""), 1u) << text;
    EXPECT_NE(text.find("\"queries\":2.0"), std::string::npos) << text;
  }
}

/// The "run" line of a metrics log.
nlohmann::json runLineOf(const fs::path& metrics) {
  std::istringstream lines(readText(metrics));
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.value("kind", "") == "run") return j;
  }
  ADD_FAILURE() << "no run line in " << metrics;
  return {};
}

TEST(TrainRun, AMeasuredLayoutIsReportedCachedAndReadBack) {
  const TrainWorld w = smallWorld();
  TempDir dir;
  const std::string env = "LCPR_CACHE_DIR=" + shellQuote((dir / "cache").string()) + " ";
  const fs::path cache = dir / "cache" / "training-layouts.json";
  const std::string common = "--epochs 1 --no-validate --max-steps 1 --seed 4 --layout measured";
  // Two ranks: rank 0 times the candidates and sends its choice to rank 1.
  const CommandResult measured =
      run(env + shellQuote(lcprBinary().string()) + " " + trainArgs(w, dir / "two", common + " --nproc 2"));
  ASSERT_EQ(measured.exit_code, 0) << measured.output;
  EXPECT_NE(measured.output.find("training layout measured on this CPU: "), std::string::npos)
      << measured.output;
  EXPECT_NE(measured.output.find("; cached in " + cache.string()), std::string::npos) << measured.output;
  const nlohmann::json line = runLineOf(dir / "two" / "metrics.jsonl");
  ASSERT_TRUE(line.contains("training_layout_ms")) << line.dump();
  EXPECT_EQ(line["training_layout_ms"].size(), 4u) << line.dump();
  EXPECT_EQ(line["speedups_reason"].get<std::string>().rfind("the fastest layout measured on this CPU (", 0),
            0u)
      << line.dump();
  const LayoutCache file = LayoutCache::read(cache, TrainingLayoutChoice::cacheKind());
  ASSERT_EQ(file.entries.size(), 1u);
  const std::string key = file.entries.begin()->first;
  std::printf("%s -> %s\n", key.c_str(), file.entries.begin()->second.layout.c_str());
  const std::string chosen = file.entries.begin()->second.layout;
  EXPECT_EQ(line["speedups"].get<std::string>().find("channels-last") == 0,
            chosen.rfind("channels-last", 0) == 0)
      << line.dump();

  // A cache entry decides without timing: here one saying that the plain layout is the fastest
  // (the same key: one process at the ranks' thread count).
  LayoutCache forced;
  forced.entries[key] = {"nchw", {{"nchw", 1.0}, {"channels-last", 2.0}}};
  forced.write(cache);
  const CommandResult cached =
      run(env + shellQuote(lcprBinary().string()) + " " + trainArgs(w, dir / "one", common));
  ASSERT_EQ(cached.exit_code, 0) << cached.output;
  EXPECT_NE(
      cached.output.find("training layout measured earlier on this CPU: nchw (a step: channels-last 2 ms, "
                         "nchw 1 ms); from " +
                         cache.string()),
      std::string::npos)
      << cached.output;
  EXPECT_EQ(runLineOf(dir / "one" / "metrics.jsonl")["speedups"], "fused Adam");
  EXPECT_NE(cached.output.find("training step: fused Adam (the fastest layout measured on this CPU"),
            std::string::npos)
      << cached.output;
  // A corrupt cache is one line naming it, before any training.
  writeText(cache, "{\"format\": \"lcpr-layout-cache\", \"version\": 7}");
  const CommandResult corrupt =
      run(env + shellQuote(lcprBinary().string()) + " " + trainArgs(w, dir / "three", common));
  expectOneLineError(corrupt, cache.string() + ": layout cache version 7");
  EXPECT_FALSE(fs::exists(dir / "three" / "last.pth.tar"));
}

TEST(TrainRun, ResNetInitAndTheCheckpointLoadsInPyTorch) {
  const TrainWorld w = smallWorld();
  TempDir dir;
  // ImageNet initialisation from a torchvision .pth (here torchvision's own random ResNet-18:
  // nothing can be downloaded).
  const CommandResult made = runPython(
      "import sys, torch, torchvision\ntorch.manual_seed(0)\n"
      "torch.save(torchvision.models.resnet18().state_dict(), sys.argv[1])\n",
      {(dir / "resnet18.pth").string()});
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const CommandResult r = runLcpr(trainArgs(
      w, dir / "run",
      "--epochs 1 --no-validate --max-steps 1 --pretrained " + shellQuote((dir / "resnet18.pth").string())));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("image-branch and"), std::string::npos) << r.output;
  // A module with the reference's keys and shapes (parity/state_dict_keys.tsv), loaded strictly;
  // Adam and StepLR take their entries too.
  const char* script = R"PY(
import sys, torch
ck = torch.load(sys.argv[1], map_location="cpu")
assert isinstance(ck["epoch"], int), ck["epoch"]
class Holder(torch.nn.Module):
    pass
root = Holder()
for line in open(sys.argv[2]):
    name, shape, dtype = line.rstrip("\n").split("\t")
    shape = [int(x) for x in shape.strip("[]").split(",") if x.strip()]
    parts = name.split(".")
    m = root
    for p in parts[:-1]:
        if not hasattr(m, p):
            m.add_module(p, Holder())
        m = getattr(m, p)
    t = torch.zeros(shape, dtype=getattr(torch, dtype.replace("torch.", "")))
    if parts[-1] in ("running_mean", "running_var", "num_batches_tracked"):
        m.register_buffer(parts[-1], t)
    else:
        m.register_parameter(parts[-1], torch.nn.Parameter(t))
root.load_state_dict(ck["net"], strict=True)
opt = torch.optim.Adam(root.parameters(), lr=1e-5)
opt.load_state_dict(ck["optimizer"])
sched = torch.optim.lr_scheduler.StepLR(opt, step_size=1, gamma=0.5)
sched.load_state_dict(ck["scheduler"])
# Both branches started from the ResNet-18 (one Adam step of lr 1e-5 moves a weight by <= ~1e-5).
r = torch.load(sys.argv[3], map_location="cpu")
net = ck["net"]
for ours, theirs in [("conv1_i.weight", "conv1.weight"), ("layer1_i.0.conv1.weight", "layer1.0.conv1.weight"),
                     ("layer3_i.1.conv2.weight", "layer3.1.conv2.weight"), ("layer2_l.0.conv1.weight", "layer2.0.conv1.weight"),
                     ("layer4_l.1.bn2.bias", "layer4.1.bn2.bias")]:
    d = (net[ours] - r[theirs]).abs().max().item()
    assert d <= 2e-5, (ours, d)
n = sum(1 for _ in root.parameters())
assert 0 < len(opt.state) <= n, (len(opt.state), n)
print("ok", len(ck["net"]), "entries,", n, "parameters,", len(opt.state), "with Adam state, epoch", ck["epoch"])
)PY";
  const CommandResult py = runPython(
      script, {(dir / "run" / "last.pth.tar").string(),
               (sharedDir() / "parity" / "state_dict_keys.tsv").string(), (dir / "resnet18.pth").string()});
  EXPECT_EQ(py.exit_code, 0) << py.output;
  EXPECT_NE(py.output.find("ok 573 entries"), std::string::npos) << py.output;
  std::printf("%s", py.output.c_str());
}

TEST(TrainRun, AFailedCheckpointWriteLeavesThePreviousOneIntact) {
  const TrainWorld w = smallWorld();
  TempDir dir;
  const std::string common = "--epochs 1 --no-validate --seed 2";
  const CommandResult first = runLcpr(trainArgs(w, dir / "run", common + " --max-steps 1"));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const fs::path last = dir / "run" / "last.pth.tar";
  const std::vector<char> before = readBytes(last);
  // A "full disk": files may not grow beyond 20 MB (RLIMIT_FSIZE, SIGXFSZ ignored so that the
  // write fails with EFBIG instead), far less than a checkpoint; the metrics log still fits.
  const CommandResult full = run("trap '' XFSZ; ulimit -f 40000; " + shellQuote(lcprBinary().string()) + " " +
                                 trainArgs(w, dir / "run", common + " --max-steps 1 --resume"));
  EXPECT_EQ(full.exit_code, 1) << full.output;
  EXPECT_NE(full.output.find("not written"), std::string::npos) << full.output;
  EXPECT_NE(full.output.find("still holds epoch 0 + 1 steps, intact"), std::string::npos) << full.output;
  EXPECT_NE(full.output.find("lcpr: error: "), std::string::npos) << full.output;
  EXPECT_TRUE(readBytes(last) == before) << "last.pth.tar changed";
  // --resume continues the run's own schedule: another learning rate given is refused, not ignored.
  const CommandResult other_lr =
      runLcpr(trainArgs(w, dir / "run", common + " --max-steps 2 --resume --lr 1e-3"));
  expectOneLineError(other_lr, "continues a run with lr 1e-05, step_size 6, gamma 0.5; the lr 0.001 given");
  EXPECT_TRUE(readBytes(last) == before) << "last.pth.tar changed";
  for (const auto& e : fs::directory_iterator(dir / "run"))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left behind: " << e.path();
  std::printf("%s", full.output.substr(full.output.find("lcpr: warning")).c_str());
}

TEST(TrainRun, AnUnreadableFrameIsReportedCountedAndSkippedUnlessStrict) {
  const TrainWorld shared = smallWorld();
  TempDir dir;
  // A copy of the world (the shared one stays intact for the other tests) whose first training
  // query's sweep is 7 bytes: not whole points.
  const TrainWorld w{dir / "world", shared.splits};
  fs::copy(shared.dataroot, w.dataroot, fs::copy_options::recursive);
  const EvalSamples samples = EvalSamples::load(w.dataroot, w.splits, SplitRole::Train);
  ASSERT_FALSE(samples.queries.empty());
  const std::string token = samples.queries[0].token;
  const fs::path sweep = samples.queries[0].lidar.path;
  writeText(sweep, "1234567");

  const std::string common = "--epochs 1 --no-validate --accumulate 5 --seed 4" + fewNegatives(dir.path());
  const CommandResult r = runLcpr(trainArgs(w, dir / "skip", common));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("lcpr: warning: cache: frame " + token + " skipped: "), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(sweep.filename().string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 frame(s) could not be read and were skipped"), std::string::npos) << r.output;
  // Listed in the metrics log, and counted in the epoch's summary (and so in the checkpoint's history).
  std::size_t failures = 0;
  bool summary = false;
  std::istringstream lines(readText(dir / "skip" / "metrics.jsonl"));
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j["kind"] == "frame_failure") {
      ++failures;
      EXPECT_EQ(j["token"], token);
      EXPECT_EQ(j["phase"], "cache");
      EXPECT_NE(j["message"].get<std::string>().find(sweep.filename().string()), std::string::npos) << line;
    }
    if (j["kind"] == "epoch") {
      summary = true;
      EXPECT_EQ(j["failed_frames"], 1) << line;
      EXPECT_EQ(j["skipped_unreadable"], 1) << line;
      EXPECT_EQ(j["training_queries"], samples.queries.size()) << line;
    }
  }
  EXPECT_EQ(failures, 1u);
  EXPECT_TRUE(summary);
  EXPECT_TRUE(fs::exists(dir / "skip" / "last.pth.tar"));

  // --strict: the run stops at that frame, one error line naming the file, no checkpoint.
  const CommandResult strict = runLcpr(trainArgs(w, dir / "strict", common + " --strict"));
  EXPECT_EQ(strict.exit_code, 1) << strict.output;
  const std::vector<std::string> errors = errorLines(strict.output);
  EXPECT_EQ(errors.size(), 1u) << strict.output;
  for (const std::string& line : errors) EXPECT_NE(line.find(sweep.string()), std::string::npos) << line;
  EXPECT_FALSE(fs::exists(dir / "strict" / "last.pth.tar"));
}

TEST(TrainCli, BadInputsAreOneClearLine) {
  const TrainWorld w = smallWorld();
  TempDir dir;
  writeText(dir / "bad_key.yaml", "runner:\n  nNegz: 6\n");
  expectOneLineError(
      runLcpr(trainArgs(w, dir / "o1", "--config " + shellQuote((dir / "bad_key.yaml").string()))),
      "key 'nNegz': unknown key");
  writeText(dir / "bad_value.yaml", "lr: -1\n");
  expectOneLineError(
      runLcpr(trainArgs(w, dir / "o2", "--config " + shellQuote((dir / "bad_value.yaml").string()))),
      "learning rate");
  expectOneLineError(runLcpr("train --dataroot " + shellQuote((dir / "nowhere").string()) + " --splits " +
                             shellQuote(w.splits.string()) + " --out " + shellQuote((dir / "o3").string())),
                     "nowhere");
  expectOneLineError(runLcpr("train --splits " + shellQuote(w.splits.string()) + " --out " +
                             shellQuote((dir / "o4").string())),
                     "dataroot");
  // --resume of a corrupt checkpoint, and of none.
  fs::create_directories(dir / "o5");
  writeText(dir / "o5" / "last.pth.tar", "PK\x03\x04 this is not a checkpoint");
  expectOneLineError(runLcpr(trainArgs(w, dir / "o5", "--resume")), "last.pth.tar");
  expectOneLineError(runLcpr(trainArgs(w, dir / "o6", "--resume")), "nothing to resume");
  writeText(dir / "bad_size.yaml", "image_size: [32, 60]\n");
  expectOneLineError(runLcpr("train --dataroot " + shellQuote(w.dataroot.string()) + " --splits " +
                             shellQuote(w.splits.string()) + " --out " + shellQuote((dir / "o7").string()) +
                             " --config " + shellQuote((dir / "bad_size.yaml").string())),
                     "32");
}

TEST(TrainCli, ASettingOutOfRangeNamesTheConfigLineOrTheOptionThatSetIt) {
  const TrainWorld w = smallWorld();
  TempDir dir;
  const auto withConfig = [&](const std::string& name, const std::string& text,
                              const std::string& extra = "") {
    writeText(dir / name, text);
    return runLcpr(trainArgs(w, dir / "out", "--config " + shellQuote((dir / name).string()) + extra));
  };
  const std::string lr = (dir / "lr.yaml").string();
  expectOneLineError(withConfig("lr.yaml", "runner:\n  margin: 0.5\n  lr: -0.001\n"),
                     lr + ":3: key 'lr': the learning rate must be > 0");
  expectOneLineError(withConfig("epochs.yaml", "num_epochs: -5\n"),
                     (dir / "epochs.yaml").string() + ":1: key 'num_epochs': epochs must be >= 1");
  // (trainArgs gives --image-size, which would override the file's.)
  writeText(dir / "resize.yaml", "seed: 1\nresize: [32, 65]\n");
  expectOneLineError(runLcpr("train --dataroot " + shellQuote(w.dataroot.string()) + " --splits " +
                             shellQuote(w.splits.string()) + " --out " + shellQuote((dir / "out").string()) +
                             " --config " + shellQuote((dir / "resize.yaml").string())),
                     (dir / "resize.yaml").string() + ":2: key 'resize': image size 32x65");
  expectOneLineError(withConfig("radius.yaml", "nonTrivPosDistThres: 30\n"),
                     (dir / "radius.yaml").string() + ":1: key 'nonTrivPosDistThres': the negative radius");
  // The option given overrides the file, and is what the error names.
  expectOneLineError(withConfig("ok.yaml", "lr: 0.001\n", " --lr -1"), "--lr: the learning rate must be > 0");
  expectOneLineError(withConfig("ok.yaml", "lr: 0.001\n", " --max-steps -3"),
                     "--max-steps: max_steps must be >= 0");
  // A key twice, under two names, or in two sections: the later would silently win.
  expectOneLineError(
      withConfig("twice.yaml", "lr: 0.001\nmargin: 1\nlr: 0.01\n"),
      (dir / "twice.yaml").string() + ":3: key 'lr': given twice in one mapping (first at line 1)");
  expectOneLineError(withConfig("alias.yaml", "image_size: [32, 64]\nrunner:\n  resize: [64, 64]\n"),
                     (dir / "alias.yaml").string() + ":3: key 'resize': repeats ");
  EXPECT_FALSE(fs::exists(dir / "out" / "last.pth.tar"));
}

}  // namespace
}  // namespace lcpr::test
