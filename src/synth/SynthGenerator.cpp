#include "synth/SynthGenerator.hpp"

#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"
#include "data/JpegCodec.hpp"
#include "data/PcdBin.hpp"
#include "synth/CameraRenderer.hpp"
#include "synth/CityBuilder.hpp"
#include "synth/DrivePlanner.hpp"
#include "synth/EgoVehicle.hpp"
#include "synth/Hash.hpp"
#include "synth/LidarModel.hpp"
#include "synth/MapMask.hpp"
#include "synth/NuScenesTables.hpp"
#include "synth/Rigid.hpp"
#include "synth/SensorRig.hpp"
#include "synth/SynthNaming.hpp"

namespace lcpr::synth {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr const char* kMarker = "lcpr_synth.json";

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

nlohmann::ordered_json settingsJson(const SynthSettings& s) {
  nlohmann::ordered_json j;
  j["generator"] = "lcpr synth";
  j["version"] = s.version;
  j["seed"] = s.seed;
  nlohmann::ordered_json locs = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < s.locations.size(); ++i)
    locs.push_back({{"name", s.locations[i]}, {"role", i == 0 ? "train" : "test"}});
  j["locations"] = locs;
  j["logs_per_location"] = s.logs;
  j["scenes_per_log"] = s.scenes;
  j["frames_per_scene"] = s.frames;
  j["image_width"] = s.width;
  j["image_height"] = s.height;
  j["city_size_m"] = s.city_size;
  j["night_every"] = s.night_every;
  j["span_days"] = s.span_days;
  j["speed_min"] = s.speed_min;
  j["speed_max"] = s.speed_max;
  j["jpeg_quality"] = s.jpeg_quality;
  j["shadows"] = s.shadows;
  return j;
}

// Creates the dataroot's folders. Writes only into an empty (or new) folder, or over a dataset
// that lcpr synth wrote (its lcpr_synth.json says so) when --overwrite is given.
void prepareOutput(const SynthSettings& s) {
  const fs::path& out = s.out;
  std::error_code ec;
  if (fs::exists(out) && !fs::is_directory(out)) throw Error::at(out.string(), "exists and is not a folder");
  const bool ours = fs::exists(out / kMarker);
  if (fs::exists(out) && !fs::is_empty(out) && !ours)
    throw Error::at(out.string(), std::string("is not empty and has no ") + kMarker +
                                      ", so it was not written by lcpr synth; refusing to write into it");
  if (ours) {
    if (!s.overwrite)
      throw Error::at(out.string(),
                      "already holds a dataset; pass --overwrite to replace a dataset written by lcpr synth");
    std::string old_version = s.version;
    try {
      old_version = nlohmann::json::parse(readFileBytes(out / kMarker)).at("version").get<std::string>();
    } catch (const std::exception&) {
      // An unreadable marker of ours: the folders we write are removed below anyway.
    }
    for (const std::string& sub : {std::string("samples"), std::string("maps"), old_version, s.version})
      if (sub.find('/') == std::string::npos && !sub.empty()) fs::remove_all(out / sub, ec);
    if (ec) throw Error::at(out.string(), "cannot remove the old dataset: " + ec.message());
  }
  for (int c = 0; c < SynthNaming::kChannels; ++c)
    fs::create_directories(out / "samples" / std::string(SynthNaming::channel(c)), ec);
  fs::create_directories(out / "maps", ec);
  fs::create_directories(out / s.version, ec);
  if (ec || !fs::is_directory(out / s.version))
    throw Error::at(out.string(), "cannot create the dataset folders: " + ec.message());
  nlohmann::ordered_json marker = settingsJson(s);
  marker["status"] = "incomplete";
  writeFileAtomic(out / kMarker, marker.dump(2) + "\n");
}

Headlights headlightsFor(const Pose& ego) {
  const Mat3 r = ego.matrix();
  return {apply(ego, EgoVehicle::headlightLeft()), apply(ego, EgoVehicle::headlightRight()),
          rotate(r, Vec3{1.0, 0.0, -0.03}).normalized()};
}

std::uint64_t frameKey(const SynthPlan& plan, const SynthLog& log, int scene, int frame) {
  return hashOf(
      hashOf(plan.seed, static_cast<std::uint64_t>(log.location), static_cast<std::uint64_t>(log.index)),
      static_cast<std::uint64_t>(scene), static_cast<std::uint64_t>(frame));
}

// Runs f(job) for job in [0, count) on `threads` workers; rethrows the first error.
template <typename F>
void parallelFor(int count, int threads, F&& f) {
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      const int job = next.fetch_add(1);
      if (job >= count || failed) return;
      try {
        f(job);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  const int n = std::max(1, std::min(threads, count));
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

SynthGenerator::FrameData SynthGenerator::renderFrame(const World& world, const SynthPlan& plan,
                                                      const SynthLog& log, int scene, int frame) {
  const SynthFrame& fr = log.scenes[scene].frames[frame];
  const SensorRig rig = SensorRig::make(plan.width, plan.height, log.vehicle_seed);
  const Shader shader(world, log.lighting);
  const std::uint64_t key = frameKey(plan, log, scene, frame);
  FrameData data;
  for (int c = 0; c < static_cast<int>(kNumCameras); ++c) {
    const Pose& ego = fr.camera_ego[c];
    const Headlights lights = headlightsFor(ego);
    data.images[c] = CameraRenderer::render(world, shader, rig.cameras[c], ego, log.night ? &lights : nullptr,
                                            hashOf(key, static_cast<std::uint64_t>(c)));
  }
  const LidarModel lidar(rig.lidar, rig.lidar_to_ego);
  data.lidar = lidar.scan(world, shader.surfaces(), fr.ego, hashOf(key, SynthNaming::kLidar));
  return data;
}

namespace {

// Shared state of one run: the settings, the plan, counters and the progress callback.
class Run {
 public:
  Run(const SynthSettings& settings, const SynthPlan& plan, const SynthGenerator::ProgressFn& progress,
      Clock::time_point t0)
      : settings_(settings), plan_(plan), progress_(progress), t0_(t0) {
    threads_ = settings.threads > 0 ? settings.threads
                                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  }

  void report(const std::string& stage) {
    if (!progress_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    progress_({done_.load(), settings_.samples(), since(t0_), stage});
  }

  // The city, its map mask and every log's frames of one location.
  SynthLocationSummary location(int li) {
    const SynthLocation& loc = plan_.locations[li];
    report("city " + loc.name);
    const CityLayout city = CityBuilder::build(loc.style, loc.seed);
    MapMask::write(settings_.out / SynthNaming::mapFile(plan_.seed, li), city.network, loc.style.size);
    SynthLocationSummary ls;
    ls.name = loc.name;
    ls.style = loc.style.name;
    ls.route_length = loc.route_length;
    ls.buildings = city.buildings;
    ls.trees = city.trees;
    ls.primitives = static_cast<int>(city.primitives.size());
    ls.parking_spaces = static_cast<int>(city.parking.size());
    for (const SynthLog& log : loc.logs) {
      renderLog(city, log);
      ++ls.logs;
      ls.scenes += static_cast<int>(log.scenes.size());
      ls.samples += settings_.scenes * settings_.frames;
      ls.night_logs += log.night ? 1 : 0;
    }
    ls.first_day = loc.logs.front().day;
    ls.last_day = loc.logs.back().day;
    ls.first_date = loc.logs.front().date;
    ls.last_date = loc.logs.back().date;
    return ls;
  }

  std::int64_t done() const { return done_.load(); }
  std::int64_t bytes() const { return bytes_.load(); }
  double renderSeconds() const { return render_seconds_; }
  int threads() const { return threads_; }

 private:
  // All frames of one log, in parallel, on that day's world.
  void renderLog(const CityLayout& city, const SynthLog& log) {
    const std::unique_ptr<World> world = CityBuilder::world(city, log.index);
    const int per_scene = settings_.frames;
    const Clock::time_point r0 = Clock::now();
    parallelFor(settings_.scenes * per_scene, threads_, [&](int job) {
      const int q = job / per_scene, f = job % per_scene;
      bytes_ += writeFrame(log, q, f, SynthGenerator::renderFrame(*world, plan_, log, q, f));
      ++done_;
      report("frames");
    });
    render_seconds_ += since(r0);
  }

  // Writes a frame's six JPEGs and its sweep; returns the bytes written.
  std::int64_t writeFrame(const SynthLog& log, int q, int f, const SynthGenerator::FrameData& data) const {
    const SynthFrame& fr = log.scenes[q].frames[f];
    std::int64_t written = 0;
    for (int c = 0; c < static_cast<int>(kNumCameras); ++c) {
      const auto jpeg = JpegCodec::encode(data.images[c], settings_.jpeg_quality);
      writeFileAtomic(settings_.out / SynthNaming::sampleFile(log.logfile, c, fr.camera_timestamps[c]),
                      jpeg.data(), jpeg.size());
      written += static_cast<std::int64_t>(jpeg.size());
    }
    const auto pcd = PcdBin::serialize(data.lidar);
    writeFileAtomic(settings_.out / SynthNaming::sampleFile(log.logfile, SynthNaming::kLidar, fr.timestamp),
                    pcd.data(), pcd.size());
    return written + static_cast<std::int64_t>(pcd.size());
  }

  const SynthSettings& settings_;
  const SynthPlan& plan_;
  const SynthGenerator::ProgressFn& progress_;
  Clock::time_point t0_;
  int threads_ = 1;
  std::mutex mutex_;
  std::atomic<std::int64_t> done_{0}, bytes_{0};
  double render_seconds_ = 0.0;
};

// lcpr_synth.json once the run is complete: the settings and what each location holds.
std::string completeMarker(const SynthSettings& settings, const SynthSummary& summary) {
  nlohmann::ordered_json marker = settingsJson(settings);
  marker["status"] = "complete";
  nlohmann::ordered_json locs = nlohmann::ordered_json::array();
  for (const SynthLocationSummary& l : summary.locations)
    locs.push_back({{"name", l.name},
                    {"style", l.style},
                    {"logs", l.logs},
                    {"scenes", l.scenes},
                    {"samples", l.samples},
                    {"night_logs", l.night_logs},
                    {"first_date", l.first_date},
                    {"last_date", l.last_date},
                    {"route_length_m", l.route_length},
                    {"buildings", l.buildings},
                    {"trees", l.trees}});
  marker["summary"] = locs;
  return marker.dump(2) + "\n";
}

}  // namespace

SynthSummary SynthGenerator::run(const SynthSettings& settings, const ProgressFn& progress) {
  const Clock::time_point t0 = Clock::now();
  settings.validate();
  const SynthPlan plan = DrivePlanner::plan(settings);
  prepareOutput(settings);
  Run run(settings, plan, progress, t0);
  SynthSummary summary;
  for (int li = 0; li < static_cast<int>(plan.locations.size()); ++li)
    summary.locations.push_back(run.location(li));
  run.report("tables");
  NuScenesTables::write(plan, settings.out, settings.version);
  summary.threads = run.threads();
  summary.samples = run.done();
  summary.files = summary.samples * SynthNaming::kChannels;
  summary.bytes = run.bytes();
  summary.render_seconds = run.renderSeconds();
  summary.seconds = since(t0);
  writeFileAtomic(settings.out / kMarker, completeMarker(settings, summary));
  return summary;
}

}  // namespace lcpr::synth
