#include "eval/PlaceRecognizer.hpp"

#include <chrono>

#include "core/Error.hpp"

namespace lcpr {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

PlaceRecognizer::PlaceRecognizer(LcprNet net, const DescriptorPipelineSettings& pipeline,
                                 PlaceDatabase database)
    : pipeline_(std::move(net), pipeline), database_(std::move(database)) {
  if (database_.dim() != 256) {
    throw Error("place recognizer: the database holds " + std::to_string(database_.dim()) +
                "-D descriptors, the network makes 256-D ones");
  }
  pipeline_.prepareNetwork();
}

std::vector<float> PlaceRecognizer::describe(const PreparedFrame& frame) {
  const torch::Tensor d = pipeline_.describeOne(frame).to(torch::kFloat32).contiguous();
  return std::vector<float>(d.data_ptr<float>(), d.data_ptr<float>() + d.numel());
}

std::vector<float> PlaceRecognizer::describe(const Frame& frame) {
  return describe(pipeline_.preparer().prepare(frame));
}

RecognizedPlace PlaceRecognizer::recognize(const PreparedFrame& frame, std::size_t k) {
  RecognizedPlace out;
  auto t0 = Clock::now();
  out.descriptor = describe(frame);
  out.describe_ms = msSince(t0);
  t0 = Clock::now();
  out.places = query(out.descriptor, k);
  out.search_ms = msSince(t0);
  return out;
}

RecognizedPlace PlaceRecognizer::recognize(const Frame& frame, std::size_t k) {
  const auto t0 = Clock::now();
  const PreparedFrame prepared = pipeline_.preparer().prepare(frame);
  const double prepare_ms = msSince(t0);
  RecognizedPlace out = recognize(prepared, k);
  out.prepare_ms = prepare_ms;
  return out;
}

std::vector<PlaceMatch> PlaceRecognizer::query(const std::vector<float>& descriptor, std::size_t k) const {
  if (descriptor.size() != static_cast<std::size_t>(database_.dim())) {
    throw Error("place recognizer: a descriptor of " + std::to_string(descriptor.size()) +
                " values, the database's have " + std::to_string(database_.dim()));
  }
  if (database_.size() == 0) return {};
  return database_.query(descriptor.data(), k);
}

void PlaceRecognizer::insert(const std::vector<float>& descriptor, const PlaceRecord& record) {
  if (descriptor.size() != static_cast<std::size_t>(database_.dim())) {
    throw Error("place recognizer: a descriptor of " + std::to_string(descriptor.size()) +
                " values, the database's have " + std::to_string(database_.dim()));
  }
  database_.add(descriptor.data(), {record});
}

}  // namespace lcpr
