#include "train/TrainRng.hpp"

#include <limits>
#include <sstream>

#include "core/Error.hpp"

namespace lcpr {

std::uint64_t TrainRng::below(std::uint64_t n) {
  if (n == 0) throw Error("TrainRng::below: empty range");
  // Accept draws below the largest multiple of n, so each residue is equally likely.
  const std::uint64_t limit =
      std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t v = engine_();
  while (v >= limit) v = engine_();
  return v % n;
}

std::vector<std::size_t> TrainRng::permutation(std::size_t n) {
  std::vector<std::size_t> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = i;
  for (std::size_t i = n; i > 1; --i) std::swap(p[i - 1], p[below(i)]);
  return p;
}

std::string TrainRng::state() const {
  std::ostringstream out;
  out << engine_;
  return out.str();
}

void TrainRng::setState(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::mt19937_64 e;
  in >> e;
  if (in.fail()) throw Error::at(source, "the random generator state is not an mt19937_64 state");
  in >> std::ws;
  if (!in.eof()) throw Error::at(source, "the random generator state has trailing text");
  engine_ = e;
}

}  // namespace lcpr
