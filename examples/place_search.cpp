// place_search CHECKPOINT FRAMES.txt DATABASE.lcprdb [--image-size HxW] [--range-size HxW]
// FRAMES.txt has one frame a line: TOKEN X Y LIDAR.pcd.bin and the six camera JPEGs in camera order.
// Each frame is read into memory (the sweep's floats, the decoded images) and described from there,
// the descriptors go into a place database, which is saved, loaded back and searched with every
// frame: prints, as JSON, each frame's three nearest places.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <lcpr/lcpr.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "ExampleArgs.hpp"

namespace {

struct FrameFiles {
  lcpr::Place place;
  std::string lidar;
  lcpr::CameraFiles cameras;
};

std::vector<FrameFiles> readFrames(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw lcpr::Error(path + ": cannot be opened");
  std::vector<FrameFiles> frames;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    FrameFiles f;
    fields >> f.place.token >> f.place.x >> f.place.y >> f.lidar;
    for (std::string& c : f.cameras) fields >> c;
    if (!fields)
      throw lcpr::Error(path + ": line " + std::to_string(frames.size() + 1) +
                        ": expected TOKEN X Y LIDAR and 6 cameras");
    frames.push_back(f);
  }
  return frames;
}

}  // namespace

int main(int argc, char** argv) try {
  std::vector<std::string> args(argv + 1, argv + argc);
  const lcpr::ModelOptions options = example::modelOptions(args);
  if (args.size() != 3) {
    std::fprintf(
        stderr,
        "usage: place_search CHECKPOINT FRAMES.txt DATABASE.lcprdb [--image-size HxW] [--range-size HxW]\n");
    return 2;
  }
  lcpr::tuneAllocator();
  const lcpr::Model model(args[0], options);
  const std::vector<FrameFiles> frames = readFrames(args[1]);

  lcpr::Database built(model.descriptorSize());
  std::vector<float> queries;
  for (const FrameFiles& f : frames) {
    const std::vector<float> points = example::readSweep(f.lidar);
    // Decoded at the model's size here; images of any size may be given (they are resized).
    const std::vector<std::uint8_t> pixels =
        lcpr::cameraImages(f.cameras, options.image_height, options.image_width);
    lcpr::CameraImagesView images;
    const std::size_t per_camera = static_cast<std::size_t>(options.image_height) * options.image_width * 3;
    for (std::size_t i = 0; i < images.size(); ++i)
      images[i] = {pixels.data() + i * per_camera, options.image_height, options.image_width};
    const std::vector<float> d = model.describe(images, {points.data(), points.size() / 5});
    built.add(d, f.place);
    queries.insert(queries.end(), d.begin(), d.end());
  }
  built.save(args[2]);

  const lcpr::Database db = lcpr::Database::load(args[2]);
  const auto answers = db.search(queries.data(), frames.size(), 3);
  std::printf("{\"places\": %zu, \"queries\": [", db.size());
  for (std::size_t q = 0; q < answers.size(); ++q) {
    std::printf("%s\n  {\"token\": \"%s\", \"matches\": [", q ? "," : "", frames[q].place.token.c_str());
    for (std::size_t j = 0; j < answers[q].size(); ++j)
      std::printf("%s{\"token\": \"%s\", \"distance\": %.9g}", j ? ", " : "",
                  db.place(answers[q][j].id).token.c_str(), static_cast<double>(answers[q][j].distance));
    std::printf("]}");
  }
  std::printf("\n]}\n");
  return 0;
} catch (const lcpr::Error& e) {
  std::fprintf(stderr, "place_search: error: %s\n", e.what());
  return 1;
}
