// .npy files against NumPy itself (/usr/bin/python3), both ways, and malformed files.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "core/Error.hpp"
#include "data/NpyArray.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

TEST(NpyArray, NumpyReadsWhatWeWrite) {
  test::TempDir tmp;
  std::vector<float> f(3 * 256);
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = 0.001f * float(i) - 0.3f;
  writeNpy(tmp / "f4.npy", f, {3, 256});
  writeNpy(tmp / "f8.npy", std::vector<double>{1.5, -2.25, 1e300, 0.1}, {2, 2});
  writeNpy(tmp / "i8.npy", std::vector<std::int64_t>{1533151603547590LL, -1, 0}, {3});
  writeNpy(tmp / "empty.npy", std::vector<float>{}, {0, 256});
  writeNpy(tmp / "scalar.npy", std::vector<double>{42.0}, {});
  const std::string script = R"PY(
import sys, numpy as np
d = sys.argv[1]
f = np.load(d + '/f4.npy'); assert f.dtype == np.float32 and f.shape == (3, 256), (f.dtype, f.shape)
want = (np.float32(0.001) * np.arange(768, dtype=np.float32) - np.float32(0.3)).reshape(3, 256)
assert np.array_equal(f, want), abs(f - want).max()
g = np.load(d + '/f8.npy'); assert g.dtype == np.float64 and g.tolist() == [[1.5, -2.25], [1e300, 0.1]]
i = np.load(d + '/i8.npy'); assert i.dtype == np.int64 and i.tolist() == [1533151603547590, -1, 0]
e = np.load(d + '/empty.npy'); assert e.shape == (0, 256) and e.dtype == np.float32
s = np.load(d + '/scalar.npy'); assert s.shape == () and float(s) == 42.0
print('ok')
)PY";
  const test::CommandResult r = test::runPython(script, {tmp.path().string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ok"), std::string::npos) << r.output;
}

TEST(NpyArray, WeReadWhatNumpyWrites) {
  test::TempDir tmp;
  const std::string script = R"PY(
import sys, numpy as np
d = sys.argv[1]
np.save(d + '/f4.npy', (np.arange(512, dtype=np.float32) / 7).reshape(2, 256))
np.save(d + '/f8.npy', np.array([[1.0, 2.0], [3.5, -4.0], [1e-300, 7.0]]))
np.save(d + '/i8.npy', np.array([5, -6, 2**62], dtype=np.int64))
np.save(d + '/one.npy', np.array([3.25], dtype=np.float32))
np.lib.format.write_array(open(d + '/v2.npy', 'wb'), np.ones((2, 3), np.float32), version=(2, 0))
np.save(d + '/fortran.npy', np.asfortranarray(np.ones((3, 2), np.float32)))
np.save(d + '/big.npy', np.ones(4, dtype='>f4'))
np.save(d + '/i4.npy', np.ones(4, dtype=np.int32))
np.save(d + '/obj.npy', np.array([{'a': 1}], dtype=object), allow_pickle=True)
print('ok')
)PY";
  const test::CommandResult r = test::runPython(script, {tmp.path().string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const NpyArray f = readNpy(tmp / "f4.npy");
  EXPECT_EQ(f.dtype, NpyDtype::Float32);
  EXPECT_EQ(f.shape, (std::vector<std::uint64_t>{2, 256}));
  const std::vector<float> fv = f.toFloat32();
  for (std::size_t i = 0; i < fv.size(); ++i) ASSERT_EQ(fv[i], float(i) / 7.0f) << i;
  const NpyArray g = readNpy(tmp / "f8.npy");
  EXPECT_EQ(g.shape, (std::vector<std::uint64_t>{3, 2}));
  EXPECT_EQ(g.toFloat64(), (std::vector<double>{1.0, 2.0, 3.5, -4.0, 1e-300, 7.0}));
  EXPECT_EQ(readNpy(tmp / "i8.npy").toInt64(), (std::vector<std::int64_t>{5, -6, std::int64_t{1} << 62}));
  EXPECT_THROW(g.toInt64(), Error);
  const NpyArray one = readNpy(tmp / "one.npy");
  EXPECT_EQ(one.shape, (std::vector<std::uint64_t>{1}));
  EXPECT_EQ(one.toFloat64(), (std::vector<double>{3.25}));
  EXPECT_EQ(readNpy(tmp / "v2.npy").count(), 6u);

  const auto error = [&](const char* file) {
    try {
      readNpy(tmp / file);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
      return std::string(e.what());
    }
    ADD_FAILURE() << file << " was accepted";
    return std::string();
  };
  EXPECT_NE(error("fortran.npy").find("Fortran"), std::string::npos);
  EXPECT_NE(error("big.npy").find("big-endian"), std::string::npos);
  EXPECT_NE(error("i4.npy").find("not supported"), std::string::npos);
  EXPECT_NE(error("obj.npy").find("not supported"), std::string::npos);
}

std::string parseError(const std::string& bytes) {
  try {
    parseNpy(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), "bad.npy");
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("bad.npy", 0), 0u) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << bytes;
  return {};
}

std::string npyWithHeader(const std::string& header, std::size_t data_bytes) {
  std::string b = "\x93NUMPY\x01";
  b += '\0';
  b += static_cast<char>(header.size() & 0xff);
  b += static_cast<char>(header.size() >> 8);
  return b + header + std::string(data_bytes, '\0');
}

TEST(NpyArray, MalformedFilesAreErrors) {
  EXPECT_NE(parseError("").find("bad magic"), std::string::npos);
  EXPECT_NE(parseError("PK\x03\x04 not npy at all").find("bad magic"), std::string::npos);
  EXPECT_NE(parseError(std::string("\x93NUMPY\x07\x00\x10\x00", 10)).find("version 7"), std::string::npos);
  EXPECT_NE(
      parseError(npyWithHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", 0).substr(0, 30))
          .find("truncated"),
      std::string::npos);
  const std::string ok = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }\n";
  EXPECT_NO_THROW(parseNpy(reinterpret_cast<const std::uint8_t*>(npyWithHeader(ok, 24).data()),
                           10 + ok.size() + 24, "x"));
  EXPECT_NE(parseError(npyWithHeader(ok, 23)).find("truncated"), std::string::npos);
  EXPECT_NE(parseError(npyWithHeader(ok, 25)).find("needs 24"), std::string::npos);
  EXPECT_NE(parseError(npyWithHeader("{'descr': '<f4', 'shape': (2,), }", 8)).find("lacks"),
            std::string::npos);
  EXPECT_NE(parseError(npyWithHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (-2,), }", 8))
                .find("non-negative"),
            std::string::npos);
  EXPECT_NE(
      parseError(npyWithHeader(
                     "{'descr': '<f4', 'fortran_order': False, 'shape': (4294967296, 4294967296, 16), }", 0))
          .find("overflow"),
      std::string::npos);
  EXPECT_NE(
      parseError(npyWithHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), 'extra': 1}", 8))
          .find("unexpected"),
      std::string::npos);
  EXPECT_NE(parseError(npyWithHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (2,) 'x'", 8))
                .find("expected"),
            std::string::npos);
  EXPECT_NE(parseError(npyWithHeader("{'descr: '<f4'", 8)).find("header"), std::string::npos);
  EXPECT_NE(parseError(npyWithHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (1,)} trailing", 4))
                .find("after"),
            std::string::npos);
}

TEST(NpyArray, RoundTripInMemory) {
  const std::vector<double> v{1, 2, 3, 4, 5, 6};
  const std::vector<std::uint8_t> b = encodeNpy(NpyDtype::Float64, {3, 2}, v.data());
  EXPECT_EQ((b.size() - 6 * 8) % 64, 0u);  // NumPy's data alignment
  const NpyArray a = parseNpy(b.data(), b.size(), "mem");
  EXPECT_EQ(a.shape, (std::vector<std::uint64_t>{3, 2}));
  EXPECT_EQ(a.toFloat64(), v);
  EXPECT_EQ(a.toFloat32(), (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

}  // namespace
}  // namespace lcpr
