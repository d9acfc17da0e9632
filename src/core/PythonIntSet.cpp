#include "core/PythonIntSet.hpp"

#include "core/Error.hpp"

namespace lcpr {
namespace {

constexpr std::size_t kLinearProbes = 9;
constexpr int kPerturbShift = 5;
constexpr std::size_t kMinSize = 8;
constexpr std::int64_t kMaxValue = (std::int64_t{1} << 61) - 2;  // hash(i) = i below 2^61 - 1

std::size_t hashOf(std::int64_t v) {
  if (v < 0 || v > kMaxValue)
    throw Error("PythonIntSet: value " + std::to_string(v) + " is outside 0 .. 2^61 - 2");
  return static_cast<std::size_t>(v);
}

}  // namespace

PythonIntSet::PythonIntSet() : table_(kMinSize, kEmpty) {}

PythonIntSet PythonIntSet::fromSequence(const std::vector<std::int64_t>& values) {
  PythonIntSet s;
  for (std::int64_t v : values) s.add(v);
  return s;
}

void PythonIntSet::insertClean(std::vector<std::int64_t>& table, std::size_t mask, std::int64_t value) {
  std::size_t perturb = hashOf(value);
  std::size_t i = perturb & mask;
  for (;;) {
    if (table[i] == kEmpty) {
      table[i] = value;
      return;
    }
    if (i + kLinearProbes <= mask) {
      for (std::size_t j = 1; j <= kLinearProbes; ++j)
        if (table[i + j] == kEmpty) {
          table[i + j] = value;
          return;
        }
    }
    perturb >>= kPerturbShift;
    i = (i * 5 + 1 + perturb) & mask;
  }
}

void PythonIntSet::resize(std::size_t min_used) {
  std::size_t size = kMinSize;
  while (size <= min_used) size <<= 1;
  std::vector<std::int64_t> table(size, kEmpty);
  for (std::int64_t v : table_)
    if (v >= 0) insertClean(table, size - 1, v);
  table_ = std::move(table);
  mask_ = size - 1;
  fill_ = used_;
}

std::size_t PythonIntSet::lookup(std::int64_t value) const {
  std::size_t perturb = hashOf(value);
  std::size_t i = perturb & mask_;
  for (;;) {
    const std::size_t probes = i + kLinearProbes <= mask_ ? kLinearProbes : 0;
    for (std::size_t j = 0; j <= probes; ++j) {
      const std::int64_t v = table_[i + j];
      if (v == kEmpty || v == value) return i + j;
    }
    perturb >>= kPerturbShift;
    i = (i * 5 + 1 + perturb) & mask_;
  }
}

void PythonIntSet::add(std::int64_t value) {
  // set_add_entry: the probe runs to an empty slot (the value may lie beyond dummies); the value
  // goes into the first dummy seen, else into that empty slot.
  std::size_t perturb = hashOf(value);
  std::size_t i = perturb & mask_;
  std::size_t freeslot = SIZE_MAX;
  for (;;) {
    const std::size_t probes = i + kLinearProbes <= mask_ ? kLinearProbes : 0;
    for (std::size_t j = 0; j <= probes; ++j) {
      const std::size_t slot = i + j;
      const std::int64_t v = table_[slot];
      if (v == kEmpty) {
        if (freeslot != SIZE_MAX) {
          table_[freeslot] = value;
          ++used_;
          return;
        }
        table_[slot] = value;
        ++fill_;
        ++used_;
        if (fill_ * 5 >= mask_ * 3) resize(used_ > 50000 ? used_ * 2 : used_ * 4);
        return;
      }
      if (v == value) return;
      if (v == kDummy && freeslot == SIZE_MAX) freeslot = slot;
    }
    perturb >>= kPerturbShift;
    i = (i * 5 + 1 + perturb) & mask_;
  }
}

bool PythonIntSet::contains(std::int64_t value) const {
  return table_[lookup(value)] == value;
}

void PythonIntSet::discard(std::int64_t value) {
  const std::size_t slot = lookup(value);
  if (table_[slot] != value) return;
  table_[slot] = kDummy;
  --used_;
}

std::vector<std::int64_t> PythonIntSet::toList() const {
  std::vector<std::int64_t> out;
  out.reserve(used_);
  for (std::int64_t v : table_)
    if (v >= 0) out.push_back(v);
  return out;
}

void PythonIntSet::mergeFrom(const PythonIntSet& other) {
  if (other.used_ == 0) return;
  // One resize up front (set_merge), then: the same table size and no dummies -> the same
  // layout; else clean insertions in the other's table order.
  if ((fill_ + other.used_) * 5 >= mask_ * 3) resize((used_ + other.used_) * 2);
  if (fill_ == 0 && mask_ == other.mask_ && other.fill_ == other.used_) {
    table_ = other.table_;
    fill_ = other.fill_;
    used_ = other.used_;
    return;
  }
  if (fill_ == 0) {
    fill_ = used_ = other.used_;
    for (std::int64_t v : other.table_)
      if (v >= 0) insertClean(table_, mask_, v);
    return;
  }
  for (std::int64_t v : other.table_)
    if (v >= 0) add(v);
}

void PythonIntSet::differenceUpdate(const PythonIntSet& other) {
  // Which of other's values are discarded does not depend on the order they are visited in (the
  // intersection shortcut for a much larger `other` visits fewer, with the same effect).
  for (std::int64_t v : other.table_)
    if (v >= 0) discard(v);
  if (fill_ - used_ > mask_ / 4) resize(used_ > 50000 ? used_ * 2 : used_ * 4);
}

PythonIntSet PythonIntSet::difference(const PythonIntSet& a, const PythonIntSet& b) {
  PythonIntSet result;
  if ((a.used_ >> 2) > b.used_) {  // set_copy_and_difference
    result.mergeFrom(a);
    result.differenceUpdate(b);
    return result;
  }
  for (std::int64_t v : a.table_)
    if (v >= 0 && !b.contains(v)) result.add(v);
  return result;
}

}  // namespace lcpr
