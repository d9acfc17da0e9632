// The Python module `lcpr` (pybind11): LCPR descriptors, range images, camera images, place
// databases and splits files from Python, through the same code as the lcpr command line, so the
// numbers are the CLI's. NumPy arrays in (read in place when they are C-ordered and of the right
// type) and out (owning their buffers, no copy); the GIL is released while the network, the file
// readers or the search run; lcpr's errors are raised as lcpr.Error with the CLI's message.
#include <malloc.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <torch/torch.h>

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "core/PilResize.hpp"
#include "core/RangeProjection.hpp"
#include "data/BoundedJson.hpp"
#include "data/CameraPipeline.hpp"
#include "data/SplitsFile.hpp"
#include "model/InputResolution.hpp"
#include "pipeline/DescriptorPipeline.hpp"
#include "retrieval/PlaceDatabase.hpp"
#include "runtime/ModelLoader.hpp"

namespace py = pybind11;

namespace {

using lcpr::Error;

using Floats = py::array_t<float, py::array::c_style | py::array::forcecast>;
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Bytes = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

/// A NumPy array that owns `values` (moved, not copied) with the given shape.
template <typename T>
py::array_t<T> owningArray(std::vector<T> values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), free_when_done);
}

/// Python's JSON value of an nlohmann document (through the json module: the documents are small).
py::object toPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

lcpr::PointCloud pointsFrom(const Floats& points) {
  if (points.ndim() != 2 || points.shape(1) != 5)
    throw Error("points: expected an N x 5 float32 array (x, y, z, intensity, ring), got " +
                std::to_string(points.ndim()) + " dimensions");
  lcpr::PointCloud cloud;
  cloud.data.assign(points.data(), points.data() + points.size());
  return cloud;
}

std::array<std::filesystem::path, lcpr::kNumCameras> cameraPaths(
    const std::vector<std::filesystem::path>& paths) {
  if (paths.size() != lcpr::kNumCameras)
    throw Error(
        "cameras: expected 6 files (CAM_FRONT, CAM_FRONT_RIGHT, CAM_BACK_RIGHT, CAM_BACK, "
        "CAM_BACK_LEFT, CAM_FRONT_LEFT), got " +
        std::to_string(paths.size()));
  std::array<std::filesystem::path, lcpr::kNumCameras> out;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = paths[i];
  return out;
}

lcpr::ImageU8 imageFrom(const Bytes& image, std::size_t i, int height, int width) {
  if (image.ndim() != 3 || image.shape(2) != 3)
    throw Error("images[" + std::to_string(i) + "]: expected an H x W x 3 uint8 RGB array");
  const int h = static_cast<int>(image.shape(0)), w = static_cast<int>(image.shape(1));
  if (h == height && w == width) {
    lcpr::ImageU8 out(h, w, 3);
    std::copy(image.data(), image.data() + image.size(), out.data.begin());
    return out;
  }
  return lcpr::pilResizeBilinear(image.data(), h, w, 3, height, width);  // as the camera pipeline
}

/// A checkpoint's network with the pipeline that feeds it at one input resolution.
class Model {
 public:
  Model(const std::string& checkpoint, std::pair<int, int> image_size, std::pair<int, int> range_size,
        const std::string& variant, const std::string& precision, bool circular_padding) {
    lcpr::InputResolution r;
    std::tie(r.image_height, r.image_width) = image_size;
    std::tie(r.range_height, r.range_width) = range_size;
    r.validate();
    loaded_ = lcpr::loadModel(checkpoint, variant, circular_padding, precision);
    lcpr::DescriptorPipelineSettings s;
    s.frames.loader.cameras.height = r.image_height;
    s.frames.loader.cameras.width = r.image_width;
    s.frames.range.height = r.range_height;
    s.frames.range.width = r.range_width;
    pipeline_ = std::make_unique<lcpr::DescriptorPipeline>(loaded_.net, s);
  }

  py::array_t<float> describeFiles(const std::filesystem::path& lidar,
                                   const std::vector<std::filesystem::path>& cameras) {
    const auto paths = cameraPaths(cameras);
    std::vector<float> d;
    {
      py::gil_scoped_release unlocked;
      d = describe(pipeline_->preparer().loader().loadFiles(lidar, paths));
    }
    return owningArray(std::move(d), {256});
  }

  py::array_t<float> describeArrays(const std::vector<Bytes>& images, const Floats& points) {
    if (images.size() != lcpr::kNumCameras)
      throw Error("images: expected 6 H x W x 3 uint8 arrays in camera order, got " +
                  std::to_string(images.size()));
    lcpr::Frame frame;
    const auto& cams = pipeline_->settings().frames.loader.cameras;
    for (std::size_t i = 0; i < images.size(); ++i)
      frame.cameras[i] = imageFrom(images[i], i, cams.height, cams.width);
    frame.lidar = pointsFrom(points);
    std::vector<float> d;
    {
      py::gil_scoped_release unlocked;
      d = describe(std::move(frame));
    }
    return owningArray(std::move(d), {256});
  }

  std::string variant() const { return lcpr::variantName(loaded_.net->config().variant); }
  py::object info() const { return toPython(loaded_.info); }

 private:
  std::vector<float> describe(lcpr::Frame frame) {
    const torch::Tensor d = pipeline_->describeOne(pipeline_->preparer().prepare(std::move(frame)))
                                .to(torch::kFloat32)
                                .contiguous();
    return std::vector<float>(d.data_ptr<float>(), d.data_ptr<float>() + d.numel());
  }

  lcpr::LoadedModel loaded_;
  std::unique_ptr<lcpr::DescriptorPipeline> pipeline_;
};

py::array_t<float> rangeImage(const Floats& points, int height, int width) {
  lcpr::RangeProjectionSettings s;
  s.height = height;
  s.width = width;
  s.validate();
  const lcpr::PointCloud cloud = pointsFrom(points);
  lcpr::RangeProjectionResult r;
  {
    py::gil_scoped_release unlocked;
    r = lcpr::RangeProjection(s).project(cloud);
  }
  return owningArray(std::move(r.image.data), {height, width});
}

py::array_t<std::uint8_t> cameraImages(const std::vector<std::filesystem::path>& files, int height,
                                       int width) {
  lcpr::CameraPipelineSettings s;
  s.height = height;
  s.width = width;
  s.validate();
  const auto paths = cameraPaths(files);
  lcpr::CameraImages images;
  {
    py::gil_scoped_release unlocked;
    images = lcpr::CameraPipeline(s).load(paths);
  }
  std::vector<std::uint8_t> all;
  all.reserve(6 * static_cast<std::size_t>(height) * width * 3);
  for (const lcpr::ImageU8& im : images.images) all.insert(all.end(), im.data.begin(), im.data.end());
  return owningArray(std::move(all), {6, height, width, 3});
}

/// The place database: descriptors with their tokens, positions and times, searched exactly as
/// lcpr query searches them.
class Database {
 public:
  explicit Database(int dim) : db_(dim) {}
  explicit Database(lcpr::PlaceDatabase db) : db_(std::move(db)) {}

  void add(const Floats& descriptors, const std::vector<std::string>& tokens, const Doubles& positions,
           const std::vector<std::int64_t>& timestamps) {
    if (descriptors.ndim() != 2 || descriptors.shape(1) != db_.dim())
      throw Error("descriptors: expected an N x " + std::to_string(db_.dim()) + " float32 array");
    const auto n = static_cast<std::size_t>(descriptors.shape(0));
    if (tokens.size() != n)
      throw Error(std::to_string(tokens.size()) + " tokens for " + std::to_string(n) + " descriptors");
    if (positions.ndim() != 2 || positions.shape(1) != 2 || static_cast<std::size_t>(positions.shape(0)) != n)
      throw Error("positions: expected an N x 2 array of x, y in metres, one row per descriptor");
    if (!timestamps.empty() && timestamps.size() != n)
      throw Error(std::to_string(timestamps.size()) + " timestamps for " + std::to_string(n) +
                  " descriptors");
    std::vector<lcpr::PlaceRecord> records(n);
    for (std::size_t i = 0; i < n; ++i)
      records[i] = {tokens[i],
                    {positions.data()[2 * i], positions.data()[2 * i + 1]},
                    timestamps.empty() ? 0 : timestamps[i]};
    py::gil_scoped_release unlocked;
    db_.add(descriptors.data(), records);
  }

  /// (ids N x k int64, squared L2 distances N x k float32), nearest first; -1 / inf beyond the size.
  py::tuple search(const Floats& queries, std::size_t k) const {
    if (queries.ndim() != 2 || queries.shape(1) != db_.dim())
      throw Error("queries: expected an N x " + std::to_string(db_.dim()) + " float32 array");
    const auto n = static_cast<std::size_t>(queries.shape(0));
    std::vector<std::vector<lcpr::PlaceMatch>> matches;
    {
      py::gil_scoped_release unlocked;
      matches = db_.query(queries.data(), n, k);
    }
    std::vector<std::int64_t> ids(n * k, -1);
    std::vector<float> distances(n * k, std::numeric_limits<float>::infinity());
    for (std::size_t q = 0; q < n; ++q)
      for (std::size_t j = 0; j < matches[q].size() && j < k; ++j) {
        ids[q * k + j] = matches[q][j].id;
        distances[q * k + j] = matches[q][j].distance;
      }
    const auto rows = static_cast<py::ssize_t>(n), cols = static_cast<py::ssize_t>(k);
    return py::make_tuple(owningArray(std::move(ids), {rows, cols}),
                          owningArray(std::move(distances), {rows, cols}));
  }

  void save(const std::filesystem::path& path) const {
    py::gil_scoped_release unlocked;
    db_.save(path);
  }
  static Database load(const std::filesystem::path& path) {
    py::gil_scoped_release unlocked;
    return Database(lcpr::PlaceDatabase::load(path));
  }

  std::vector<std::string> tokens() const {
    std::vector<std::string> out;
    for (const lcpr::PlaceRecord& r : db_.records()) out.push_back(r.token);
    return out;
  }
  py::array_t<double> positions() const {
    std::vector<double> xy;
    for (const lcpr::PlaceRecord& r : db_.records()) xy.insert(xy.end(), {r.xy.x, r.xy.y});
    return owningArray(std::move(xy), {static_cast<py::ssize_t>(db_.size()), 2});
  }
  std::size_t size() const { return db_.size(); }
  int dim() const { return db_.dim(); }

 private:
  lcpr::PlaceDatabase db_;
};

/// A splits file as a dict: location, settings, counts and the samples (token, x, y, timestamp, role).
py::object readSplits(const std::filesystem::path& path) {
  lcpr::SplitsFile f;
  {
    py::gil_scoped_release unlocked;
    f = lcpr::SplitsFile::read(path);
  }
  nlohmann::json samples = nlohmann::json::array();
  for (const auto& e : f.samples)
    samples.push_back({{"token", e.token},
                       {"x", e.x},
                       {"y", e.y},
                       {"timestamp", e.timestamp},
                       {"role", std::string(lcpr::splitRoleName(e.role))}});
  return toPython({{"location", f.location},
                   {"dataroot", f.dataroot},
                   {"counts",
                    {{"samples", f.counts.samples},
                     {"database", f.counts.database},
                     {"train", f.counts.train},
                     {"val", f.counts.validation},
                     {"test", f.counts.test},
                     {"dropped", f.counts.dropped}}},
                   {"samples", samples}});
}

}  // namespace

PYBIND11_MODULE(lcpr, m) {
  m.doc() = "LCPR multimodal (six cameras + LiDAR) place recognition: the lcpr C++ library from Python";
  // As every lcpr program (docs/PLATFORM.md "Allocator"): large tensors stay mapped instead of
  // being returned to the system after every forward pass (2-3.5x faster).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);

  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      error(e.what());
    } catch (const c10::Error& e) {
      error(e.what_without_backtrace());
    }
  });

  m.def(
      "set_threads", [](int n) { at::set_num_threads(n); }, py::arg("threads"),
      "LibTorch's intra-op threads for the network");

  py::class_<Model>(m, "Model", "A checkpoint's network at one input resolution")
      .def(py::init<const std::string&, std::pair<int, int>, std::pair<int, int>, const std::string&,
                    const std::string&, bool>(),
           py::arg("checkpoint"), py::arg("image_size") = std::make_pair(256, 704),
           py::arg("range_size") = std::make_pair(32, 1056), py::arg("variant") = "",
           py::arg("precision") = "fp32", py::arg("circular_padding") = false,
           py::call_guard<py::gil_scoped_release>(),
           "Reads a PyTorch checkpoint (the reference's or lcpr train's); the variant from its keys unless "
           "given")
      .def("describe_files", &Model::describeFiles, py::arg("lidar"), py::arg("cameras"),
           "The 256-D descriptor of a sweep (.pcd.bin) and six camera JPEGs in camera order")
      .def("describe", &Model::describeArrays, py::arg("images"), py::arg("points"),
           "The 256-D descriptor of six H x W x 3 uint8 RGB images (resized as PIL does if not at the "
           "model's image size) and an N x 5 float32 sweep")
      .def_property_readonly("variant", &Model::variant)
      .def_property_readonly("info", &Model::info);

  m.def(
      "range_image", &rangeImage, py::arg("points"), py::arg("height") = 32, py::arg("width") = 1056,
      "The reference's range image of an N x 5 float32 sweep: height x width float32 metres, -1 where empty");
  m.def("camera_images", &cameraImages, py::arg("files"), py::arg("height") = 256, py::arg("width") = 704,
        "Six camera JPEGs decoded and resized as the reference does: 6 x height x width x 3 uint8");

  py::class_<Database>(m, "PlaceDatabase", "Descriptors of places with their tokens, positions and times")
      .def(py::init<int>(), py::arg("dim") = 256)
      .def("add", &Database::add, py::arg("descriptors"), py::arg("tokens"), py::arg("positions"),
           py::arg("timestamps") = std::vector<std::int64_t>{})
      .def("search", &Database::search, py::arg("queries"), py::arg("k") = 20)
      .def("save", &Database::save, py::arg("path"))
      .def_static("load", &Database::load, py::arg("path"))
      .def("tokens", &Database::tokens)
      .def("positions", &Database::positions)
      .def_property_readonly("dim", &Database::dim)
      .def("__len__", &Database::size);

  m.def("read_splits", &readSplits, py::arg("path"), "A splits file of lcpr prepare as a dict");
}
