#pragma once
// An LCPR network loaded from a PyTorch checkpoint, ready to turn frames into place descriptors
// (torch-free, public). The same code as `lcpr describe`: the same descriptors, bit for bit.
#include <memory>
#include <string>
#include <vector>

#include "lcpr/Sensors.hpp"

namespace lcpr {

/// How a Model is built and fed.
struct ModelOptions {
  int image_height = 256;  ///< camera images are resized to this (pixels)
  int image_width = 704;   ///< (pixels; a multiple of 32, the image branch's stride)
  int range_height = 32;   ///< the LiDAR range image (rows)
  int range_width = 1056;  ///< (columns; a multiple of 8, the LiDAR branch's stride)
  std::string variant;     ///< "lcpr", "lcpr-i", "lcpr-l"; "" = read from the checkpoint's keys
  /// "fp32", "bf16" (fast with AVX512_BF16), "int8" (needs `calibration`) or "auto" (the fastest
  /// that meets its accuracy bar on this CPU; int8 only with a calibration)
  std::string precision = "fp32";
  std::string calibration;        ///< int8 calibration file of the checkpoint (`lcpr calibrate`), or ""
  bool circular_padding = false;  ///< the yaw-exact padding (the published weights use zero padding)
  /// "cpu" (the inference layout chosen by this CPU's vector extensions) or "measured" (the
  /// fastest layout timed on this CPU for this network and size, once, then kept in
  /// $LCPR_CACHE_DIR, $XDG_CACHE_HOME/lcpr or ~/.cache/lcpr); the same descriptors within float
  /// rounding either way. loadInfoJson() says which layout runs.
  std::string layout = "cpu";
};

/// A trained network with the preprocessing that feeds it. Describing is thread-compatible, not
/// thread-safe: use one Model per thread, or serialise the calls.
class Model {
 public:
  /// Reads `checkpoint` (the reference's or `lcpr train`'s, zip or legacy format). Throws
  /// lcpr::Error naming the file and the problem, or the option that is wrong.
  explicit Model(const std::string& checkpoint, const ModelOptions& options = {});
  ~Model();
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;

  /// The descriptor of a frame in memory: descriptorSize() floats of unit L2 norm. Images of
  /// another size than the model's are resized first, as PIL's bilinear resize does (the
  /// reference's preprocessing); non-finite LiDAR points are dropped. Throws lcpr::Error for an
  /// empty image or a null pointer.
  std::vector<float> describe(const CameraImagesView& images, const SweepView& sweep) const;
  /// The descriptor of a frame on disk: a .pcd.bin sweep and six JPEG files in camera order.
  /// Throws lcpr::Error naming the file that cannot be read.
  std::vector<float> describeFiles(const std::string& lidar_file, const CameraFiles& camera_files) const;

  /// "lcpr", "lcpr-i" or "lcpr-l".
  std::string variant() const;
  /// The length of a descriptor (256).
  int descriptorSize() const;
  const ModelOptions& options() const;
  /// A digest of every weight and buffer (16 hex digits): which weights a calibration or a loop
  /// threshold file was made for.
  std::string weightsDigest() const;
  /// What loading said, as a JSON object: the checkpoint's layout and format, its epoch if it
  /// has one, whether a DataParallel "module." prefix was stripped.
  std::string loadInfoJson() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The number of threads LibTorch runs the network with, for the whole process (0 leaves
/// LibTorch's default, one per core).
void setThreads(int threads);

/// Keeps large allocations in the heap and the heap at its peak instead of returning memory to
/// the system after every frame or training step, as the lcpr programs do (glibc's mallopt:
/// 2-3.5x faster inference, training at paper size 1.2x faster). The process then keeps its peak
/// memory until it exits. Process-wide: call it once, early, if your application agrees.
void tuneAllocator();

}  // namespace lcpr
