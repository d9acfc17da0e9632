#pragma once
// What the examples share: "--image-size HxW" and "--range-size HxW" into lcpr::ModelOptions, and
// reading a .pcd.bin sweep.
#include <cstring>
#include <fstream>
#include <iterator>
#include <lcpr/lcpr.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace example {

/// "64x192" -> (64, 192); throws lcpr::Error for anything else.
inline void parseSize(const std::string& text, int& height, int& width) {
  const auto x = text.find('x');
  std::size_t end_h = 0, end_w = 0;
  try {
    if (x == std::string::npos) throw std::invalid_argument(text);
    height = std::stoi(text.substr(0, x), &end_h);
    width = std::stoi(text.substr(x + 1), &end_w);
  } catch (const std::exception&) {
    throw lcpr::Error("size '" + text + "': expected HEIGHTxWIDTH, e.g. 256x704");
  }
  if (end_h != x || end_w != text.size() - x - 1)
    throw lcpr::Error("size '" + text + "': expected HEIGHTxWIDTH");
}

/// Takes the size options out of `args` (the rest stays, in order).
inline lcpr::ModelOptions modelOptions(std::vector<std::string>& args) {
  lcpr::ModelOptions options;
  std::vector<std::string> rest;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if ((args[i] == "--image-size" || args[i] == "--range-size") && i + 1 < args.size()) {
      if (args[i] == "--image-size")
        parseSize(args[i + 1], options.image_height, options.image_width);
      else
        parseSize(args[i + 1], options.range_height, options.range_width);
      ++i;
    } else {
      rest.push_back(args[i]);
    }
  }
  args = rest;
  return options;
}

/// A .pcd.bin sweep's floats (5 a point).
inline std::vector<float> readSweep(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw lcpr::Error(path + ": cannot be opened");
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() % (5 * sizeof(float)) != 0)
    throw lcpr::Error(path + ": not a whole number of 5-float points");
  std::vector<float> points(bytes.size() / sizeof(float));
  std::memcpy(points.data(), bytes.data(), bytes.size());
  return points;
}

}  // namespace example
