#pragma once
// CPython's set of non-negative ints, emulated for its iteration order: the reference's split
// script turns sets into lists (list(set(a) - set(b))) and samples from those lists, so which
// queries it draws depends on the order in which CPython's hash table holds them. For ints below
// 2^61 - 1, hash(i) = i. The table (Objects/setobject.c, CPython 3.7 to 3.12): 8 slots at first,
// a probe looks at slot i and the 9 after it when they exist, then jumps to
// (5 i + 1 + perturb) & mask with perturb >>= 5; a set grows to the smallest power of two above
// 4 x used (2 x above 50000) when 5 x fill reaches 3 x mask; set(a) - set(b) copies a and
// discards b's entries when a has more than 4 x as many, else adds a's entries missing from b to
// a new set; a difference update that leaves more than mask / 4 dummies is resized.
// docs/REFERENCE_PROTOCOL.md has the details.
#include <cstdint>
#include <vector>

namespace lcpr {

class PythonIntSet {
 public:
  PythonIntSet();
  /// set(iterable): the values added in order.
  static PythonIntSet fromSequence(const std::vector<std::int64_t>& values);
  /// a - b (set_difference).
  static PythonIntSet difference(const PythonIntSet& a, const PythonIntSet& b);

  void add(std::int64_t value);
  bool contains(std::int64_t value) const;
  /// Removes `value` if present, leaving a dummy slot (set.discard).
  void discard(std::int64_t value);
  std::size_t size() const { return used_; }
  /// list(set): the values in table order.
  std::vector<std::int64_t> toList() const;

 private:
  static constexpr std::int64_t kEmpty = -1, kDummy = -2;
  /// set_table_resize: the smallest power of two above `min_used` (at least 8), entries
  /// re-inserted in table order.
  void resize(std::size_t min_used);
  /// set_insert_clean into a table without dummies.
  static void insertClean(std::vector<std::int64_t>& table, std::size_t mask, std::int64_t value);
  /// The slot holding `value`, or the empty slot that ends its probe sequence.
  std::size_t lookup(std::int64_t value) const;
  /// set_merge of `other` into this (empty) set, as set_copy does it.
  void mergeFrom(const PythonIntSet& other);
  /// set_difference_update_internal with a set.
  void differenceUpdate(const PythonIntSet& other);

  std::vector<std::int64_t> table_;
  std::size_t mask_ = 7, fill_ = 0, used_ = 0;
};

}  // namespace lcpr
