#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/PlaceXY.hpp"
#include "core/SplitRole.hpp"
#include "data/SampleRecord.hpp"

namespace lcpr {

/// The samples an evaluation describes: the database and one query set of a splits file
/// (`lcpr prepare`), joined with their records in the dataroot, with positions and day/night.
struct EvalSamples {
  std::filesystem::path dataroot;     ///< where the sensor files are
  std::filesystem::path splits_path;  ///< the splits file read
  std::string location;               ///< the splits' location
  SplitRole query_role = SplitRole::Test;
  std::vector<SampleRecord> database;  ///< role "database", in splits order
  std::vector<SampleRecord> queries;   ///< role `query_role`, in splits order
  std::vector<PlaceXY> database_xy;    ///< the splits' positions (metres), one per database sample
  std::vector<PlaceXY> query_xy;       ///< one per query
  /// 1 where the sample's scene was driven at night: its description contains "night" (any case),
  /// the rule that separates nuScenes' singapore-hollandvillage night drives and the one `lcpr
  /// synth` follows ("Night, ..."). One flag per query / database sample.
  std::vector<std::uint8_t> query_night, database_night;

  std::size_t nightQueries() const;

  /// Reads the splits file and the dataroot's tables of its location (the splits' table
  /// versions). Throws lcpr::Error naming the file: no such location in the dataroot, a token of
  /// the splits file missing from the tables, no database sample, no query of the role.
  static EvalSamples load(const std::filesystem::path& dataroot, const std::filesystem::path& splits,
                          SplitRole query_role);
};

}  // namespace lcpr
