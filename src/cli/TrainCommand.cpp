#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include "cli/Commands.hpp"
#include "cli/ImageSizeOption.hpp"
#include "cli/SignalHandling.hpp"
#include "core/Error.hpp"
#include "core/MachineLimits.hpp"
#include "train/DistributedContext.hpp"
#include "train/ProcessLauncher.hpp"
#include "train/SettingError.hpp"
#include "train/TrainConfigFile.hpp"
#include "train/Trainer.hpp"

namespace lcpr::cli {
namespace {

/// The command line, kept apart from the settings so that only the flags given override the
/// config file.
struct TrainArgs {
  std::string config, dataroot, splits, out, image_size, range_size, variant, pretrained, init, master_addr,
      backend, layout, train_precision;
  int epochs = 0, threads = 0, loader_threads = 0, checkpoint_every = 0, keep = 0, accumulate = 0,
      max_steps = 0;
  double checkpoint_minutes = 0;
  int nproc = 1, rank = 0, world_size = 1, master_port = 0;
  double lr = 0, margin = 0;
  std::uint64_t seed = 0;
  bool circular = false, init_scheduler = false, resume = false, strict = false, no_validate = false,
       validate_initial = false, channels_last = false, freeze_batchnorm = false, torch_adam = false,
       torch_attention = false;
  std::map<std::string, CLI::Option*> given;  ///< option name -> option (count() > 0 when given)

  bool has(const std::string& name) const { return given.at(name)->count() > 0; }
};

/// This process's own argument list (for the ranks of --nproc), without --nproc itself.
std::vector<std::string> ownArguments() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> args;
  std::string a;
  while (std::getline(in, a, '\0')) args.push_back(a);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--nproc") {
      ++i;
      continue;
    }
    if (args[i].rfind("--nproc=", 0) == 0) continue;
    out.push_back(args[i]);
  }
  return out;
}

/// The options that override a config key (SettingError's key names), for errors.
const std::map<std::string, std::string>& optionOfKey() {
  static const std::map<std::string, std::string> m = {{"dataroot", "--dataroot"},
                                                       {"splits", "--splits"},
                                                       {"out", "--out"},
                                                       {"epochs", "--epochs"},
                                                       {"lr", "--lr"},
                                                       {"margin", "--margin"},
                                                       {"image_size", "--image-size"},
                                                       {"range_size", "--range-size"},
                                                       {"variant", "--variant"},
                                                       {"pretrained", "--pretrained"},
                                                       {"init", "--init"},
                                                       {"seed", "--seed"},
                                                       {"threads", "--threads"},
                                                       {"loader_threads", "--loader-threads"},
                                                       {"checkpoint_every_steps", "--checkpoint-every"},
                                                       {"checkpoint_every_minutes", "--checkpoint-minutes"},
                                                       {"max_steps", "--max-steps"},
                                                       {"keep_checkpoints", "--keep-checkpoints"},
                                                       {"accumulate", "--accumulate"},
                                                       {"master_addr", "--master-addr"},
                                                       {"master_port", "--master-port"},
                                                       {"backend", "--backend"}};
  return m;
}

/// Settings and where the config file gave each (TrainConfigFile::Result::where).
struct ResolvedSettings {
  TrainSettings settings;
  std::map<std::string, std::string> config_where;
};

ResolvedSettings settingsOf(const TrainArgs& a) {
  ResolvedSettings resolved;
  TrainSettings& s = resolved.settings;
  if (!a.config.empty()) {
    const TrainConfigFile::Result r = TrainConfigFile::apply(a.config, s);
    resolved.config_where = r.where;
    if (!r.ignored.empty() && a.rank == 0) {
      std::cout << a.config << ": reference keys without effect here:";
      for (const auto& k : r.ignored) std::cout << " " << k;
      std::cout << "\n";
    }
  }
  if (a.has("--dataroot")) s.dataroot = a.dataroot;
  if (a.has("--splits")) s.splits = a.splits;
  if (a.has("--out")) s.out = a.out;
  if (a.has("--epochs")) s.epochs = a.epochs;
  if (a.has("--lr")) s.lr = a.lr;
  if (a.has("--margin")) s.mining.margin = a.margin;
  if (a.has("--image-size")) {
    const auto [h, w] = parseImageSize(a.image_size, "--image-size");
    s.resolution.image_height = h;
    s.resolution.image_width = w;
  }
  if (a.has("--range-size")) {
    const auto [h, w] = parseImageSize(a.range_size, "--range-size");
    s.resolution.range_height = h;
    s.resolution.range_width = w;
  }
  if (a.has("--variant")) s.model.variant = parseVariant(a.variant);
  if (a.has("--circular-padding")) s.model.circular_padding = true;
  if (a.has("--pretrained")) s.pretrained = a.pretrained;
  if (a.has("--init")) s.init = a.init;
  if (a.has("--init-scheduler")) s.init_scheduler = true;
  if (a.has("--seed")) s.seed = a.seed;
  if (a.has("--threads")) s.threads = a.threads;
  if (a.has("--loader-threads")) s.loader_threads = a.loader_threads;
  if (a.has("--checkpoint-every")) s.checkpoint_every_steps = a.checkpoint_every;
  if (a.has("--checkpoint-minutes")) s.checkpoint_every_minutes = a.checkpoint_minutes;
  if (a.has("--max-steps")) s.max_steps = a.max_steps;
  if (a.has("--keep-checkpoints")) s.keep_checkpoints = a.keep;
  if (a.has("--accumulate")) s.accumulate = a.accumulate;
  if (a.has("--channels-last")) {
    s.channels_last = true;
    s.measure_layout = false;
  }
  if (a.has("--layout")) {
    if (a.layout != "auto" && a.layout != "nchw" && a.layout != "channels-last" && a.layout != "measured")
      throw Error("--layout: expected auto, nchw, channels-last or measured, got '" + a.layout.substr(0, 40) +
                  "'");
    s.measure_layout = a.layout == "measured";
    s.channels_last = a.layout == "auto" || a.layout == "measured"
                          ? std::nullopt
                          : std::optional<bool>(a.layout == "channels-last");
  }
  if (a.has("--train-precision")) s.precision = parseTrainPrecision(a.train_precision);
  if (a.has("--torch-adam")) s.fused_adam = false;
  if (a.has("--torch-attention")) s.conv_attention = false;
  if (a.has("--freeze-batchnorm")) s.freeze_batchnorm = true;
  if (a.has("--no-validate")) s.validate = false;
  if (a.has("--strict")) s.strict = true;
  s.resume = a.resume;
  s.schedule_given.lr = a.has("--lr") || resolved.config_where.count("lr");
  s.schedule_given.step_size = resolved.config_where.count("step_size") > 0;
  s.schedule_given.gamma = resolved.config_where.count("gamma") > 0;
  s.distributed.rank = a.rank;
  s.distributed.world_size = a.world_size;
  if (a.has("--master-addr")) s.distributed.master_addr = a.master_addr;
  if (a.has("--master-port")) s.distributed.master_port = a.master_port;
  if (a.has("--backend")) s.distributed.backend = a.backend;
  return resolved;
}

/// TrainSettings::check(), its error saying where the value came from: the option given, or the
/// config file's line and key ("train.yaml:4: key 'lr': the learning rate must be > 0").
void checkSettings(const ResolvedSettings& r, const TrainArgs& a) {
  try {
    r.settings.check();
  } catch (const SettingError& e) {
    for (const std::string& key : e.keys()) {
      const auto option = optionOfKey().find(key);
      if (option != optionOfKey().end() && a.given.count(option->second) && a.has(option->second))
        throw Error(option->second + ": " + e.problem());
      const auto where = r.config_where.find(key);
      if (where != r.config_where.end()) throw Error(where->second + ": " + e.problem());
    }
    throw;
  }
}

void runTrain(const TrainArgs& a) {
  if (a.nproc > 1) {
    if (a.has("--rank") || a.has("--world-size"))
      throw Error("--nproc starts the ranks itself; it cannot be combined with --rank / --world-size");
    // Every rank is checked by its own settings; the launcher bounds how many start at all.
    ResolvedSettings resolved = settingsOf(a);
    resolved.settings.threads = 0;  // each rank gets its share below
    checkSettings(resolved, a);
    const TrainSettings& one = resolved.settings;
    const MachineLimits& machine = MachineLimits::current();
    checkCountLimit("--nproc", a.nproc, machine.maxProcesses(one.memoryBytes()),
                    "one process per core (" + std::to_string(machine.cores) + ") and about " +
                        bytesText(one.memoryBytes()) + " each within the " + bytesText(machine.memory_bytes) +
                        " this process may use");
    std::vector<std::string> args = ownArguments();
    if (!a.has("--threads")) {
      const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      args.insert(args.end(), {"--threads", std::to_string(std::max(1, cores / a.nproc))});
    }
    const int code =
        ProcessLauncher::run(args, a.nproc, a.has("--master-port") ? a.master_port : 0, std::cerr);
    if (code != 0) throw CLI::RuntimeError(code);
    return;
  }
  const ResolvedSettings resolved = settingsOf(a);
  checkSettings(resolved, a);
  const TrainSettings& settings = resolved.settings;
  const StopPoint stop_point;  // a signal stops after the current step, writing last.pth.tar
  DistributedContext dist(settings.distributed);
  Trainer trainer(settings, dist, std::cout, std::cerr);
  const TrainResult result = trainer.run(a.validate_initial);
  if (dist.isMain()) {
    if (result.initial_recall)
      std::cout << "validation Recall@1 before training: " << 100.0 * result.initial_recall->at(1) << "\n";
    if (result.final_recall)
      std::cout << "validation Recall@1 after epoch " << result.completed_epochs << ": "
                << 100.0 * result.final_recall->at(1) << "\n";
    if (result.stopped_early)
      std::cout << "stopped after --max-steps at epoch " << result.completed_epochs + 1
                << "; --resume continues\n";
    if (result.failed_frames)
      std::cout << result.failed_frames
                << " frame(s) could not be read and were skipped (see the warnings and "
                << (settings.out / "metrics.jsonl").string() << ")\n";
  }
  if (result.checkpoint_failed)
    throw Error::at(
        result.last_checkpoint.string(),
        "the final checkpoint could not be written (see the warning above); the previous one is intact");
}

}  // namespace

void addTrainCommand(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand(
      "train", "Train LCPR with the reference triplet protocol (config file + flags; README \"Training\")");
  auto opt = [&](const std::string& name, auto& target, const std::string& help) {
    a->given[name] = cmd->add_option(name, target, help);
    return a->given[name];
  };
  auto flag = [&](const std::string& name, bool& target, const std::string& help) {
    a->given[name] = cmd->add_flag(name, target, help);
    return a->given[name];
  };
  opt("--config", a->config, "YAML config (the reference's config.yaml keys, or ours)")
      ->check(CLI::ExistingFile);
  opt("--dataroot", a->dataroot, "nuScenes dataroot (holding v1.0-*/)");
  opt("--splits", a->splits, "splits file written by lcpr prepare");
  opt("--out", a->out, "output folder: checkpoints/, last.pth.tar, metrics.jsonl");
  opt("--epochs", a->epochs, "epochs to run (default 119: the reference's num_epochs 120)");
  opt("--lr", a->lr, "Adam learning rate of epoch 1 (default 1e-5)");
  opt("--margin", a->margin, "triplet margin (default 0.5)");
  opt("--image-size", a->image_size, "camera input HxW (default 256x704)");
  opt("--range-size", a->range_size, "range image hxw (default 32x1056; w = 6 * W / 4)");
  opt("--variant", a->variant, "lcpr, lcpr-i or lcpr-l");
  flag("--circular-padding", a->circular, "circular padding across the panorama (yaw-invariant)");
  opt("--pretrained", a->pretrained, "torchvision ResNet-18 state dict (.pth) for both branches");
  opt("--init", a->init, "start from this checkpoint's weights");
  flag("--init-scheduler", a->init_scheduler, "with --init: continue its epoch count and lr schedule");
  opt("--seed", a->seed, "seed of the weights, the query order and the negative draws (default 1)");
  opt("--threads", a->threads, "LibTorch threads per process (default: the cores, divided among --nproc)");
  opt("--loader-threads", a->loader_threads, "frame-loading threads (default 2)");
  opt("--checkpoint-every", a->checkpoint_every, "also write last.pth.tar every N steps");
  opt("--checkpoint-minutes", a->checkpoint_minutes,
      "also write last.pth.tar mid-epoch after this many minutes since the last one (default 10; 0: never)");
  opt("--max-steps", a->max_steps,
      "stop after this many optimiser steps, writing last.pth.tar (--resume goes on)");
  opt("--keep-checkpoints", a->keep, "epoch checkpoints to keep (default 0: all)");
  opt("--accumulate", a->accumulate, "queries per optimiser step on each process (default 1)");
  flag("--channels-last", a->channels_last, "the same as --layout channels-last");
  opt("--layout", a->layout,
      "maps and convolution weights in training: auto (this CPU's faster one: channels-last with AVX-512), "
      "nchw, channels-last, or measured (layout and attention products timed on this CPU before the first "
      "step, the fastest taken; cached per machine)");
  opt("--train-precision", a->train_precision,
      "fp32 (the reference's arithmetic, default), bf16 (autocast; needs AVX-512, fast with AVX512_BF16) or "
      "auto (bf16 where the CPU has AVX512_BF16)");
  flag("--torch-adam", a->torch_adam,
       "LibTorch's Adam instead of the one-pass Adam (same state, rounding only)");
  flag("--torch-attention", a->torch_attention,
       "the attention's products as LibTorch matrix products (the reference's) where this CPU's choice runs "
       "them as oneDNN convolutions (rounding only)");
  flag("--freeze-batchnorm", a->freeze_batchnorm,
       "BatchNorm in eval mode while training (running statistics fixed; the reference updates them)");
  flag("--no-validate", a->no_validate, "skip the validation after each epoch");
  flag("--validate-initial", a->validate_initial,
       "validate the weights before the first step, and keep them as checkpoints/LCPR_epoch_0.pth.tar");
  flag("--resume", a->resume, "continue <out>/last.pth.tar exactly");
  flag("--strict", a->strict, "stop at the first frame that cannot be read (default: report, skip)");
  opt("--nproc", a->nproc,
      "data-parallel processes on this machine (spawned; c10d Gloo; at most one per core, as memory allows)")
      ->check(CLI::Range(1, 1 << 20));
  opt("--rank", a->rank, "this process's rank (several machines)");
  opt("--world-size", a->world_size, "processes in the run (several machines)");
  opt("--master-addr", a->master_addr, "rank 0's host (default 127.0.0.1)");
  opt("--master-port", a->master_port, "rank 0's port (default 29500; --nproc: a free one)");
  opt("--backend", a->backend, "gloo (CPU) or nccl (builds with LibTorch CUDA only)");
  cmd->callback([a] { runTrain(*a); });
}

}  // namespace lcpr::cli
