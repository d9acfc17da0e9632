// loop_closer CHECKPOINT FRAMES.txt THRESHOLD [--mount tx,ty,tz,qw,qx,qy,qz] [--image-size HxW]
//             [--range-size HxW]
// FRAMES.txt has one frame a line, in time order: TOKEN TIMESTAMP_US LIDAR.pcd.bin and the six
// camera JPEGs in camera order. Each frame goes to an lcpr::LoopCloser as it would come from a
// vehicle's drivers (sweep and decoded images in memory; places of the last 10 s not searched,
// candidates within THRESHOLD verified by registering the sweeps): prints, as JSON, every verified
// loop closure with its relative pose. --mount is the LiDAR's pose on the vehicle (nuScenes'
// calibrated_sensor), so that the 9 m radius is checked between the vehicles.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <lcpr/lcpr.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "ExampleArgs.hpp"

int main(int argc, char** argv) try {
  std::vector<std::string> args(argv + 1, argv + argc);
  const lcpr::ModelOptions options = example::modelOptions(args);
  lcpr::LoopCloserOptions loops;
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == "--mount") {
      std::istringstream values(args[i + 1]);
      std::vector<double> v;
      for (std::string x; std::getline(values, x, ',');) v.push_back(std::stod(x));
      if (v.size() != 7) throw lcpr::Error("--mount: expected tx,ty,tz,qw,qx,qy,qz");
      loops.lidar_translation = {v[0], v[1], v[2]};
      loops.lidar_rotation_wxyz = {v[3], v[4], v[5], v[6]};
      args.erase(args.begin() + static_cast<std::ptrdiff_t>(i),
                 args.begin() + static_cast<std::ptrdiff_t>(i) + 2);
      break;
    }
  if (args.size() != 3) {
    std::fprintf(
        stderr, "usage: loop_closer CHECKPOINT FRAMES.txt THRESHOLD [--image-size HxW] [--range-size HxW]\n");
    return 2;
  }
  lcpr::tuneAllocator();
  const lcpr::Model model(args[0], options);
  loops.threshold = std::stod(args[2]);
  loops.exclude_recent_s = 10.0;
  lcpr::LoopCloser closer(model, loops);
  std::ifstream in(args[1]);
  if (!in) throw lcpr::Error(args[1] + ": cannot be opened");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string token, lidar;
    std::int64_t timestamp = 0;
    lcpr::CameraFiles cameras;
    fields >> token >> timestamp >> lidar;
    for (std::string& c : cameras) fields >> c;
    if (!fields) throw lcpr::Error(args[1] + ": expected TOKEN TIMESTAMP_US LIDAR and 6 cameras a line");
    const std::vector<float> points = example::readSweep(lidar);
    const std::vector<std::uint8_t> pixels =
        lcpr::cameraImages(cameras, options.image_height, options.image_width);
    lcpr::CameraImagesView images;
    const std::size_t per_camera = static_cast<std::size_t>(options.image_height) * options.image_width * 3;
    for (std::size_t i = 0; i < images.size(); ++i)
      images[i] = {pixels.data() + i * per_camera, options.image_height, options.image_width};
    closer.addFrame(images, {points.data(), points.size() / 5}, timestamp, token);
  }
  std::printf("{\"frames\": %zu, \"closures\": [", closer.frames());
  for (std::size_t i = 0; i < closer.closures().size(); ++i) {
    const lcpr::LoopClosure& c = closer.closures()[i];
    std::printf(
        "%s\n  {\"id\": \"%s\", \"matched_id\": \"%s\", \"fitness\": %.9g, \"translation\": [%.9g, %.9g, "
        "%.9g]}",
        i ? "," : "", c.id.c_str(), c.matched_id.c_str(), c.fitness, c.translation[0], c.translation[1],
        c.translation[2]);
  }
  std::printf("\n]}\n");
  return 0;
} catch (const lcpr::Error& e) {
  std::fprintf(stderr, "loop_closer: error: %s\n", e.what());
  return 1;
} catch (const std::exception& e) {  // std::stod on a THRESHOLD that is not a number
  std::fprintf(stderr, "loop_closer: error: %s\n", e.what());
  return 1;
}
