#pragma once
#include <cstdint>

namespace lcpr {

/// The split protocol's settings (LCPR_SPEC.md "Data organisation"); the defaults are the reference's.
struct SplitSettings {
  double database_spacing_m = 1.0;  ///< a sample joins the database if farther than this from every kept one
  double positive_radius_m = 9.0;   ///< a query is dropped unless a database sample is closer than this
  double train_days = 105.0;        ///< training location: queries with day < this are training queries
  double validation_fraction = 0.25;  ///< of the later queries, floor(n * this) become validation queries
  std::uint64_t validation_seed = 1;  ///< salt of the validation key (core/TokenHash.hpp validationKey)
  bool location_trains = true;  ///< false: a test-only location, every non-database sample is a test query
  /// Round x, y and timestamps to float32 before use, as the reference's numpy float32 arrays do
  /// (timestamps ~1.5e15 us become multiples of 2^27 us, about 134 s), so that the day-105
  /// boundary falls where the reference's does. false: exact int64 time and float64 positions.
  bool reference_float32 = true;
};

}  // namespace lcpr
