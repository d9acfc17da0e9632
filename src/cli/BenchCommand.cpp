// lcpr bench runtime: the paper's runtime protocol (Section IV-F): 100 warm-up queries, then the
// mean time to make a query's descriptor and to retrieve its top-20 places from a database of the
// paper's size (9686, boston-seaport).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <iostream>

#include "cli/Commands.hpp"
#include "cli/ModelLoading.hpp"
#include "cli/ProgressPrinter.hpp"
#include "core/Error.hpp"
#include "core/MachineLimits.hpp"
#include "data/FileBytes.hpp"
#include "data/NuScenesDataset.hpp"
#include "eval/RuntimeBenchmark.hpp"
#include "retrieval/SyntheticDescriptors.hpp"
#include "synth/SynthGenerator.hpp"

namespace lcpr::cli {
namespace {

struct RuntimeOptions {
  ModelOptions model;
  std::string dataroot, database, out, keep;
  RuntimeSettings run;
  std::size_t database_size = 9686, frames = 12;
  bool quiet = false;
};

using Clock = std::chrono::steady_clock;

/// The query samples: a given dataroot's first `frames` samples, or a small synthetic dataset at
/// nuScenes' camera size (1600 x 900) generated into a temporary folder (or --keep).
std::vector<SampleRecord> querySamples(const RuntimeOptions& o, std::filesystem::path* generated) {
  std::filesystem::path root = o.dataroot;
  if (root.empty()) {
    root = o.keep.empty()
               ? std::filesystem::temp_directory_path() / ("lcpr-bench-runtime-" + std::to_string(::getpid()))
               : std::filesystem::path(o.keep);
    *generated = o.keep.empty() ? root : std::filesystem::path();
    synth::SynthSettings s;
    s.out = root;
    s.locations = {"synth-city-a"};
    s.logs = 1;
    s.scenes = 1;
    s.frames = static_cast<int>(o.frames);
    s.overwrite = std::filesystem::exists(root / "lcpr_synth.json");
    std::cerr << "  generating " << o.frames << " synthetic frames (1600 x 900 cameras) in " << root.string()
              << "\n";
    synth::SynthGenerator::run(s);
  }
  NuScenesOptions opts;
  opts.dataroot = root;
  NuScenesDataset dataset = NuScenesDataset::load(opts);
  if (dataset.samples.empty()) throw Error::at(root.string(), "holds no sample");
  if (dataset.samples.size() > o.frames) dataset.samples.resize(o.frames);
  return dataset.samples;
}

/// The database: a place database file, or unit descriptors around random places (exact search
/// costs the same whatever the values).
PlaceDatabase runtimeDatabase(const RuntimeOptions& o, const nlohmann::json& settings) {
  if (!o.database.empty()) return PlaceDatabase::load(o.database);
  SyntheticDescriptorSettings ds;
  ds.num_centres = std::max<std::size_t>(1, o.database_size / 4);
  const std::vector<float> d = SyntheticDescriptors(ds).draw(o.database_size, 1);
  std::vector<PlaceRecord> records(o.database_size);
  for (std::size_t i = 0; i < records.size(); ++i)
    records[i] = {"place-" + std::to_string(i), {double(i), 0.0}, 0};
  PlaceDatabase db(256, {}, settings);
  db.add(d.data(), records);
  return db;
}

void runRuntime(const RuntimeOptions& o) {
  pipelineSettings(o.model);  // the sizes and their memory, before anything is loaded
  if (o.database.empty())     // descriptors, the index's copy and the positions
    checkMemoryFits("--database-size " + std::to_string(o.database_size),
                    static_cast<std::uint64_t>(o.database_size) * 256 * sizeof(float) * 3,
                    "the synthetic database");
  const int threads = applyThreads(o.model.threads);
  if (o.model.checkpoints.size() > 1) throw Error("--checkpoint: give at most one");
  // The protocol describes one query at a time: the layout is measured at batch 1.
  LoadedModel m = o.model.checkpoints.empty()
                      ? randomModel(o.model.variants.empty() ? "" : o.model.variants[0],
                                    o.model.circular_padding, o.model.precision)
                      : loadModelOf(o.model, 1);
  if (o.model.checkpoints.empty()) applyLayout(m, o.model, 1);
  std::filesystem::path generated;
  const std::vector<SampleRecord> samples = querySamples(o, &generated);
  PlaceRecognizer recognizer(m.net, pipelineSettings(o.model),
                             runtimeDatabase(o, modelSettingsJson(m, o.model)));

  std::vector<PreparedFrame> frames;
  double prepare_ms = 0.0;
  for (const SampleRecord& s : samples) {
    const auto t0 = Clock::now();
    frames.push_back(recognizer.pipeline().preparer().prepare(s));
    prepare_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  prepare_ms /= static_cast<double>(frames.size());
  if (!generated.empty()) std::filesystem::remove_all(generated);

  ProgressPrinter printer(o.quiet);
  const auto t0 = Clock::now();
  const RuntimeResult r = measureRuntime(recognizer, frames, o.run, [&](std::size_t done, std::size_t total) {
    printer.update("queries", done, total, 0, std::chrono::duration<double>(Clock::now() - t0).count(),
                   "queries");
  });
  std::cout << "runtime protocol: " << r.warmup << " warm-up queries, then " << r.timed << " timed; "
            << variantName(m.net->config().variant) << " at " << o.model.image_size << " / "
            << o.model.range_size << ", " << threads << " threads, database of " << r.database_size
            << ", top " << r.k << "\n"
            << "  descriptor  " << fixed(r.describe_ms_mean, 2) << " ms mean (median "
            << fixed(r.describe_ms_median, 2) << ")\n  retrieval   " << fixed(r.search_ms_mean, 3)
            << " ms mean (median " << fixed(r.search_ms_median, 3) << ")\n  total       "
            << fixed(r.total_ms_mean, 2) << " ms   (paper, RTX 3080: 12.17 + 4.21 = 16.38 ms)\n"
            << "  loading, decoding, resizing and projecting a frame (not in the protocol's figure): "
            << fixed(prepare_ms, 1) << " ms mean over " << frames.size() << " frames\n";
  if (!o.out.empty()) {
    const nlohmann::json doc = {{"warmup", r.warmup},
                                {"timed", r.timed},
                                {"database_size", r.database_size},
                                {"k", r.k},
                                {"threads", threads},
                                {"model", modelSettingsJson(m, o.model)},
                                {"descriptor_ms_mean", r.describe_ms_mean},
                                {"descriptor_ms_median", r.describe_ms_median},
                                {"retrieval_ms_mean", r.search_ms_mean},
                                {"retrieval_ms_median", r.search_ms_median},
                                {"total_ms_mean", r.total_ms_mean},
                                {"prepare_ms_mean", prepare_ms},
                                {"frames", frames.size()}};
    writeFileAtomic(o.out, doc.dump(1) + "\n");
  }
}

}  // namespace

void addBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks of the whole system");
  bench->require_subcommand(1);
  auto o = std::make_shared<RuntimeOptions>();
  auto* cmd = bench->add_subcommand(
      "runtime", "The paper's runtime protocol: descriptor and top-20 retrieval time per query");
  addModelOptions(cmd, o->model, false, false);
  cmd->add_option("--dataroot", o->dataroot,
                  "query frames from this dataroot (default: a generated synthetic one)");
  cmd->add_option("--frames", o->frames, "distinct query frames, cycled through")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--keep", o->keep, "generate the synthetic frames into this folder and keep them");
  cmd->add_option("--warmup", o->run.warmup, "warm-up queries, not timed")->capture_default_str();
  cmd->add_option("--queries", o->run.timed, "timed queries after the warm-up")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  cmd->add_option("-k", o->run.k, "places retrieved per query")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--database", o->database,
                  "search this place database (lcpr index) instead of a synthetic one");
  cmd->add_option("--database-size", o->database_size,
                  "size of the synthetic database (the paper's boston-seaport: 9686)")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "write the numbers as JSON");
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->callback([o] { runRuntime(*o); });
}

}  // namespace lcpr::cli
