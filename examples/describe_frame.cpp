// describe_frame CHECKPOINT LIDAR.pcd.bin CAM_FRONT.jpg CAM_FRONT_RIGHT.jpg CAM_BACK_RIGHT.jpg
//                CAM_BACK.jpg CAM_BACK_LEFT.jpg CAM_FRONT_LEFT.jpg [--image-size HxW] [--range-size HxW]
// Prints the frame's LCPR descriptor as a JSON array (every float32 exactly, 9 significant digits).
#include <cstdio>
#include <lcpr/lcpr.hpp>
#include <string>
#include <vector>

#include "ExampleArgs.hpp"

int main(int argc, char** argv) try {
  std::vector<std::string> args(argv + 1, argv + argc);
  const lcpr::ModelOptions options = example::modelOptions(args);
  if (args.size() != 2 + lcpr::kCameraCount) {
    std::fprintf(stderr,
                 "usage: describe_frame CHECKPOINT LIDAR CAM_FRONT ... CAM_FRONT_LEFT [--image-size HxW] "
                 "[--range-size HxW]\n");
    return 2;
  }
  lcpr::tuneAllocator();
  const lcpr::Model model(args[0], options);
  lcpr::CameraFiles cameras;
  for (std::size_t i = 0; i < cameras.size(); ++i) cameras[i] = args[2 + i];
  const std::vector<float> d = model.describeFiles(args[1], cameras);
  std::printf("{\"variant\": \"%s\", \"library\": \"%s\", \"descriptor\": [", model.variant().c_str(),
              lcpr_library_version());
  for (std::size_t i = 0; i < d.size(); ++i) std::printf("%s%.9g", i ? ", " : "", static_cast<double>(d[i]));
  std::printf("]}\n");
  return 0;
} catch (const lcpr::Error& e) {
  std::fprintf(stderr, "describe_frame: error: %s\n", e.what());
  return 1;
}
