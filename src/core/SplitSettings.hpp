#pragma once
#include <cstdint>

namespace lcpr {

/// How the validation queries (and a sampled location's training queries) are drawn.
enum class ValidationDraw {
  /// The reference's: random.seed(validation_seed), then random.sample over CPython's iteration
  /// order of set(later indices) - set(database indices) (core/PythonRandom, core/PythonIntSet).
  Reference,
  /// The floor(n * fraction) smallest splitMix64(fnv1a64(token) ^ splitMix64(seed)): independent
  /// of the input order and of other locations.
  TokenHash,
  /// Not drawn here: the members come from the reference's own prepared files (bs_db.npy, ...,
  /// nuscenes_infos-*.pkl; lcpr prepare --from-reference). SplitProtocol refuses it.
  Imported,
};

/// The split protocol's settings (docs/PROTOCOL.md "Data organisation"); the defaults are the reference's.
struct SplitSettings {
  double database_spacing_m = 1.0;  ///< a sample joins the database if farther than this from every kept one
  double positive_radius_m = 9.0;   ///< a query is dropped unless a database sample is closer than this
  double train_days = 105.0;        ///< training location: queries with day < this are training queries
  double validation_fraction = 0.25;  ///< of the later queries, floor(n * this) become validation queries
  std::uint64_t validation_seed = 1;  ///< random.seed of the reference draw, or the salt of the token hash
  ValidationDraw validation_draw = ValidationDraw::Reference;
  bool location_trains = true;  ///< false: a test-only location, every non-database sample is a test query
  /// A location that does not train by the day rule (location_trains false) but has this fraction
  /// of its queries drawn as training queries, int(n * fraction), the rest test queries: the
  /// reference's singapore-queenstown (0.10). 0: none.
  double sampled_train_fraction = 0.0;
  /// Round x, y and timestamps to float32 before use, as the reference's numpy float32 arrays do
  /// (timestamps ~1.5e15 us become multiples of 2^27 us, about 134 s), so that the day-105
  /// boundary falls where the reference's does. false: exact int64 time and float64 positions.
  bool reference_float32 = true;
};

}  // namespace lcpr
