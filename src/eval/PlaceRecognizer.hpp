#pragma once
#include <torch/torch.h>

#include <vector>

#include "data/Frame.hpp"
#include "pipeline/DescriptorPipeline.hpp"
#include "pipeline/PreparedFrame.hpp"
#include "retrieval/PlaceDatabase.hpp"

namespace lcpr {

/// What recognising one frame gives.
struct RecognizedPlace {
  std::vector<float> descriptor;   ///< dim floats (256), unit L2 norm
  std::vector<PlaceMatch> places;  ///< the k nearest database places, nearest first (token, x/y, time,
                                   ///< squared L2 distance)
  double prepare_ms = 0.0;         ///< projection and image conversion (0 for a PreparedFrame)
  double describe_ms = 0.0;        ///< the network forward pass
  double search_ms = 0.0;          ///< the top-k search
};

/// Online place recognition: a network and a place database; a frame in (from a
/// robot's drivers, FrameLoader::loadFiles, or a dataset), its descriptor and nearest places out,
/// and places added as the robot goes. Single-threaded use: one frame at a time on the calling
/// thread (the network runs on LibTorch's intra-op threads).
class PlaceRecognizer {
 public:
  /// `pipeline.frames` must give the resolution the net expects (InputResolution::validate), and
  /// `database` must hold descriptors of the net's dimension. Throws lcpr::Error otherwise.
  PlaceRecognizer(LcprNet net, const DescriptorPipelineSettings& pipeline, PlaceDatabase database);

  /// The descriptor of a frame (cameras already resized to the pipeline's image size, as
  /// FrameLoader makes them), dim floats.
  std::vector<float> describe(const Frame& frame);
  std::vector<float> describe(const PreparedFrame& frame);

  /// Descriptor and the k nearest places (fewer if the database is smaller).
  RecognizedPlace recognize(const Frame& frame, std::size_t k = 20);
  RecognizedPlace recognize(const PreparedFrame& frame, std::size_t k = 20);
  /// The k nearest places of a descriptor (dim floats).
  std::vector<PlaceMatch> query(const std::vector<float>& descriptor, std::size_t k = 20) const;

  /// Adds a place (its descriptor and record) to the database; it is found from the next query on.
  void insert(const std::vector<float>& descriptor, const PlaceRecord& record);

  const PlaceDatabase& database() const { return database_; }
  PlaceDatabase& database() { return database_; }
  DescriptorPipeline& pipeline() { return pipeline_; }

 private:
  DescriptorPipeline pipeline_;
  PlaceDatabase database_;
};

}  // namespace lcpr
