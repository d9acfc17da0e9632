// PythonRandom and PythonIntSet against CPython itself (Debian's /usr/bin/python3): the generator,
// getrandbits, _randbelow, sample (both branches) and the iteration order of sets built and
// differenced as the reference's split script builds them, over many sizes, including sets large
// enough to resize many times and differences that take either branch.
#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/PythonIntSet.hpp"
#include "core/PythonRandom.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

std::string joined(const std::vector<std::int64_t>& v) {
  std::ostringstream s;
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? " " : "") << v[i];
  return s.str();
}

TEST(PythonRandom, GeneratorBitsAndRandbelowEqualCPython) {
  const auto r = test::runPython(R"PY(
import random
out = []
for seed in (0, 1, 2, 12345, 2**32 + 7, 2**63 + 5):
    random.seed(seed)
    out.append(" ".join(str(random.getrandbits(32)) for _ in range(700)))
    out.append(" ".join(str(random.getrandbits(k)) for k in (1, 5, 31, 33, 48, 64)))
    out.append(" ".join(str(random._inst._randbelow(n)) for n in (1, 2, 3, 7, 1000, 2**31 + 1, 10**12)))
print("\n".join(out))
)PY");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ostringstream expect;
  for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{2}, std::uint64_t{12345},
                             (std::uint64_t{1} << 32) + 7, (std::uint64_t{1} << 63) + 5}) {
    PythonRandom g(seed);
    for (int i = 0; i < 700; ++i) expect << (i ? " " : "") << g.getrandbits(32);  // crosses a twist
    expect << "\n";
    int i = 0;
    for (int k : {1, 5, 31, 33, 48, 64}) expect << (i++ ? " " : "") << g.getrandbits(k);
    expect << "\n";
    i = 0;
    for (std::uint64_t n : {std::uint64_t{1}, std::uint64_t{2}, std::uint64_t{3}, std::uint64_t{7},
                            std::uint64_t{1000}, (std::uint64_t{1} << 31) + 1, std::uint64_t{1000000000000}})
      expect << (i++ ? " " : "") << g.randbelow(n);
    expect << "\n";
  }
  EXPECT_EQ(r.output, expect.str());
}

TEST(PythonRandom, SampleEqualsCPythonInBothBranches) {
  // (n, k) pairs on both sides of the pool / set decision, and one draw after another from the
  // same generator, as the reference's two draws are.
  const std::vector<std::pair<std::size_t, std::size_t>> cases = {
      {1, 1},    {5, 0},    {10, 3},   {21, 5},     {22, 5},      {40, 10},   {100, 6},
      {100, 25}, {292, 73}, {300, 80}, {1000, 250}, {4011, 1002}, {5000, 10}, {3308, 330}};
  std::ostringstream spec;
  for (const auto& [n, k] : cases) spec << n << "," << k << " ";
  const auto r = test::runPython(R"PY(
import random, sys
random.seed(1)
for c in sys.argv[1].split():
    n, k = (int(v) for v in c.split(","))
    population = [3 * i + 1 for i in range(n)]
    print(" ".join(str(v) for v in random.sample(population, k)))
)PY",
                                 {spec.str()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  PythonRandom g(1);
  std::string expect;
  bool pool = false, set = false;
  for (const auto& [n, k] : cases) {
    std::vector<std::int64_t> population;
    for (std::size_t i = 0; i < n; ++i) population.push_back(3 * static_cast<std::int64_t>(i) + 1);
    (PythonRandom::samplesFromPool(n, k) ? pool : set) = true;
    expect += joined(g.sample(population, k)) + "\n";
  }
  EXPECT_TRUE(pool && set) << "both branches must be exercised";
  EXPECT_EQ(r.output, expect);
}

TEST(PythonIntSet, IterationOrderOfSetsAndDifferencesEqualsCPython) {
  // Populations like the reference's: set(indices) - set(database indices), with the indices
  // ascending (np.where) or in another order, the database a thin or a thick subset, from tens to
  // tens of thousands of elements (many resizes; both branches of set_difference; the dummy
  // clean-up after a copy-and-discard).
  std::mt19937_64 rng(5);
  struct Case {
    std::vector<std::int64_t> a, b;
  };
  std::vector<Case> cases;
  for (std::size_t n : {3u, 9u, 40u, 300u, 1000u, 5000u, 22103u, 60000u}) {
    for (double keep_b : {0.02, 0.2, 0.45, 0.9}) {
      Case c;
      const std::int64_t offset = static_cast<std::int64_t>(rng() % 1000);
      for (std::size_t i = 0; i < n; ++i) {
        const std::int64_t v = offset + static_cast<std::int64_t>(i);
        c.a.push_back(v);
        if (std::uniform_real_distribution<double>(0, 1)(rng) < keep_b) c.b.push_back(v);
      }
      // Some values of b outside a, as the database holds training-day samples.
      for (int j = 0; j < 5; ++j) c.b.push_back(offset + static_cast<std::int64_t>(n) + 7 * j);
      if (n == 1000) std::shuffle(c.a.begin(), c.a.end(), rng);
      cases.push_back(std::move(c));
    }
  }
  test::TempDir dir;
  std::string input;
  for (const Case& c : cases) input += joined(c.a) + "\n" + joined(c.b) + "\n";
  test::writeText(dir / "sets.txt", input);
  const auto r = test::runPython(R"PY(
import sys
lines = open(sys.argv[1]).read().split("\n")
out = []
for i in range(0, len(lines) - 1, 2):
    a = [int(v) for v in lines[i].split()]
    b = [int(v) for v in lines[i + 1].split()]
    out.append(" ".join(str(v) for v in list(set(a))))
    out.append(" ".join(str(v) for v in list(set(a) - set(b))))
print("\n".join(out))
)PY",
                                 {(dir / "sets.txt").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output.substr(0, 2000);
  std::string expect;
  for (const Case& c : cases) {
    const PythonIntSet a = PythonIntSet::fromSequence(c.a), b = PythonIntSet::fromSequence(c.b);
    expect += joined(a.toList()) + "\n" + joined(PythonIntSet::difference(a, b).toList()) + "\n";
  }
  const std::size_t at =
      std::mismatch(expect.begin(), expect.end(), r.output.begin(), r.output.end()).first - expect.begin();
  EXPECT_EQ(r.output.size(), expect.size());
  EXPECT_EQ(at, expect.size()) << "first difference at character " << at << ": '"
                               << expect.substr(at > 40 ? at - 40 : 0, 80) << "' vs '"
                               << r.output.substr(at > 40 ? at - 40 : 0, 80) << "'";
}

TEST(PythonIntSet, MembershipAndDiscard) {
  PythonIntSet s = PythonIntSet::fromSequence({5, 13, 21, 5, 0});
  EXPECT_EQ(s.size(), 4u);
  EXPECT_TRUE(s.contains(0));
  EXPECT_TRUE(s.contains(21));
  EXPECT_FALSE(s.contains(29));
  s.discard(13);
  s.discard(99);
  EXPECT_EQ(s.size(), 3u);
  EXPECT_FALSE(s.contains(13));
  EXPECT_TRUE(s.contains(21));  // beyond the dummy on the same probe path
  s.add(13);
  EXPECT_TRUE(s.contains(13));
}

}  // namespace
}  // namespace lcpr
