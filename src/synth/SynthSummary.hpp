#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace lcpr::synth {

/// What one location of a generated dataset holds.
struct SynthLocationSummary {
  std::string name;
  std::string style;  ///< the city preset (downtown, garden, harbour)
  int logs = 0, scenes = 0, samples = 0;
  int night_logs = 0;
  int first_day = 0, last_day = 0;  ///< days after the location's first log
  std::string first_date, last_date;
  double route_length = 0.0;  ///< metres
  int buildings = 0, trees = 0, primitives = 0, parking_spaces = 0;
};

/// The outcome of a generation run.
struct SynthSummary {
  std::vector<SynthLocationSummary> locations;
  std::int64_t samples = 0;     ///< keyframes written
  std::int64_t files = 0;       ///< sensor files written (7 per sample)
  std::int64_t bytes = 0;       ///< bytes of sensor files
  double seconds = 0.0;         ///< wall time of the whole run
  double render_seconds = 0.0;  ///< wall time spent rendering and writing frames
  int threads = 0;
  double framesPerSecond() const { return render_seconds > 0.0 ? samples / render_seconds : 0.0; }
};

/// Progress of a running generation.
struct SynthProgress {
  std::int64_t done = 0, total = 0;  ///< frames (samples)
  double seconds = 0.0;              ///< since the run started
  std::string stage;                 ///< what is happening ("city synth-city-a", "frames", "tables")
};

}  // namespace lcpr::synth
