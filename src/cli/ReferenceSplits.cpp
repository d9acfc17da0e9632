#include "cli/ReferenceSplits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "checkpoint/PyValue.hpp"
#include "checkpoint/Unpickler.hpp"
#include "core/Error.hpp"
#include "data/FileBytes.hpp"
#include "data/NpyArray.hpp"

namespace lcpr::cli {
namespace {

namespace fs = std::filesystem;

/// A row may differ from the keyframe's position by this much (metres): float32 rounding of
/// coordinates up to 1e7 m is below 0.5 m only far out; nuScenes maps are < 3 km, where it is
/// below 0.25 mm.
constexpr double kPositionTolerance = 1e-3;

struct InfosEntry {
  std::string token;
  double x = 0.0, y = 0.0;
  std::int64_t timestamp = 0;
};

struct ReferenceFile {
  std::string name;  ///< e.g. "bs_db.npy"
  SplitRole role;
};

std::vector<ReferenceFile> referenceFiles(const std::string& code) {
  if (code == "bs")
    return {{"bs_db.npy", SplitRole::Database},
            {"bs_train_query.npy", SplitRole::Train},
            {"bs_val_query.npy", SplitRole::Validation},
            {"bs_test_query.npy", SplitRole::Test}};
  if (code == "sq")
    return {{"sq_db.npy", SplitRole::Database},
            {"sq_train_query.npy", SplitRole::Train},
            {"sq_test_query.npy", SplitRole::Test}};
  return {{code + "_db.npy", SplitRole::Database}, {code + "_query.npy", SplitRole::Test}};
}

/// gen_info.py's list: one dict per keyframe. The pickle holds plain Python values only (our
/// unpickler refuses any global, so a forged file cannot run code); its size is that of a city's
/// worth of nested dicts (about 300 objects a keyframe), hence the raised object bounds.
std::vector<InfosEntry> readInfos(const fs::path& pkl) {
  const std::vector<std::uint8_t> bytes = readFileBytes(pkl);
  UnpickleLimits limits;
  limits.max_objects = std::size_t{1} << 27;
  limits.max_memo = std::size_t{1} << 27;
  limits.max_tree_values = std::size_t{1} << 27;
  const PyValue root = Unpickler::load(
      bytes.data(), bytes.size(), pkl.string(),
      [&](const Unpickler::StorageRef&) -> at::Tensor {
        throw Error::at(pkl.string(), "holds a tensor: not the reference's list of keyframe infos");
      },
      limits);
  if (!root.isSequence())
    throw Error::at(
        pkl.string(),
        "not the reference's list of keyframe infos (gen_info.py): the top level is a " + root.typeName());
  std::vector<InfosEntry> infos;
  infos.reserve(root.items().size());
  for (std::size_t i = 0; i < root.items().size(); ++i) {
    const PyValue& info = root.items()[i];
    try {
      InfosEntry e;
      e.token = info.at("sample_token").asString();
      e.timestamp = info.at("timestamp").asInt();
      const PyValue& t = info.at("lidar_infos").at("LIDAR_TOP").at("ego_pose").at("translation");
      if (t.items().size() < 2) throw Error("'translation' has fewer than 2 values");
      e.x = t.items()[0].asFloat();
      e.y = t.items()[1].asFloat();
      if (!std::isfinite(e.x) || !std::isfinite(e.y)) throw Error("the LIDAR_TOP position is not finite");
      infos.push_back(std::move(e));
    } catch (const Error& err) {
      throw Error::at(pkl.string(), "entry " + std::to_string(i) + ": " + err.what());
    }
  }
  return infos;
}

struct Row {
  std::optional<double> index;  ///< as stored (a float32 of an integer); absent in x, y rows
  double x = 0.0, y = 0.0;
};

/// The rows of one of gen_index.py's arrays: N x 3 (index, x, y) or N x 2 (x, y); an empty
/// selection is saved by numpy as a 1-D array of 0 elements.
std::vector<Row> readRows(const fs::path& npy) {
  const NpyArray a = readNpy(npy);
  if (a.shape.size() == 1 && a.shape[0] == 0) return {};
  if (a.shape.size() != 2 || (a.shape[1] != 3 && a.shape[1] != 2)) {
    std::string shape;
    for (std::uint64_t d : a.shape) shape += (shape.empty() ? "" : " x ") + std::to_string(d);
    throw Error::at(npy.string(),
                    "expected N x 3 rows (index, x, y) or N x 2 (x, y), got shape (" + shape + ")");
  }
  const std::vector<double> v = a.toFloat64();
  const std::size_t cols = static_cast<std::size_t>(a.shape[1]);
  std::vector<Row> rows(static_cast<std::size_t>(a.shape[0]));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const double* p = &v[r * cols];
    if (cols == 3) rows[r].index = p[0];
    rows[r].x = p[cols - 2];
    rows[r].y = p[cols - 1];
    if (!std::isfinite(rows[r].x) || !std::isfinite(rows[r].y))
      throw Error::at(npy.string(), "row " + std::to_string(r) + ": the position is not finite");
  }
  return rows;
}

std::string positionText(double x, double y) {
  char s[80];
  std::snprintf(s, sizeof s, "(%.3f, %.3f)", x, y);
  return s;
}

/// The infos index of each row: its index column, or for x, y rows the first keyframe of the
/// infos at exactly that float32 position not taken yet (keyframes at one position are the same
/// place; they are taken in the infos' order).
std::vector<std::size_t> rowIndices(
    const std::vector<Row>& rows, const std::vector<InfosEntry>& infos,
    const std::map<std::pair<float, float>, std::vector<std::size_t>>& by_position, std::vector<bool>& taken,
    const fs::path& file) {
  std::vector<std::size_t> out;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string where = "row " + std::to_string(r) + ": ";
    std::size_t i = 0;
    if (rows[r].index) {
      const double idx = *rows[r].index;
      if (!(idx >= 0.0 && idx < static_cast<double>(infos.size()) && idx == std::floor(idx)))
        throw Error::at(file.string(), where + "index " + std::to_string(idx) + " is not one of the infos' " +
                                           std::to_string(infos.size()) + " entries");
      i = static_cast<std::size_t>(idx);
      const double dx = std::abs(static_cast<double>(static_cast<float>(infos[i].x)) - rows[r].x);
      const double dy = std::abs(static_cast<double>(static_cast<float>(infos[i].y)) - rows[r].y);
      if (!(dx <= kPositionTolerance && dy <= kPositionTolerance))
        throw Error::at(file.string(), where + "position " + positionText(rows[r].x, rows[r].y) +
                                           ", but entry " + std::to_string(i) + " of the infos (" +
                                           infos[i].token + ") is at " +
                                           positionText(infos[i].x, infos[i].y));
    } else {
      const auto it = by_position.find({static_cast<float>(rows[r].x), static_cast<float>(rows[r].y)});
      const std::vector<std::size_t> none;
      const std::vector<std::size_t>& candidates = it == by_position.end() ? none : it->second;
      const auto free =
          std::find_if(candidates.begin(), candidates.end(), [&](std::size_t c) { return !taken[c]; });
      if (free == candidates.end())
        throw Error::at(file.string(), where + "no keyframe of the infos left at " +
                                           positionText(rows[r].x, rows[r].y) +
                                           " (rows of x, y only are matched by "
                                           "position)");
      i = *free;
    }
    if (taken[i])
      throw Error::at(file.string(), where + "keyframe " + infos[i].token + " (entry " + std::to_string(i) +
                                         ") is in another split already");
    taken[i] = true;
    out.push_back(i);
  }
  return out;
}

}  // namespace

std::string referenceLocationCode(const std::string& location) {
  static const std::map<std::string, std::string> codes = {{"boston-seaport", "bs"},
                                                           {"singapore-onenorth", "son"},
                                                           {"singapore-hollandvillage", "shv"},
                                                           {"singapore-queenstown", "sq"}};
  const auto it = codes.find(location);
  return it == codes.end() ? "" : it->second;
}

SplitsFile importReferenceSplits(const NuScenesDataset& dataset, const std::string& location,
                                 const fs::path& dir, SplitSettings settings) {
  const std::string code = referenceLocationCode(location);
  if (code.empty())
    throw Error(
        "--from-reference: the reference prepares boston-seaport, singapore-onenorth, "
        "singapore-hollandvillage and singapore-queenstown only, not '" +
        location + "'");
  const fs::path pkl = dir / ("nuscenes_infos-" + code + ".pkl");
  const std::vector<InfosEntry> infos = readInfos(pkl);

  // The infos must be this location's keyframes of this dataroot, every one of them.
  const auto index = dataset.indexByToken();
  std::unordered_map<std::string, std::size_t> infos_of;
  for (std::size_t i = 0; i < infos.size(); ++i) {
    const auto it = index.find(infos[i].token);
    const std::string where = "entry " + std::to_string(i) + ": keyframe " + infos[i].token;
    if (it == index.end() || dataset.samples[it->second].location != location)
      throw Error::at(pkl.string(),
                      where + " is not a keyframe of " + location + " under " + dataset.dataroot.string());
    const SampleRecord& s = dataset.samples[it->second];
    if (std::abs(s.x - infos[i].x) > kPositionTolerance || std::abs(s.y - infos[i].y) > kPositionTolerance)
      throw Error::at(pkl.string(), where + " is at " + positionText(infos[i].x, infos[i].y) + " but at " +
                                        positionText(s.x, s.y) + " under " + dataset.dataroot.string());
    if (!infos_of.emplace(infos[i].token, i).second) throw Error::at(pkl.string(), where + " appears twice");
  }

  std::map<std::pair<float, float>, std::vector<std::size_t>> by_position;
  for (std::size_t i = 0; i < infos.size(); ++i)
    by_position[{static_cast<float>(infos[i].x), static_cast<float>(infos[i].y)}].push_back(i);
  std::vector<bool> taken(infos.size(), false);
  std::vector<std::optional<SplitRole>> role_of(infos.size());
  for (const ReferenceFile& f : referenceFiles(code)) {
    const fs::path file = dir / f.name;
    for (std::size_t i : rowIndices(readRows(file), infos, by_position, taken, file)) role_of[i] = f.role;
  }

  SplitsFile out;
  out.location = location;
  out.dataroot = dataset.dataroot.string();
  out.versions = dataset.versions;
  settings.validation_draw = ValidationDraw::Imported;
  settings.location_trains = code == "bs";
  settings.sampled_train_fraction = code == "sq" ? 0.10 : 0.0;
  out.settings = settings;
  std::int64_t t0 = 0;
  bool first = true;
  for (const InfosEntry& e : infos) t0 = first ? (first = false, e.timestamp) : std::min(t0, e.timestamp);
  std::size_t here = 0;
  for (const SampleRecord& s : dataset.samples) {
    if (s.location != location) continue;
    ++here;
    const auto it = infos_of.find(s.token);
    if (it == infos_of.end())
      throw Error::at(pkl.string(), "keyframe " + s.token + " of " + location + " under " +
                                        dataset.dataroot.string() + " is not among its " +
                                        std::to_string(infos.size()) +
                                        " entries (infos of another dataset?)");
    SplitsFile::Entry e{s.token, s.x, s.y, s.timestamp, SplitRole::Dropped, SplitRole::Test};
    if (role_of[it->second]) {
      e.role = *role_of[it->second];
    } else {
      const double day = static_cast<double>(s.timestamp - t0) / 86400e6;
      if (code == "bs" && day < settings.train_days) e.dropped_from = SplitRole::Train;
    }
    out.samples.push_back(std::move(e));
  }
  if (here == 0) throw Error::at(dataset.dataroot.string(), "no keyframes at location '" + location + "'");
  out.counts = out.countRoles();
  return out;
}

}  // namespace lcpr::cli
