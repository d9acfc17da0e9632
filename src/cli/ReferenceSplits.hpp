#pragma once
// The reference's own prepared split files as an lcpr splits file (lcpr prepare --from-reference),
// so that lcpr evaluates and trains on exactly the paper's members.
//
// The reference prepares each location in two steps (docs/REFERENCE_PROTOCOL.md "Importing the
// reference's files"):
//   nuscenes_infos-<code>.pkl  a pickled list with one dict per keyframe ('sample_token',
//                              'timestamp', 'lidar_infos' -> 'LIDAR_TOP' -> 'ego_pose' ->
//                              'translation', ...), in its own order;
//   <code>_db.npy, <code>_train_query.npy, ...  float32 arrays of rows (index into that list,
//                              x, y); singapore-queenstown's rows lack the index (x, y only).
// code: bs (boston-seaport: db, train_query, val_query, test_query), son / shv (singapore-onenorth,
// singapore-hollandvillage: db, query), sq (singapore-queenstown: db, train_query, test_query).
#include <filesystem>
#include <string>

#include "core/SplitSettings.hpp"
#include "data/NuScenesDataset.hpp"
#include "data/SplitsFile.hpp"

namespace lcpr::cli {

/// The reference's short name of a location ("bs", "son", "shv", "sq"), or "" for another one.
std::string referenceLocationCode(const std::string& location);

/// The splits of `location` in `dataset` with the members of the reference's files in `dir`:
/// every keyframe of the location in the dataset's walk order, the ones in a file with that file's
/// role, the others "dropped" (queries the reference's 9 m filter removed; dropped_from "train"
/// for a boston-seaport one before day `settings.train_days`, else "test"). settings'
/// validation_draw becomes Imported. Each row's index must name an infos entry whose token is a
/// keyframe of the location here at the row's position (float32, within 1 mm); rows without an
/// index are matched by position. Throws lcpr::Error naming the file and the row for a missing or
/// malformed file, an index out of range, a sample in two files or a position that disagrees.
SplitsFile importReferenceSplits(const NuScenesDataset& dataset, const std::string& location,
                                 const std::filesystem::path& dir, SplitSettings settings);

}  // namespace lcpr::cli
