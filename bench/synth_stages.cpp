// Stage timings (thread CPU time) of the synthetic world generator (lcpr synth): city layout, world index,
// one camera image, one LiDAR sweep, JPEG encoding, and rays per second. Single-threaded; the end-to-end
// frames per second (all threads, files written) come from `lcpr synth` itself (BENCHMARKS.md, "Synthetic
// world").
//   bench_synth_stages [HxW] [frames]
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "GuardedMain.hpp"
#include "data/JpegCodec.hpp"
#include "data/PcdBin.hpp"
#include "synth/CityBuilder.hpp"
#include "synth/DrivePlanner.hpp"
#include "synth/SynthGenerator.hpp"

using namespace lcpr;
using namespace lcpr::synth;

// CPU time of this thread, seconds: other processes on a shared machine do not inflate it.
static double cpuNow() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
struct Stamp {
  double cpu = cpuNow();
};
static double since(Stamp t) {
  return cpuNow() - t.cpu;
}

namespace {

int run(int argc, char** argv) {
  SynthSettings s;
  s.out = "/nonexistent";  // nothing is written
  s.locations = {"synth-city-a"};
  s.logs = 3;
  s.scenes = 2;
  s.frames = 10;
  if (argc > 1 && std::sscanf(argv[1], "%dx%d", &s.height, &s.width) != 2) {
    std::fprintf(stderr, "usage: bench_synth_stages [HxW] [frames]\n");
    return 2;
  }
  const int frames = argc > 2 ? std::atoi(argv[2]) : 3;
  auto t = Stamp{};
  const SynthPlan plan = DrivePlanner::plan(s);
  std::printf("plan            %8.3f s\n", since(t));
  t = Stamp{};
  const CityLayout city = CityBuilder::build(plan.locations[0].style, plan.locations[0].seed);
  std::printf("city layout     %8.3f s  (%d buildings, %zu primitives)\n", since(t), city.buildings,
              city.primitives.size());
  for (int li = 0; li < 3; ++li) {
    const SynthLog& log = plan.locations[0].logs[li];
    t = Stamp{};
    const auto world = CityBuilder::world(city, log.index);
    std::printf("world (log %d)   %8.3f s  (%s)\n", li, since(t), log.night ? "night" : "day");
    double render = 0.0, encode = 0.0;
    for (int f = 0; f < frames; ++f) {
      t = Stamp{};
      const auto data = SynthGenerator::renderFrame(*world, plan, log, 0, f % s.frames);
      render += since(t);
      t = Stamp{};
      for (const auto& img : data.images) JpegCodec::encode(img, 90);
      PcdBin::serialize(data.lidar);
      encode += since(t);
    }
    const double rays = 6.0 * s.width * s.height + 32.0 * 1084;
    const double frame = (render + encode) / frames;
    std::printf(
        "  render frame  %8.3f s  (%.2f M rays/s single-threaded)\n  encode        %8.3f s  (6 JPEG + "
        ".pcd.bin)\n"
        "  whole frame   %8.3f s  = %.2f frames/s on 2 free cores\n",
        render / frames, rays * frames / render / 1e6, encode / frames, frame, 2.0 / frame);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return lcpr::bench::guardedMain("bench_synth_stages", argc, argv, run);
}
