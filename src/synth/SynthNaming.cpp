#include "synth/SynthNaming.hpp"

#include "core/CameraOrder.hpp"
#include "synth/Token.hpp"

namespace lcpr::synth {
namespace {

// The tokens of nuScenes' released sensor.json (the same in every release of the dataset),
// kCameraChannels order, then LIDAR_TOP.
const char* const kSensorTokens[SynthNaming::kChannels] = {
    "725903f5b62f56118f4094b46a4470d8",  // CAM_FRONT
    "2f7ad058f1ac5557bf321c7543758f43",  // CAM_FRONT_RIGHT
    "ca7dba2ec9f95951bbe67246f7f2c3f7",  // CAM_BACK_RIGHT
    "ce89d4f3050b5892b33b3d328c5e82a3",  // CAM_BACK
    "a89643a5de885c6486df2232dc954da2",  // CAM_BACK_LEFT
    "ec4b5d41840a509984f7ec36419d4c09",  // CAM_FRONT_LEFT
    "dc8b396651c05aedbb9cdaae573bb567",  // LIDAR_TOP
};

std::uint64_t u(int v) {
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(v));
}

}  // namespace

std::string_view SynthNaming::channel(int c) {
  return c == kLidar ? kLidarChannel : kCameraChannels[c];
}
std::string SynthNaming::sensorToken(int c) {
  return kSensorTokens[c];
}

std::string SynthNaming::logToken(std::uint64_t seed, int loc, int log) {
  return makeToken(seed, "log", u(loc), u(log));
}
std::string SynthNaming::sceneToken(std::uint64_t seed, int loc, int log, int scene) {
  return makeToken(seed, "scene", u(loc), u(log), u(scene));
}
std::string SynthNaming::sampleToken(std::uint64_t seed, int loc, int log, int scene, int frame) {
  return makeToken(seed, "sample", u(loc), u(log), u(scene), u(frame));
}
std::string SynthNaming::sampleDataToken(std::uint64_t seed, int loc, int log, int scene, int frame, int c) {
  return makeToken(seed, "sample_data", u(loc), u(log), hashOf(u(scene), u(frame)), u(c));
}
std::string SynthNaming::calibratedSensorToken(std::uint64_t seed, int loc, int log, int c) {
  return makeToken(seed, "calibrated_sensor", u(loc), u(log), u(c));
}
std::string SynthNaming::mapToken(std::uint64_t seed, int loc) {
  return makeToken(seed, "map", u(loc));
}

std::string SynthNaming::sampleFile(const std::string& logfile, int c, std::int64_t timestamp) {
  const std::string ch(channel(c));
  return "samples/" + ch + "/" + logfile + "__" + ch + "__" + std::to_string(timestamp) +
         (c == kLidar ? ".pcd.bin" : ".jpg");
}

std::string SynthNaming::mapFile(std::uint64_t seed, int loc) {
  return "maps/" + mapToken(seed, loc) + ".png";
}

}  // namespace lcpr::synth
