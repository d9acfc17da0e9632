#pragma once
// The reference's database / query protocol (docs/PROTOCOL.md "Data organisation"; the reference's
// tools/gen_index.py), torch-free and file-free. Order of operations, as in the reference:
//   1. database: walk the samples in order; keep one if it is farther than database_spacing_m
//      from every sample kept so far (the first sample is always kept);
//   2. queries = the other samples. Training location: day = (t - min t) / 86400e6 over all
//      samples of the location; day < train_days -> training query; the rest (n of them) are
//      split: int(n * validation_fraction) of them drawn -> validation, the others -> test.
//      Test-only location: every query -> test; a sampled location (singapore-queenstown):
//      int(n * sampled_train_fraction) of its queries drawn -> training, the others -> test;
//   3. a query is dropped if no database sample lies closer than positive_radius_m.
// The draw is the reference's by default: random.seed(validation_seed), random.sample over
// list(set(indices) - set(database indices)) in CPython's set order (ValidationDraw::Reference;
// the reference draws the boston-seaport validation first, then the singapore-queenstown
// training queries from the same generator: pass one PythonRandom to both runs). The token-hash
// rule (ValidationDraw::TokenHash) is independent of the input order and of other locations.
#include <cstdint>
#include <string>
#include <vector>

#include "core/PythonRandom.hpp"
#include "core/SplitResult.hpp"
#include "core/SplitSample.hpp"
#include "core/SplitSettings.hpp"

namespace lcpr {

struct SplitProtocol {
  /// Runs the protocol on the samples of one location, in walk order (scene by scene, each along
  /// `next`): index i is the sample's index in the reference's per-location arrays. `draws`: the
  /// generator the reference draw continues (several locations in the reference's order); null:
  /// a fresh PythonRandom(validation_seed). Throws lcpr::Error for invalid settings, a
  /// non-finite position or a duplicate token.
  static SplitResult run(const std::vector<SplitSample>& samples, const SplitSettings& settings,
                         PythonRandom* draws = nullptr);

  /// The reference's draw: random.sample(list(set(candidates) - set(database)), int(n *
  /// fraction)) with n the size of that difference; candidates and database in the order the
  /// reference builds its sets from (ascending indices). Returns the drawn indices.
  static std::vector<std::int64_t> referenceDraw(const std::vector<std::int64_t>& candidates,
                                                 const std::vector<std::int64_t>& database, double fraction,
                                                 PythonRandom& draws);

  /// Step 1 on positions (metres, any order given is the walk order): indices of the kept samples.
  static std::vector<std::size_t> selectDatabase(const std::vector<double>& x, const std::vector<double>& y,
                                                 double spacing_m);

  /// Step 2's validation draw: of `tokens`, the indices of the floor(n * fraction) with the
  /// smallest (validationKey(token, seed), token), ascending. Depends only on the set of tokens.
  static std::vector<std::size_t> selectValidation(const std::vector<std::string>& tokens, double fraction,
                                                   std::uint64_t seed);
};

}  // namespace lcpr
