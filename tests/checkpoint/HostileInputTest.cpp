// Checkpoints from strangers: every malformed, truncated, forged or malicious file is an
// lcpr::Error naming the file and the problem; nothing is executed, nothing huge is allocated,
// nothing crashes.
#include <gtest/gtest.h>

#include <random>

#include "CheckpointTestUtil.hpp"
#include "CraftedFiles.hpp"
#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/Unpickler.hpp"
#include "core/Error.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;
using namespace std::string_literals;  // "..."s keeps embedded NUL bytes

using namespace test::crafted;

std::string errorOf(const Bytes& file, const std::string& name = "forged.pth") {
  try {
    CheckpointReader::parse(reinterpret_cast<const std::uint8_t*>(file.data()), file.size(), name);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string pickleErrorOf(const Bytes& pickle, const UnpickleLimits& limits = {}) {
  try {
    Unpickler::load(
        reinterpret_cast<const std::uint8_t*>(pickle.data()), pickle.size(), "forged.pkl",
        [](const Unpickler::StorageRef& r) { return torch::zeros({r.numel}); }, limits);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_ERROR(message, part)                                             \
  do {                                                                          \
    const std::string m_ = (message);                                           \
    EXPECT_NE(m_.find(part), std::string::npos) << "message: '" << m_ << "'";   \
    EXPECT_NE(m_.find("forged."), std::string::npos) << "no file name: " << m_; \
  } while (0)

Bytes fileBytes(const std::string& name) {
  auto v = test::readBytes(test::pytorchFiles() / name);
  return Bytes(v.begin(), v.end());
}

TEST(HostileInput, EmptyAndNonCheckpointFiles) {
  EXPECT_ERROR(errorOf(""), "empty file");
  EXPECT_ERROR(errorOf("hello world"), "not a PyTorch checkpoint");
  EXPECT_ERROR(errorOf("PK\x03\x04"), "corrupt zip archive");
  Bytes tar(600, '\0');
  tar.replace(257, 5, "ustar");
  EXPECT_ERROR(errorOf(tar), "tar archive");
  test::TempDir dir;
  try {
    CheckpointReader::read(dir / "missing.pth");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.pth"), std::string::npos);
  }
}

TEST(HostileInput, EveryTruncationIsAnError) {
  for (const char* name : {"views.pth", "views_legacy.pth", "values_legacy.pth", "values_protocol4.pth"}) {
    const Bytes full = fileBytes(name);
    ASSERT_EQ(errorOf(full), "") << name;
    for (std::size_t n = 0; n < full.size(); ++n) {
      const std::string e = errorOf(full.substr(0, n));
      ASSERT_NE(e, "") << name << " truncated to " << n << " bytes loaded";
      ASSERT_NE(e.find("forged.pth"), std::string::npos) << e;
    }
  }
  const Bytes big = fileBytes("small_reference_zip.pth");
  for (std::size_t n = 0; n < big.size(); n += 997) ASSERT_NE(errorOf(big.substr(0, n)), "") << n;
}

TEST(HostileInput, RandomBytesAndFlippedBytesNeverCrash) {
  std::mt19937 rng(5);
  for (int i = 0; i < 3000; ++i) {
    Bytes b(rng() % 600, '\0');
    for (char& c : b) c = static_cast<char>(rng());
    if (i % 3 == 1) b = "PK\x03\x04" + b;
    if (i % 3 == 2) b = Bytes("\x80\x02", 2) + b;
    const std::string e = errorOf(b);
    ASSERT_NE(e, "") << "random bytes loaded";
    ASSERT_NE(e.find("forged.pth"), std::string::npos) << e;
  }
  // Flipped bytes: either an error or a value (legacy storages carry no checksum), never a crash.
  for (const char* name : {"views.pth", "values_legacy.pth", "values_protocol4.pth", "dtypes.pth"}) {
    const Bytes full = fileBytes(name);
    for (int i = 0; i < 1500; ++i) {
      Bytes b = full;
      for (int k = 0; k < 1 + i % 3; ++k) b[rng() % b.size()] = static_cast<char>(rng());
      errorOf(b);
    }
  }
}

TEST(HostileInput, WrongMagicAndVersions) {
  Bytes legacy = fileBytes("views_legacy.pth");
  legacy[5] ^= 0x10;  // inside the magic number
  EXPECT_ERROR(errorOf(legacy), "invalid magic number");
  Bytes v = fileBytes("views_legacy.pth");
  v[18] = 0x05;  // protocol version 1001 (BININT2 e9 03) -> 773
  EXPECT_ERROR(errorOf(v), "legacy protocol version 773");
  EXPECT_ERROR(pickleErrorOf("\x80\x07N."), "pickle protocol 7");
}

TEST(HostileInput, GlobalsOutsideTheAllowListAreRefusedNotRun) {
  const fs::path marker = test::pytorchFiles() / "EXECUTED";
  for (const char* name : {"evil.pth", "evil_legacy.pth"}) {
    const std::string e = errorOf(fileBytes(name), std::string("forged.") + name);
    EXPECT_ERROR(e, "global 'posix.system' is not on the allow-list");
    EXPECT_ERROR(e, "nothing was executed");
  }
  EXPECT_FALSE(fs::exists(marker));
  test::TempDir dir;
  const fs::path m2 = dir / "ran";
  const Bytes sys = "cos\nsystem\n(X" + Bytes(1, static_cast<char>(6 + m2.string().size())) + Bytes(3, '\0') +
                    "touch " + m2.string() + "tR.";
  EXPECT_ERROR(errorOf(torchZip(kProto + sys)), "global 'os.system'");
  EXPECT_ERROR(pickleErrorOf(kProto + unicode("builtins") + unicode("exec") + "\x93."),
               "global 'builtins.exec'");
  EXPECT_ERROR(pickleErrorOf(kProto + "c__builtin__\neval\n."), "'__builtin__.eval'");
  EXPECT_ERROR(pickleErrorOf(kProto + "ctorch\nload\n."), "'torch.load'");
  EXPECT_ERROR(pickleErrorOf(kProto + "ctorch._utils\n_rebuild_device_tensor_from_numpy\n."),
               "not on the allow-list");
  EXPECT_ERROR(pickleErrorOf(kProto + "cnumpy.core.multiarray\nscalar\n."), "numpy objects");
  EXPECT_FALSE(fs::exists(m2));
  // Allow-listed names cannot be abused either.
  EXPECT_ERROR(pickleErrorOf(kProto + "ctorch\nFloatStorage\n)R."), "cannot be called");
  EXPECT_ERROR(pickleErrorOf(kProto + "c_codecs\nencode\n" + unicode("x") + unicode("rot13") + "\x86R."),
               "only as encode(str, 'latin1')");
  EXPECT_ERROR(pickleErrorOf(kProto + "}}" + unicode("a") + "K\x01sb."),
               "BUILD (setting attributes) on a dict");
  EXPECT_ERROR(pickleErrorOf(kProto + "ccollections\nOrderedDict\n" +
                             "]K\x01\x85"
                             "a\x85" +
                             "\x81."),
               "OrderedDict item is not a (key, value) pair");
  EXPECT_ERROR(pickleErrorOf(kProto + "i" + "os\nsystem\n."), "object construction");
  EXPECT_ERROR(pickleErrorOf(kProto + "\x82\x01."), "extension-registry");
  EXPECT_ERROR(errorOf(fileBytes("torchscript.pt")), "TorchScript");
}

TEST(HostileInput, HugeDeclaredSizesAllocateNothing) {
  Bytes b = kProto + "X";
  putLe(b, 0xfffffff0u, 4);
  EXPECT_ERROR(pickleErrorOf(b + "abc."), "declared length 4294967280 exceeds");
  Bytes b8 = kProto + "\x8e";
  putLe(b8, std::uint64_t{1} << 62, 8);
  EXPECT_ERROR(pickleErrorOf(b8 + "."), "exceeds");
  Bytes frame = Bytes("\x80\x04\x95", 3);
  putLe(frame, std::uint64_t{1} << 60, 8);
  EXPECT_ERROR(pickleErrorOf(frame + "N."), "exceeds");

  // A storage declared far larger than its record.
  const Bytes t = tensorPickle(long1(std::int64_t{1} << 40), int1(0), int1(4) + "\x85", int1(1) + "\x85");
  EXPECT_ERROR(errorOf(torchZip(kProto + t + ".", {{"0", Bytes(16, '\0')}})),
               "has 16 bytes, but the pickle declares");
  const Bytes t2 = tensorPickle(long1(std::int64_t{1} << 62), int1(0), int1(4) + "\x85", int1(1) + "\x85");
  EXPECT_ERROR(errorOf(torchZip(kProto + t2 + ".", {{"0", Bytes(16, '\0')}})), "overflows");

  // Zip records and directories larger than the file.
  Zip z = makeZip({{"archive/data.pkl", "\x80\x02N."}, {"archive/version", "3\n"}});
  Bytes huge = z.bytes;
  patchLe(huge, z.central[0] + 20, 0xfffffff0u, 4);
  patchLe(huge, z.central[0] + 24, 0xfffffff0u, 4);
  EXPECT_ERROR(errorOf(huge), "runs past the end");
  Bytes count = z.bytes;
  patchLe(count, z.eocd + 8, 0xfffe, 2);
  patchLe(count, z.eocd + 10, 0xfffe, 2);
  EXPECT_ERROR(errorOf(count), "cannot hold 65534 entries");
  Bytes cd = z.bytes;
  patchLe(cd, z.eocd + 16, 0x7ffffff0u, 4);
  EXPECT_ERROR(errorOf(cd), "central directory outside the file");

  // Legacy: a storage whose declared bytes are not in the file.
  Bytes legacy = fileBytes("views_legacy.pth");
  legacy.resize(legacy.size() - 8);
  EXPECT_ERROR(errorOf(legacy), "truncated: storage");
}

TEST(HostileInput, TensorViewsMustLieInsideTheirStorage) {
  auto file = [](const Bytes& size, const Bytes& stride, const Bytes& offset = int1(0)) {
    return torchZip(kProto + tensorPickle(int1(4), offset, size, stride) + ".", {{"0", Bytes(16, '\0')}});
  };
  EXPECT_EQ(errorOf(file(int1(4) + "\x85", int1(1) + "\x85")), "");
  EXPECT_ERROR(errorOf(file(int1(10) + "\x85", int1(1) + "\x85")), "too short for a tensor view");
  EXPECT_ERROR(errorOf(file(int1(2) + "\x85", int1(3) + "\x85", int1(1))), "too short");
  EXPECT_ERROR(errorOf(file(int1(1) + "\x85", int1(1) + "\x85", int1(4))), "too short");
  EXPECT_ERROR(errorOf(file(int1(2) + "\x85", intJ(-1) + "\x85")), "negative entry");
  EXPECT_ERROR(errorOf(file(int1(2) + int1(2) + "\x86", int1(1) + "\x85")), "2 dims but stride 1");
  EXPECT_ERROR(errorOf(file(long1(std::int64_t{1} << 40) + long1(std::int64_t{1} << 40) + "\x86",
                            long1(std::int64_t{1} << 40) + long1(std::int64_t{1} << 40) + "\x86")),
               "overflows");
  // A stride-0 (expanded) view is legal, as in PyTorch: it needs no more storage.
  EXPECT_EQ(errorOf(file(long1(std::int64_t{1} << 40) + "\x85", int1(0) + "\x85")), "");
  // An empty view may sit anywhere up to the end of the storage.
  EXPECT_EQ(errorOf(file(int1(0) + "\x85", int1(1) + "\x85", int1(4))), "");
  EXPECT_ERROR(errorOf(file(int1(0) + "\x85", int1(1) + "\x85", int1(5))), "too short");
  // The record a storage names must exist.
  EXPECT_ERROR(
      errorOf(torchZip(kProto + tensorPickle(int1(4), int1(0), int1(4) + "\x85", int1(1) + "\x85") + ".")),
      "storage record 'archive/data/0' is missing");
}

TEST(HostileInput, NestingCyclesAndBlowUpsAreBounded) {
  Bytes deep = kProto;
  for (int i = 0; i < 100000; ++i) deep += "]";
  for (int i = 0; i < 99999; ++i) deep += "a";
  EXPECT_ERROR(pickleErrorOf(deep + "."), "nested deeper than 256");
  Bytes tuples = kProto + "N";
  for (int i = 0; i < 100000; ++i) tuples += "\x85";
  EXPECT_ERROR(pickleErrorOf(tuples + "."), "nested deeper than 256");
  EXPECT_ERROR(pickleErrorOf(kProto + "}" + tuples.substr(2) + "Ns."), "dict key nested deeper");
  EXPECT_ERROR(pickleErrorOf(kProto + "]q\x00h\x00"
                                      "a."s),
               "cycle");
  EXPECT_ERROR(pickleErrorOf(kProto + "}q\x00"s + unicode("me") + "h\x00s."s), "cycle");
  Bytes laughs = kProto + "]";
  for (int i = 0; i < 40; ++i) laughs += "q\x00h\x00\x86"s;
  EXPECT_ERROR(pickleErrorOf(laughs + "."), "values in the result (limit)");
  Bytes marks = kProto;
  for (int i = 0; i < 10000; ++i) marks += "(";
  UnpickleLimits small;
  small.max_stack = 5000;
  EXPECT_ERROR(pickleErrorOf(marks + ".", small), "too many MARKs");
  Bytes many = kProto + "]";
  for (int i = 0; i < 10000; ++i) many += "Na";
  small.max_objects = 1000;
  EXPECT_ERROR(pickleErrorOf(many + ".", small), "more than 1000 objects");
  Bytes memo = kProto + "N";
  for (int i = 0; i < 3000; ++i) memo += "\x94";
  small.max_memo = 2000;
  EXPECT_ERROR(pickleErrorOf(memo + ".", small), "memo entries");
}

TEST(HostileInput, MalformedOpcodeStreams) {
  EXPECT_ERROR(pickleErrorOf(kProto + "a."), "stack underflow");
  EXPECT_ERROR(pickleErrorOf(kProto + "."), "stack underflow");
  EXPECT_ERROR(pickleErrorOf(kProto + "(N"
                                      "a."),
               "stack underflow");  // APPEND across a MARK
  EXPECT_ERROR(pickleErrorOf(kProto + "h\x05."), "memo entry 5 is read before it is written");
  EXPECT_ERROR(pickleErrorOf(kProto + "N"), "truncated");
  EXPECT_ERROR(pickleErrorOf(kProto + "\xff."), "0xff is not a pickle opcode");
  EXPECT_ERROR(pickleErrorOf(kProto + "NNa."), "APPEND to a None");
  EXPECT_ERROR(pickleErrorOf(kProto + "}]Ns."), "unhashable dict key of type list");
  EXPECT_ERROR(pickleErrorOf(kProto + "(NNNu."), "stack underflow");
  EXPECT_ERROR(pickleErrorOf(kProto + "}(NNNu."), "odd number");
  EXPECT_ERROR(pickleErrorOf(kProto + "I12x\n."), "not an int64");
  EXPECT_ERROR(pickleErrorOf(kProto + "\x8f."), "a set");
  EXPECT_ERROR(pickleErrorOf(kProto + "NQ."), "persistent id is a None");
  EXPECT_ERROR(pickleErrorOf(kProto + "N)R."), "REDUCE on a None");
  EXPECT_EQ(pickleErrorOf("I01\nI00\n\x86."), "");  // protocol 0 ints
}

TEST(HostileInput, ZipForgeries) {
  const Zip good = makeZip({{"archive/data.pkl", "\x80\x02N."}, {"archive/version", "3\n"}});
  ASSERT_EQ(errorOf(good.bytes), "");
  EXPECT_ERROR(
      errorOf(makeZip({{"archive/data.pkl", "\x80\x02N."}, {"archive/data.pkl", "\x80\x02N."}}).bytes),
      "duplicate entry");
  Bytes crc = good.bytes;
  crc[30 + 16 + 2] ^= 1;  // a byte of data.pkl ("archive/data.pkl" is 16 bytes)
  EXPECT_ERROR(errorOf(crc), "CRC-32 mismatch");
  Bytes enc = good.bytes;
  patchLe(enc, good.central[0] + 8, 1, 2);
  EXPECT_ERROR(errorOf(enc), "encrypted");
  Bytes deflated = good.bytes;
  patchLe(deflated, good.central[0] + 10, 8, 2);
  EXPECT_ERROR(errorOf(deflated), "'archive/data.pkl': compressed (method 8)");
  Bytes sig = good.bytes;
  sig[good.central[1]] = 'X';
  EXPECT_ERROR(errorOf(sig), "bad central directory entry signature");
  Bytes local = good.bytes;
  patchLe(local, good.central[1] + 42, 3, 4);
  EXPECT_ERROR(errorOf(local), "bad local header signature");
  Bytes disk = good.bytes;
  patchLe(disk, good.eocd + 4, 1, 2);
  EXPECT_ERROR(errorOf(disk), "multi-disk");
  EXPECT_ERROR(errorOf(makeZip({{"archive/version", "3\n"}}).bytes), "without <archive>/data.pkl");
  EXPECT_ERROR(errorOf(makeZip({{"archive/data.pkl", "\x80\x02N."}, {"archive/byteorder", "big"}}).bytes),
               "big-endian");
  Bytes z64 = good.bytes;  // claims zip64 without its records
  patchLe(z64, good.eocd + 16, 0xffffffffu, 4);
  EXPECT_ERROR(errorOf(z64), "zip64");
}

// A central directory entry i with its uncompressed size moved to a zip64 extra field.
Bytes withZip64Size(const Zip& z, std::size_t i, std::uint64_t size) {
  Bytes b = z.bytes;
  const std::size_t name_len =
      static_cast<std::uint8_t>(b[z.central[i] + 28]) |
      (static_cast<std::size_t>(static_cast<std::uint8_t>(b[z.central[i] + 29])) << 8);
  Bytes extra;
  putLe(extra, 0x0001, 2);
  putLe(extra, 8, 2);
  putLe(extra, size, 8);
  b.insert(z.central[i] + 46 + name_len, extra);
  patchLe(b, z.central[i] + 24, 0xffffffffu, 4);
  patchLe(b, z.central[i] + 30, extra.size(), 2);
  const std::size_t eocd = z.eocd + extra.size();
  std::uint64_t cd_size = 0;
  for (int k = 0; k < 4; ++k)
    cd_size |= std::uint64_t{static_cast<std::uint8_t>(b[eocd + 12 + k])} << (8 * k);
  patchLe(b, eocd + 12, cd_size + extra.size(), 4);
  return b;
}

TEST(HostileInput, CompressedEntriesAllocateNothingBeforeTheyAreRefused) {
  // A compressed entry's declared size is not bounded by the file: it must be refused before
  // anything of that size is allocated (2^62 bytes would throw std::length_error, not an lcpr::Error).
  const Zip z = makeZip({{"archive/data.pkl", "\x80\x02N."}, {"archive/version", "3\n"}});
  ASSERT_EQ(errorOf(withZip64Size(z, 0, 4)), "");  // the helper itself is sound
  Bytes huge = withZip64Size(z, 0, std::uint64_t{1} << 62);
  patchLe(huge, z.central[0] + 10, 8, 2);  // deflate
  EXPECT_ERROR(errorOf(huge), "'archive/data.pkl': compressed (method 8)");
  // The same for a storage record whose size agrees with what the pickle declares.
  const Bytes t = tensorPickle(long1(std::int64_t{1} << 60), int1(0), int1(4) + "\x85", int1(1) + "\x85");
  const Zip zs = makeZip({{"archive/data.pkl", kProto + t + "."},
                          {"archive/data/0", Bytes(16, '\0')},
                          {"archive/version", "3\n"}});
  Bytes storage = withZip64Size(zs, 1, std::uint64_t{1} << 62);  // 2^60 float32
  patchLe(storage, zs.central[1] + 10, 8, 2);
  EXPECT_ERROR(errorOf(storage), "'archive/data/0': compressed (method 8)");
}

}  // namespace
}  // namespace lcpr

namespace lcpr {
namespace {

TEST(HostileInput, TextMustBeUtf8AsInPython) {
  using test::crafted::kProto;
  EXPECT_EQ(pickleErrorOf(kProto + "X\x02\x00\x00\x00\xc3\xa9."s), "");  // é
  EXPECT_NE(pickleErrorOf(kProto + "X\x01\x00\x00\x00\xff."s).find("not valid UTF-8"), std::string::npos);
  EXPECT_NE(pickleErrorOf(kProto + "X\x02\x00\x00\x00\xc0\xaf."s).find("not valid UTF-8"), std::string::npos);
  EXPECT_NE(pickleErrorOf(kProto + "U\x02\xe2\x82."s).find("not valid UTF-8"), std::string::npos);
}

}  // namespace
}  // namespace lcpr
