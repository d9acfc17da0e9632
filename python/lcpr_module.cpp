// The Python module `lcpr` (pybind11): LCPR descriptors, range images, camera images, place
// databases and splits files from Python, through the C++ library's public API (include/lcpr/),
// the same code as the lcpr command line, so the numbers are the CLI's. NumPy arrays in (read in place when
// they are C-ordered and of the right type) and out (owning their buffers, no copy); the GIL is released
// while the network, the file readers or the search run; lcpr's errors are raised as lcpr.Error with the
// CLI's message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <array>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "data/SplitsFile.hpp"
#include "lcpr/lcpr.hpp"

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

/// Python's value of a JSON text (through the json module: the documents are small).
py::object fromJsonText(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

/// An N x 5 float32 array as a sweep view (read in place).
lcpr::SweepView sweepFrom(const Floats& points) {
  if (points.ndim() != 2 || points.shape(1) != 5)
    throw Error("points: expected an N x 5 float32 array (x, y, z, intensity, ring), got " +
                std::to_string(points.ndim()) + " dimensions");
  return {points.data(), static_cast<std::size_t>(points.shape(0))};
}

lcpr::CameraFiles cameraFiles(const std::vector<std::string>& paths) {
  if (paths.size() != lcpr::kCameraCount)
    throw Error(
        "cameras: expected 6 files (CAM_FRONT, CAM_FRONT_RIGHT, CAM_BACK_RIGHT, CAM_BACK, "
        "CAM_BACK_LEFT, CAM_FRONT_LEFT), got " +
        std::to_string(paths.size()));
  lcpr::CameraFiles out;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = paths[i];
  return out;
}

/// The public API's model (include/lcpr/Model.hpp) with NumPy in and out.
class Model {
 public:
  Model(const std::string& checkpoint, std::pair<int, int> image_size, std::pair<int, int> range_size,
        const std::string& variant, const std::string& precision, bool circular_padding,
        const std::string& calibration, const std::string& layout)
      : model_(checkpoint,
               options(image_size, range_size, variant, precision, circular_padding, calibration, layout)) {}

  py::array_t<float> describeFiles(const std::string& lidar, const std::vector<std::string>& cameras) {
    const lcpr::CameraFiles files = cameraFiles(cameras);
    std::vector<float> d;
    {
      py::gil_scoped_release unlocked;
      d = model_.describeFiles(lidar, files);
    }
    return descriptorArray(std::move(d));
  }

  py::array_t<float> describeArrays(const std::vector<Bytes>& images, const Floats& points) {
    if (images.size() != lcpr::kCameraCount)
      throw Error("images: expected 6 H x W x 3 uint8 arrays in camera order, got " +
                  std::to_string(images.size()));
    lcpr::CameraImagesView views;
    for (std::size_t i = 0; i < images.size(); ++i) {
      if (images[i].ndim() != 3 || images[i].shape(2) != 3)
        throw Error("images[" + std::to_string(i) + "]: expected an H x W x 3 uint8 RGB array");
      views[i] = {images[i].data(), static_cast<int>(images[i].shape(0)),
                  static_cast<int>(images[i].shape(1))};
    }
    const lcpr::SweepView sweep = sweepFrom(points);
    std::vector<float> d;
    {
      py::gil_scoped_release unlocked;
      d = model_.describe(views, sweep);
    }
    return descriptorArray(std::move(d));
  }

  std::string variant() const { return model_.variant(); }
  py::object info() const { return fromJsonText(model_.loadInfoJson()); }
  const lcpr::Model& model() const { return model_; }

 private:
  static lcpr::ModelOptions options(std::pair<int, int> image_size, std::pair<int, int> range_size,
                                    const std::string& variant, const std::string& precision,
                                    bool circular_padding, const std::string& calibration,
                                    const std::string& layout) {
    lcpr::ModelOptions o;
    std::tie(o.image_height, o.image_width) = image_size;
    std::tie(o.range_height, o.range_width) = range_size;
    o.variant = variant;
    o.precision = precision;
    o.circular_padding = circular_padding;
    o.calibration = calibration;
    o.layout = layout;
    return o;
  }
  static py::array_t<float> descriptorArray(std::vector<float> d) {
    const auto n = static_cast<py::ssize_t>(d.size());
    return owningArray(std::move(d), {n});
  }

  lcpr::Model model_;
};

/// A loop closure as a dict (translation and rotation as lists, information as a 6 x 6 array).
py::object closureDict(const lcpr::LoopClosure& c) {
  py::dict d;
  d["frame"] = c.frame;
  d["matched_frame"] = c.matched_frame;
  d["id"] = c.id;
  d["matched_id"] = c.matched_id;
  d["timestamp_us"] = c.timestamp_us;
  d["matched_timestamp_us"] = c.matched_timestamp_us;
  d["descriptor_distance"] = c.descriptor_distance;
  d["verified"] = c.verified;
  d["fitness"] = c.fitness;
  d["rmse_m"] = c.rmse_m;
  d["translation"] = std::vector<double>(c.translation.begin(), c.translation.end());
  d["rotation_wxyz"] = std::vector<double>(c.rotation_wxyz.begin(), c.rotation_wxyz.end());
  d["information"] = owningArray(std::vector<double>(c.information.begin(), c.information.end()), {6, 6});
  d["verify_ms"] = c.verify_ms;
  return std::move(d);
}

/// The public API's online loop closer (include/lcpr/LoopCloser.hpp); keeps its Model alive.
class LoopCloser {
 public:
  LoopCloser(std::shared_ptr<Model> model, const std::string& thresholds, double threshold, bool verify,
             double exclude_recent, double radius, double min_fitness,
             const std::vector<double>& lidar_to_vehicle)
      : model_(std::move(model)),
        closer_(model_->model(), options(thresholds, threshold, verify, exclude_recent, radius, min_fitness,
                                         lidar_to_vehicle)) {}

  py::object addDescriptor(const Floats& descriptor, const Floats& points, std::int64_t timestamp_us,
                           const std::string& id) {
    if (descriptor.ndim() != 1) throw Error("descriptor: expected a 1-D float32 array");
    const std::vector<float> d(descriptor.data(), descriptor.data() + descriptor.shape(0));
    const lcpr::SweepView sweep = sweepFrom(points);
    std::optional<lcpr::LoopClosure> c;
    {
      py::gil_scoped_release unlocked;
      c = closer_.addDescriptor(d, sweep, timestamp_us, id);
    }
    return c ? closureDict(*c) : py::none();
  }

  py::object addFrame(const std::vector<Bytes>& images, const Floats& points, std::int64_t timestamp_us,
                      const std::string& id) {
    const py::array_t<float> d = model_->describeArrays(images, points);
    return addDescriptor(d, points, timestamp_us, id);
  }

  py::list closures() const {
    py::list out;
    for (const lcpr::LoopClosure& c : closer_.closures()) out.append(closureDict(c));
    return out;
  }
  std::size_t frames() const { return closer_.frames(); }
  double threshold() const { return closer_.threshold(); }

 private:
  static lcpr::LoopCloserOptions options(const std::string& thresholds, double threshold, bool verify,
                                         double exclude_recent, double radius, double min_fitness,
                                         const std::vector<double>& lidar_to_vehicle) {
    lcpr::LoopCloserOptions o;
    if (!lidar_to_vehicle.empty()) {
      if (lidar_to_vehicle.size() != 7)
        throw Error("lidar_to_vehicle: expected 7 numbers (tx, ty, tz, qw, qx, qy, qz), got " +
                    std::to_string(lidar_to_vehicle.size()));
      for (int i = 0; i < 3; ++i) o.lidar_translation[i] = lidar_to_vehicle[i];
      for (int i = 0; i < 4; ++i) o.lidar_rotation_wxyz[i] = lidar_to_vehicle[3 + i];
    }
    o.thresholds_file = thresholds;
    o.threshold = threshold;
    o.verify = verify;
    o.exclude_recent_s = exclude_recent;
    o.radius_m = radius;
    o.min_fitness = min_fitness;
    return o;
  }
  std::shared_ptr<Model> model_;
  lcpr::LoopCloser closer_;
};

py::array_t<float> rangeImage(const Floats& points, int height, int width) {
  const lcpr::SweepView sweep = sweepFrom(points);
  std::vector<float> r;
  {
    py::gil_scoped_release unlocked;
    r = lcpr::rangeImage(sweep, height, width);
  }
  return owningArray(std::move(r), {height, width});
}

py::array_t<std::uint8_t> cameraImages(const std::vector<std::string>& files, int height, int width) {
  const lcpr::CameraFiles paths = cameraFiles(files);
  std::vector<std::uint8_t> all;
  {
    py::gil_scoped_release unlocked;
    all = lcpr::cameraImages(paths, height, width);
  }
  return owningArray(std::move(all), {6, height, width, 3});
}

/// The public API's place database (include/lcpr/Database.hpp): descriptors with their tokens,
/// positions and times, searched exactly as lcpr query searches them.
class Database {
 public:
  explicit Database(int dim) : db_(dim) {}
  explicit Database(lcpr::Database db) : db_(std::move(db)) {}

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
    std::vector<lcpr::Place> places(n);
    for (std::size_t i = 0; i < n; ++i)
      places[i] = {tokens[i], positions.data()[2 * i], positions.data()[2 * i + 1],
                   timestamps.empty() ? 0 : timestamps[i]};
    py::gil_scoped_release unlocked;
    db_.add(descriptors.data(), places);
  }

  /// (ids N x k int64, squared L2 distances N x k float32), nearest first; -1 / inf beyond the size.
  py::tuple search(const Floats& queries, std::size_t k) const {
    if (queries.ndim() != 2 || queries.shape(1) != db_.dim())
      throw Error("queries: expected an N x " + std::to_string(db_.dim()) + " float32 array");
    const auto n = static_cast<std::size_t>(queries.shape(0));
    std::vector<std::vector<lcpr::Match>> matches;
    {
      py::gil_scoped_release unlocked;
      matches = db_.search(queries.data(), n, k);
    }
    std::vector<std::int64_t> ids(n * k, -1);
    std::vector<float> distances(n * k, std::numeric_limits<float>::infinity());
    for (std::size_t q = 0; q < n; ++q)
      for (std::size_t j = 0; j < matches[q].size() && j < k; ++j) {
        ids[q * k + j] = static_cast<std::int64_t>(matches[q][j].id);
        distances[q * k + j] = matches[q][j].distance;
      }
    const auto rows = static_cast<py::ssize_t>(n), cols = static_cast<py::ssize_t>(k);
    return py::make_tuple(owningArray(std::move(ids), {rows, cols}),
                          owningArray(std::move(distances), {rows, cols}));
  }

  void save(const std::string& path) const {
    py::gil_scoped_release unlocked;
    db_.save(path);
  }
  static Database load(const std::string& path) {
    py::gil_scoped_release unlocked;
    return Database(lcpr::Database::load(path));
  }

  std::vector<std::string> tokens() const {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < db_.size(); ++i) out.push_back(db_.place(i).token);
    return out;
  }
  py::array_t<double> positions() const {
    std::vector<double> xy;
    for (std::size_t i = 0; i < db_.size(); ++i) {
      const lcpr::Place p = db_.place(i);
      xy.insert(xy.end(), {p.x, p.y});
    }
    return owningArray(std::move(xy), {static_cast<py::ssize_t>(db_.size()), 2});
  }
  std::size_t size() const { return db_.size(); }
  int dim() const { return db_.dim(); }

 private:
  lcpr::Database db_;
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
  const nlohmann::json doc = {{"location", f.location},
                              {"dataroot", f.dataroot},
                              {"counts",
                               {{"samples", f.counts.samples},
                                {"database", f.counts.database},
                                {"train", f.counts.train},
                                {"val", f.counts.validation},
                                {"test", f.counts.test},
                                {"dropped", f.counts.dropped}}},
                              {"samples", samples}};
  return fromJsonText(doc.dump());
}

}  // namespace

PYBIND11_MODULE(lcpr, m) {
  m.doc() = "LCPR multimodal (six cameras + LiDAR) place recognition: the lcpr C++ library from Python";
  // As every lcpr program (docs/PLATFORM.md "Allocator"): large tensors stay in the heap, which
  // keeps its peak, instead of being returned to the system after every forward pass (2-3.5x
  // faster).
  lcpr::tuneAllocator();

  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      error(e.what());
    }
  });

  m.def(
      "set_threads", [](int n) { lcpr::setThreads(n); }, py::arg("threads"),
      "LibTorch's intra-op threads for the network (the whole process; 0 leaves the default)");

  py::class_<Model, std::shared_ptr<Model>>(m, "Model", "A checkpoint's network at one input resolution")
      .def(py::init<const std::string&, std::pair<int, int>, std::pair<int, int>, const std::string&,
                    const std::string&, bool, const std::string&, const std::string&>(),
           py::arg("checkpoint"), py::arg("image_size") = std::make_pair(256, 704),
           py::arg("range_size") = std::make_pair(32, 1056), py::arg("variant") = "",
           py::arg("precision") = "fp32", py::arg("circular_padding") = false, py::arg("calibration") = "",
           py::arg("layout") = "cpu", py::call_guard<py::gil_scoped_release>(),
           "Reads a PyTorch checkpoint (the reference's or lcpr train's); the variant from its keys unless "
           "given; layout 'measured' times the inference layouts on this CPU once (cached) and runs the "
           "fastest, 'cpu' chooses by the CPU's vector extensions")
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

  py::class_<LoopCloser>(m, "LoopCloser",
                         "Online loop closure: frames in time order, verified loop closures (relative pose, "
                         "information matrix) out")
      .def(py::init<std::shared_ptr<Model>, const std::string&, double, bool, double, double, double,
                    const std::vector<double>&>(),
           py::arg("model"), py::arg("thresholds") = "", py::arg("threshold") = -1.0,
           py::arg("verify") = true, py::arg("exclude_recent") = 30.0, py::arg("radius") = 9.0,
           py::arg("min_fitness") = 0.7, py::arg("lidar_to_vehicle") = std::vector<double>{},
           "A frozen operating point (lcpr loops --save-thresholds) or a descriptor threshold")
      .def("add_frame", &LoopCloser::addFrame, py::arg("images"), py::arg("points"), py::arg("timestamp_us"),
           py::arg("id") = "", "Describes the frame; a verified loop closure as a dict, or None")
      .def("add_descriptor", &LoopCloser::addDescriptor, py::arg("descriptor"), py::arg("points"),
           py::arg("timestamp_us"), py::arg("id") = "", "As add_frame for a frame already described")
      .def_property_readonly("closures", &LoopCloser::closures)
      .def_property_readonly("threshold", &LoopCloser::threshold)
      .def("__len__", &LoopCloser::frames);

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
