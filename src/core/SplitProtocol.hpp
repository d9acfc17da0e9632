#pragma once
// The reference's database / query protocol (LCPR_SPEC.md "Data organisation"; the reference's
// tools/gen_index.py), torch-free and file-free. Order of operations, as in the reference:
//   1. database: walk the samples in order; keep one if it is farther than database_spacing_m
//      from every sample kept so far (the first sample is always kept);
//   2. queries = the other samples. Training location: day = (t - min t) / 86400e6 over all
//      samples of the location; day < train_days -> training query; the rest (n of them) are
//      split: the floor(n * validation_fraction) with the smallest validationKey(token, seed)
//      (ties by token) -> validation, the others -> test. Test-only location: every query -> test;
//   3. a query is dropped if no database sample lies closer than positive_radius_m.
// The reference draws step 2's validation set with Python's random.sample (seed 1), which C++
// cannot reproduce; the key rule above is deterministic and independent of the input order.
#include <cstdint>
#include <string>
#include <vector>

#include "core/SplitResult.hpp"
#include "core/SplitSample.hpp"
#include "core/SplitSettings.hpp"

namespace lcpr {

struct SplitProtocol {
  /// Runs the protocol on the samples of one location, in walk order (scene by scene, each along
  /// `next`). Throws lcpr::Error for invalid settings, a non-finite position or a duplicate token.
  static SplitResult run(const std::vector<SplitSample>& samples, const SplitSettings& settings);

  /// Step 1 on positions (metres, any order given is the walk order): indices of the kept samples.
  static std::vector<std::size_t> selectDatabase(const std::vector<double>& x, const std::vector<double>& y,
                                                 double spacing_m);

  /// Step 2's validation draw: of `tokens`, the indices of the floor(n * fraction) with the
  /// smallest (validationKey(token, seed), token), ascending. Depends only on the set of tokens.
  static std::vector<std::size_t> selectValidation(const std::vector<std::string>& tokens, double fraction,
                                                   std::uint64_t seed);
};

}  // namespace lcpr
