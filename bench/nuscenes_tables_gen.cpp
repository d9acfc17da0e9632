// Writes a nuScenes v1.0 table folder of the size of the real v1.0-trainval (850 scenes, 34,149
// samples, 2.63 M sample_data rows, most of them non-key-frame sweeps, one ego_pose per
// sample_data) in the released layout (Python json.dump with indent=0: one field per line,
// 32-hex tokens, floats at full precision). For BENCHMARKS.md "nuScenes tables".
//
//   bench_nuscenes_tables_gen --out DIR [--scenes 850] [--version v1.0-trainval] [--seed 7]
//
// Per scene: 12 sensors (6 cameras, LIDAR_TOP, 5 radars), each with its own calibrated_sensor
// row; about 40 samples at 2 Hz; between key frames the lidar sweeps at 20 Hz, the cameras at
// 12 Hz and the radars at 13 Hz, as in the real data.
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "GuardedMain.hpp"

namespace {

namespace fs = std::filesystem;

struct Sensor {
  const char* channel;
  const char* modality;
  double hz;
};
const std::array<Sensor, 12> kSensors = {{{"CAM_FRONT", "camera", 12},
                                          {"CAM_FRONT_RIGHT", "camera", 12},
                                          {"CAM_BACK_RIGHT", "camera", 12},
                                          {"CAM_BACK", "camera", 12},
                                          {"CAM_BACK_LEFT", "camera", 12},
                                          {"CAM_FRONT_LEFT", "camera", 12},
                                          {"LIDAR_TOP", "lidar", 20},
                                          {"RADAR_FRONT", "radar", 13},
                                          {"RADAR_FRONT_LEFT", "radar", 13},
                                          {"RADAR_FRONT_RIGHT", "radar", 13},
                                          {"RADAR_BACK_LEFT", "radar", 13},
                                          {"RADAR_BACK_RIGHT", "radar", 13}}};
const std::array<const char*, 4> kLocations = {"boston-seaport", "singapore-onenorth", "singapore-queenstown",
                                               "singapore-hollandvillage"};

class Writer {
 public:
  explicit Writer(const fs::path& path) : f_(std::fopen(path.c_str(), "wb")), path_(path) {
    if (!f_) throw std::runtime_error("cannot write " + path.string());
    buf_ = "[\n";
  }
  ~Writer() {
    if (f_) std::fclose(f_);
  }
  void beginRow() {
    buf_ += rows_++ ? ",\n{\n" : "{\n";
    first_ = true;
  }
  void str(const char* k, const std::string& v) {
    key(k);
    buf_ += '"';
    buf_ += v;
    buf_ += '"';
  }
  void integer(const char* k, std::int64_t v) {
    key(k);
    buf_ += std::to_string(v);
  }
  void boolean(const char* k, bool v) {
    key(k);
    buf_ += v ? "true" : "false";
  }
  void numbers(const char* k, const double* v, int n) {
    key(k);
    buf_ += "[\n";
    for (int i = 0; i < n; ++i) {
      char tmp[32];
      std::snprintf(tmp, sizeof tmp, "%.17g", v[i]);
      buf_ += tmp;
      buf_ += i + 1 < n ? ",\n" : "\n";
    }
    buf_ += "]";
  }
  void raw(const char* k, const char* v) {
    key(k);
    buf_ += v;
  }
  void endRow() {
    buf_ += "\n}";
    if (buf_.size() > (1 << 20)) flush();
  }
  std::size_t rows() const { return rows_; }
  void close() {
    buf_ += "\n]";
    flush();
    std::fclose(f_);
    f_ = nullptr;
  }

 private:
  void key(const char* k) {
    if (!first_) buf_ += ",\n";
    first_ = false;
    buf_ += '"';
    buf_ += k;
    buf_ += "\": ";
  }
  void flush() {
    if (std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size())
      throw std::runtime_error("write failed: " + path_.string());
    buf_.clear();
  }
  std::FILE* f_;
  fs::path path_;
  std::string buf_;
  std::size_t rows_ = 0;
  bool first_ = true;
};

class Tokens {
 public:
  explicit Tokens(std::uint64_t seed) : rng_(seed) {}
  std::string next() {
    static const char* hex = "0123456789abcdef";
    std::string t(32, '0');
    std::uint64_t a = rng_(), b = rng_();
    for (int i = 0; i < 16; ++i) {
      t[i] = hex[(a >> (4 * i)) & 15];
      t[16 + i] = hex[(b >> (4 * i)) & 15];
    }
    return t;
  }
  std::mt19937_64& rng() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

struct Options {
  fs::path out;
  int scenes = 850;
  std::string version = "v1.0-trainval";
  std::uint64_t seed = 7;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--out")
      o.out = argv[i + 1];
    else if (a == "--scenes")
      o.scenes = std::atoi(argv[i + 1]);
    else if (a == "--version")
      o.version = argv[i + 1];
    else if (a == "--seed")
      o.seed = std::strtoull(argv[i + 1], nullptr, 10);
    else
      throw std::runtime_error("unknown option " + a);
  }
  if (o.out.empty() || o.scenes <= 0)
    throw std::runtime_error("usage: --out DIR [--scenes N] [--version V] [--seed S]");
  return o;
}

struct Generator {
  Options opt;
  Tokens tok{opt.seed};
  fs::path dir;
  Writer sensor, calib, log, scene, sample, sample_data, ego;
  std::array<std::string, 12> sensor_tokens;

  explicit Generator(const Options& o)
      : opt(o),
        dir(o.out / o.version),
        sensor(dir / "sensor.json"),
        calib(dir / "calibrated_sensor.json"),
        log(dir / "log.json"),
        scene(dir / "scene.json"),
        sample(dir / "sample.json"),
        sample_data(dir / "sample_data.json"),
        ego(dir / "ego_pose.json") {}

  void run() {
    for (std::size_t s = 0; s < kSensors.size(); ++s) {
      sensor_tokens[s] = tok.next();
      sensor.beginRow();
      sensor.str("token", sensor_tokens[s]);
      sensor.str("channel", kSensors[s].channel);
      sensor.str("modality", kSensors[s].modality);
      sensor.endRow();
    }
    const int n_logs = std::max(1, opt.scenes / 12);
    std::int64_t t = 1526915243000000;  // 2018-05-21
    for (int l = 0; l < n_logs; ++l) {
      const std::string log_token = tok.next();
      const char* location = l % 9 < 5 ? kLocations[0] : kLocations[1 + l % 3];  // ~55 % boston-seaport
      char logfile[64];
      std::snprintf(logfile, sizeof logfile, "n%03d-2018-%02d-%02d-11-22-45+0800", 8 + l % 8, 5 + l % 5,
                    1 + l % 28);
      log.beginRow();
      log.str("token", log_token);
      log.str("logfile", logfile);
      log.str("vehicle", std::string(logfile).substr(0, 4));
      log.str("date_captured", std::string(logfile + 5, 10));
      log.str("location", location);
      log.endRow();
      const int first = l * opt.scenes / n_logs, last = (l + 1) * opt.scenes / n_logs;
      for (int sc = first; sc < last; ++sc) writeScene(sc, log_token, logfile, t);
      t += 86400LL * 1000000 * 2;
    }
    for (Writer* w : {&sensor, &calib, &log, &scene, &sample, &sample_data, &ego}) w->close();
    std::printf("%s: %zu scenes, %zu samples, %zu sample_data, %zu ego_pose, %zu calibrated_sensor\n",
                dir.c_str(), scene.rows(), sample.rows(), sample_data.rows(), ego.rows(), calib.rows());
  }

  void writeScene(int index, const std::string& log_token, const char* logfile, std::int64_t& t) {
    std::array<std::string, 12> cs;
    for (std::size_t s = 0; s < kSensors.size(); ++s) {
      cs[s] = tok.next();
      calib.beginRow();
      calib.str("token", cs[s]);
      calib.str("sensor_token", sensor_tokens[s]);
      const double tr[3] = {1.70079118954 + 0.01 * s, 0.0159456324149, 1.51095763913};
      const double q[4] = {0.4998015430569128, -0.5030316162024876, 0.4997798114386805, -0.49737083824542755};
      calib.numbers("translation", tr, 3);
      calib.numbers("rotation", q, 4);
      if (std::string(kSensors[s].modality) == "camera") {
        calib.raw("camera_intrinsic",
                  "[\n[\n1266.417203046554,\n0.0,\n816.2670197447984\n],\n[\n0.0,\n1266.417203046554,\n491."
                  "50706579294757\n],\n[\n0.0,\n0.0,\n1.0\n]\n]");
      } else {
        calib.raw("camera_intrinsic", "[]");
      }
      calib.endRow();
    }
    const int n_samples = 39 + static_cast<int>(tok.rng()() % 3);
    std::vector<std::string> samples(n_samples);
    for (auto& s : samples) s = tok.next();
    const std::string scene_token = tok.next();
    scene.beginRow();
    scene.str("token", scene_token);
    scene.str("log_token", log_token);
    scene.integer("nbr_samples", n_samples);
    scene.str("first_sample_token", samples.front());
    scene.str("last_sample_token", samples.back());
    char name[32];
    std::snprintf(name, sizeof name, "scene-%04d", index + 1);
    scene.str("name", name);
    scene.str("description", "Generated scene, night, rain, parked cars, peds crossing");
    scene.endRow();

    double x = 300 + std::fmod(index * 37.0, 2000.0), y = 600 + std::fmod(index * 53.0, 1200.0),
           yaw = index * 0.7;
    const std::int64_t t0 = t;
    for (int i = 0; i < n_samples; ++i) {
      sample.beginRow();
      sample.str("token", samples[i]);
      sample.integer("timestamp", t0 + i * 500000);
      sample.str("prev", i ? samples[i - 1] : "");
      sample.str("next", i + 1 < n_samples ? samples[i + 1] : "");
      sample.str("scene_token", scene_token);
      sample.endRow();
    }
    // Each sensor's sample_data chain over the scene: key frames at the sample times, sweeps between.
    for (std::size_t s = 0; s < kSensors.size(); ++s) {
      const double period = 1e6 / kSensors[s].hz;
      std::vector<std::pair<std::int64_t, int>>
          frames;  // timestamp, sample index if key frame else -(nearest+1)
      for (int i = 0; i < n_samples; ++i) {
        const std::int64_t tk = t0 + i * 500000 + static_cast<std::int64_t>(s) * 7000;
        frames.push_back({tk, i});
        if (i + 1 < n_samples)
          for (double dt = period; dt < 500000 - period / 2; dt += period)
            frames.push_back({tk + static_cast<std::int64_t>(dt), -(i + (dt > 250000 ? 1 : 0)) - 1});
      }
      std::vector<std::string> tokens(frames.size());
      for (auto& tk : tokens) tk = tok.next();
      for (std::size_t f = 0; f < frames.size(); ++f) {
        const bool key = frames[f].second >= 0;
        const int si = key ? frames[f].second : -frames[f].second - 1;
        const double along = (frames[f].first - t0) * 1e-6 * 8.0;  // 8 m/s
        writeSampleData(tokens, f, samples[si], cs[s], frames[f].first, key, kSensors[s], logfile);
        const double p[3] = {x + along * std::cos(yaw), y + along * std::sin(yaw), 0.0};
        const double q[4] = {std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2)};
        ego.beginRow();
        ego.str("token", tokens[f]);
        ego.integer("timestamp", frames[f].first);
        ego.numbers("rotation", q, 4);
        ego.numbers("translation", p, 3);
        ego.endRow();
      }
    }
    t = t0 + n_samples * 500000 + 3600LL * 1000000;
  }

  void writeSampleData(const std::vector<std::string>& tokens, std::size_t f, const std::string& sample_token,
                       const std::string& cs, std::int64_t ts, bool key, const Sensor& sensor,
                       const char* logfile) {
    const bool cam = std::string(sensor.modality) == "camera";
    char file[200];
    std::snprintf(file, sizeof file, "%s/%s/%s__%s__%" PRId64 ".%s", key ? "samples" : "sweeps",
                  sensor.channel, logfile, sensor.channel, ts,
                  cam ? "jpg" : (std::string(sensor.modality) == "lidar" ? "pcd.bin" : "pcd"));
    sample_data.beginRow();
    sample_data.str("token", tokens[f]);
    sample_data.str("sample_token", sample_token);
    sample_data.str("ego_pose_token", tokens[f]);
    sample_data.str("calibrated_sensor_token", cs);
    sample_data.integer("timestamp", ts);
    sample_data.str("fileformat", cam ? "jpg" : "pcd");
    sample_data.boolean("is_key_frame", key);
    sample_data.integer("height", cam ? 900 : 0);
    sample_data.integer("width", cam ? 1600 : 0);
    sample_data.str("filename", file);
    sample_data.str("prev", f ? tokens[f - 1] : "");
    sample_data.str("next", f + 1 < tokens.size() ? tokens[f + 1] : "");
    sample_data.endRow();
  }
};

int run(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    fs::create_directories(o.out / o.version);
    Generator g(o);
    g.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_nuscenes_tables_gen: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return lcpr::bench::guardedMain("bench_nuscenes_tables_gen", argc, argv, run);
}
