// lcpr synth: a procedurally generated driving world written as a nuScenes v1.0 dataroot.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/Commands.hpp"
#include "cli/CountLimits.hpp"
#include "cli/ImageSizeOption.hpp"
#include "core/Error.hpp"
#include "core/MachineLimits.hpp"
#include "synth/SynthGenerator.hpp"

namespace lcpr::cli {
namespace {

struct SynthOptions {
  synth::SynthSettings settings;
  std::string image_size = "900x1600";
  std::string preset;
  bool quiet = false;
};

/// The settings of a named world, for every option not given on the command line.
/// bench (docs/LEARNING.md): a training city and a zero-shot city, 12 drives each over 160 days
/// (every third at night), 4 scenes of 36 keyframes a drive, 64x192 pixels a camera: 641
/// training, 125 validation and 375 test queries in the training city and 1194 test queries in
/// the other (seed 7).
void applyPreset(const std::string& preset, const CLI::App& cmd, SynthOptions& o) {
  if (preset.empty()) return;
  synth::SynthSettings& s = o.settings;
  const auto unset = [&](const char* option) { return cmd.count(option) == 0; };
  if (preset == "bench") {
    if (unset("--locations")) s.locations = {"synth-city-a", "synth-city-b"};
    if (unset("--logs")) s.logs = 12;
    if (unset("--scenes")) s.scenes = 4;
    if (unset("--frames")) s.frames = 36;
    if (unset("--image-size")) o.image_size = "64x192";
    if (unset("--city-size")) s.city_size = 800;
    if (unset("--night-every")) s.night_every = 3;
    if (unset("--span-days")) s.span_days = 160;
    return;
  }
  throw Error("--preset: unknown preset '" + preset + "' (bench)");
}

std::string megabytes(std::int64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MB", bytes / 1e6);
  return buf;
}

void printSummary(const synth::SynthSettings& s, const synth::SynthSummary& sum) {
  int logs = 0, scenes = 0;
  for (const auto& l : sum.locations) {
    logs += l.logs;
    scenes += l.scenes;
  }
  std::printf(
      "synth: wrote %s (%s): %zu locations, %d logs, %d scenes, %lld samples, %lld files, %s in %.1f s "
      "(%.2f frames/s with %d threads, images %dx%d)\n",
      s.out.string().c_str(), s.version.c_str(), sum.locations.size(), logs, scenes,
      static_cast<long long>(sum.samples), static_cast<long long>(sum.files), megabytes(sum.bytes).c_str(),
      sum.seconds, sum.framesPerSecond(), sum.threads, s.height, s.width);
  for (std::size_t i = 0; i < sum.locations.size(); ++i) {
    const auto& l = sum.locations[i];
    std::printf(
        "  %s (%s city, %s): %d logs (%d at night), %d scenes of %d frames, %d samples, days %d..%d "
        "(%s .. %s), route %.2f km, %d buildings, %d trees, %d parking spaces\n",
        l.name.c_str(), l.style.c_str(), i == 0 ? "train location" : "test location", l.logs, l.night_logs,
        l.scenes, s.frames, l.samples, l.first_day, l.last_day, l.first_date.c_str(), l.last_date.c_str(),
        l.route_length / 1000.0, l.buildings, l.trees, l.parking_spaces);
  }
  std::fflush(stdout);
}

}  // namespace

void addSynthCommand(CLI::App& app) {
  auto opt = std::make_shared<SynthOptions>();
  synth::SynthSettings& s = opt->settings;
  auto* cmd = app.add_subcommand(
      "synth",
      "Generate a synthetic driving world (streets, buildings, trees, parked cars; LiDAR + six cameras, "
      "day and night drives over months) as a nuScenes v1.0 dataroot");
  cmd->add_option("--out", s.out,
                  "Dataroot to write (the nuScenes layout: <version>/*.json, samples/, maps/)")
      ->required();
  cmd->add_option("--seed", s.seed, "Seed: the same seed gives the same bytes")->capture_default_str();
  cmd->add_option("--locations", s.locations,
                  "Comma-separated location (city) names; the first is the training location, the others "
                  "zero-shot test locations")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--logs", s.logs, "Logs (drives, each on another day) per location")->capture_default_str();
  cmd->add_option("--scenes", s.scenes, "Scenes per log")->capture_default_str();
  cmd->add_option("--frames", s.frames, "Keyframes (samples, 2 Hz) per scene")->capture_default_str();
  cmd->add_option("--image-size", opt->image_size, "Camera image size HxW (rows x columns)")
      ->capture_default_str();
  cmd->add_option("--threads", s.threads, "Worker threads (0: all cores)")
      ->check(threadCount(0))
      ->capture_default_str();
  cmd->add_option("--city-size", s.city_size, "Side of each square city, metres")->capture_default_str();
  cmd->add_option("--night-every", s.night_every, "Every n-th log of a location is driven at night (0: none)")
      ->capture_default_str();
  cmd->add_option("--span-days", s.span_days, "Days over which a location's logs are spread")
      ->capture_default_str();
  cmd->add_option("--speed-min", s.speed_min, "Slowest log speed, m/s")->capture_default_str();
  cmd->add_option("--speed-max", s.speed_max, "Fastest log speed, m/s")->capture_default_str();
  cmd->add_option("--jpeg-quality", s.jpeg_quality, "JPEG quality 1..100")->capture_default_str();
  cmd->add_option("--version", s.version, "Name of the table folder")->capture_default_str();
  cmd->add_flag("--shadows", s.shadows, "Cast sun shadows on day drives (slower)");
  cmd->add_flag("--overwrite", s.overwrite, "Replace a dataset that lcpr synth wrote before in --out");
  cmd->add_flag("--quiet", opt->quiet, "Print only the summary");
  cmd->add_option(
      "--preset", opt->preset,
      "bench: the place-recognition benchmark world (two cities, 12 drives each; with seed 7: 641 training, "
      "375 test and 1194 zero-shot queries; docs/LEARNING.md); options given beside it override it");
  cmd->callback([opt, cmd] {
    applyPreset(opt->preset, *cmd, *opt);
    synth::SynthSettings& st = opt->settings;
    std::tie(st.height, st.width) = parseImageSize(opt->image_size, "--image-size");
    st.validate();
    // Each worker renders one frame at a time: six images with their depth, normal and colour
    // buffers (about 64 bytes a pixel), and its JPEG encoding.
    const int workers = st.threads > 0 ? st.threads : MachineLimits::current().cores;
    checkMemoryFits(
        "--image-size " + opt->image_size + " --threads " + std::to_string(workers),
        static_cast<std::uint64_t>(workers) * 6 * static_cast<std::uint64_t>(st.height) * st.width * 64,
        "rendering");
    double last = -1.0;
    auto progress = [&](const synth::SynthProgress& p) {
      if (opt->quiet) return;
      const bool end = p.done == p.total && p.stage == "frames";
      if (p.stage == "frames" && !end && p.seconds - last < 2.0) return;
      last = p.seconds;
      if (p.stage != "frames") {
        std::printf("synth: %s (%.1f s)\n", p.stage.c_str(), p.seconds);
      } else {
        const double rate = p.seconds > 0 ? p.done / p.seconds : 0.0;
        const double eta = rate > 0 ? (p.total - p.done) / rate : 0.0;
        std::printf("synth: %lld/%lld frames (%.0f%%), %.2f frames/s, eta %.0f s\n",
                    static_cast<long long>(p.done), static_cast<long long>(p.total),
                    100.0 * p.done / std::max<std::int64_t>(p.total, 1), rate, eta);
      }
      std::fflush(stdout);
    };
    const synth::SynthSummary summary = synth::SynthGenerator::run(st, progress);
    printSummary(st, summary);
  });
}

}  // namespace lcpr::cli
