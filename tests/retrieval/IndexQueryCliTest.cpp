// `lcpr index` and `lcpr query` end to end on .npy files, and their errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "data/NpyArray.hpp"
#include "retrieval/PlaceDatabase.hpp"
#include "retrieval/SyntheticDescriptors.hpp"
#include "support/NullDevice.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

using test::shellQuote;

struct CliFixture {
  test::TempDir tmp;
  std::vector<float> db, queries;
  std::size_t n = 300, nq = 40;

  CliFixture() {
    SyntheticDescriptorSettings s;
    s.num_centres = 30;
    s.dim = 256;
    const SyntheticDescriptors gen(s);
    db = gen.draw(n, 0);
    // Queries: database entries 0, 5, 10, ... slightly moved, so the answer is known.
    for (std::size_t i = 0; i < nq; ++i) {
      for (std::size_t j = 0; j < 256; ++j)
        queries.push_back(db[(5 * i) * 256 + j] + (j == 0 ? 1e-3f : 0.0f));
    }
    std::vector<double> xy, qxy;
    std::vector<std::int64_t> ts;
    std::string tokens;
    for (std::size_t i = 0; i < n; ++i) {
      xy.push_back(100.0 * double(i));  // 100 m apart: only the entry itself is within 9 m
      xy.push_back(-3.0);
      ts.push_back(1000 + std::int64_t(i));
      tokens += "tok" + std::to_string(i) + "\n";
    }
    for (std::size_t i = 0; i < nq; ++i) {
      qxy.push_back(100.0 * double(5 * i) + 2.0);
      qxy.push_back(-3.0);
    }
    writeNpy(tmp / "db.npy", db, {n, 256});
    writeNpy(tmp / "q.npy", queries, {nq, 256});
    writeNpy(tmp / "xy.npy", xy, {n, 2});
    writeNpy(tmp / "qxy.npy", qxy, {nq, 2});
    writeNpy(tmp / "ts.npy", ts, {n});
    test::writeText(tmp / "tokens.txt", tokens);
    test::writeText(tmp / "settings.json", R"({"checkpoint": "LCPR.pth.tar", "image_size": [256, 704]})");
  }
  std::string p(const std::string& f) const { return shellQuote((tmp / f).string()); }
  std::string indexArgs(const std::string& out) const {
    return "index --descriptors " + p("db.npy") + " --tokens " + p("tokens.txt") + " --positions " +
           p("xy.npy") + " --timestamps " + p("ts.npy") + " --settings " + p("settings.json") + " --out " +
           p(out);
  }
};

TEST(IndexQueryCli, BuildsQueriesAndScores) {
  CliFixture f;
  for (const char* factory : {"Flat", "HNSW32"}) {
    const std::string out = std::string(factory) + ".lcprdb";
    const test::CommandResult idx = test::runLcpr(f.indexArgs(out) + " --index-factory " + factory);
    ASSERT_EQ(idx.exit_code, 0) << idx.output;
    EXPECT_NE(idx.output.find("300 places"), std::string::npos) << idx.output;
    const PlaceDatabase db = PlaceDatabase::load(f.tmp / out);
    EXPECT_EQ(db.modelSettings()["checkpoint"], "LCPR.pth.tar");
    EXPECT_EQ(db.record(7).timestamp_us, 1007);

    const test::CommandResult q =
        test::runLcpr("query --db " + f.p(out) + " --descriptors " + f.p("q.npy") +
                      " -k 20 --query-positions " + f.p("qxy.npy") + " --out " + f.p("r.json"));
    ASSERT_EQ(q.exit_code, 0) << q.output;
    EXPECT_NE(q.output.find("Recall@1 100 %"), std::string::npos) << q.output;
    const nlohmann::json r = nlohmann::json::parse(test::readText(f.tmp / "r.json"));
    ASSERT_EQ(r["queries"].size(), f.nq);
    for (std::size_t i = 0; i < f.nq; ++i) {
      const auto& top = r["queries"][i]["matches"][0];
      EXPECT_EQ(top["id"], 5 * i);
      EXPECT_EQ(top["token"], "tok" + std::to_string(5 * i));
      EXPECT_EQ(top["x"], 100.0 * double(5 * i));
      EXPECT_EQ(r["queries"][i]["matches"].size(), 20u);
    }
    EXPECT_EQ(r["metrics"]["recall_at_n_percent"]["1"], 100.0);
    EXPECT_EQ(r["metrics"]["max_f1_exact"], 1.0);
  }
  // --append adds to an existing database (other places: other tokens).
  std::string more;
  for (std::size_t i = 0; i < f.n; ++i) more += "more" + std::to_string(i) + "\n";
  test::writeText(f.tmp / "more_tokens.txt", more);
  std::string args = f.indexArgs("Flat.lcprdb") + " --append";
  args.replace(args.find(f.p("tokens.txt")), f.p("tokens.txt").size(), f.p("more_tokens.txt"));
  const test::CommandResult again = test::runLcpr(args);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(PlaceDatabase::load(f.tmp / "Flat.lcprdb").size(), 600u);
}

TEST(IndexQueryCli, AppendOnlyAddsNewPlacesOfTheSameModel) {
  CliFixture f;
  ASSERT_EQ(test::runLcpr(f.indexArgs("places.lcprdb")).exit_code, 0);
  const std::string before = test::readText(f.tmp / "places.lcprdb");
  const auto expectRefused = [&](const std::string& args, const std::string& piece) {
    const test::CommandResult r = test::runLcpr(args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    EXPECT_EQ(test::errorLines(r.output).size(), 1u) << r.output;
    EXPECT_NE(r.output.find(piece), std::string::npos) << "'" << piece << "' not in: " << r.output;
    EXPECT_EQ(test::readText(f.tmp / "places.lcprdb"), before) << "the database changed: " << args;
  };
  // The same tokens again: places that are already in the database.
  expectRefused(f.indexArgs("places.lcprdb") + " --append", "token 'tok0' is already in the database");
  // Descriptors of another model (other image sizes), or of no recorded model.
  std::string more;
  for (std::size_t i = 0; i < f.n; ++i) more += "more" + std::to_string(i) + "\n";
  test::writeText(f.tmp / "more_tokens.txt", more);
  test::writeText(f.tmp / "other.json", R"({"checkpoint": "LCPR.pth.tar", "image_size": [512, 1408]})");
  const std::string base = "index --descriptors " + f.p("db.npy") + " --tokens " + f.p("more_tokens.txt") +
                           " --positions " + f.p("xy.npy") + " --out " + f.p("places.lcprdb") + " --append";
  expectRefused(base + " --settings " + f.p("other.json"),
                "model setting 'image_size' is [256,704] in the database");
  expectRefused(base, "the new descriptors carry none");
  // Tokens that are not UTF-8 would make the database unreadable as JSON: refused at once.
  std::string bad;
  for (std::size_t i = 0; i < f.n; ++i)
    bad += (i == 7 ? std::string("bad\xff\xfe") : "u" + std::to_string(i)) + "\n";
  test::writeText(f.tmp / "bad_tokens.txt", bad);
  const test::CommandResult r =
      test::runLcpr("index --descriptors " + f.p("db.npy") + " --tokens " + f.p("bad_tokens.txt") +
                    " --positions " + f.p("xy.npy") + " --out " + f.p("bad.lcprdb"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("entry 7: token is not valid UTF-8 (byte 3)"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(f.tmp / "bad.lcprdb"));
}

TEST(IndexQueryCli, OutputsOntoADeviceAreWrittenThroughNotReplaced) {
  CliFixture f;
  ASSERT_EQ(test::runLcpr(f.indexArgs("places.lcprdb")).exit_code, 0);
  const std::filesystem::path dev = test::makeNullDevice(f.tmp.path());
  const test::CommandResult q = test::runLcpr("query --db " + f.p("places.lcprdb") + " --descriptors " +
                                              f.p("q.npy") + " --out " + shellQuote(dev.string()));
  EXPECT_EQ(q.exit_code, 0) << q.output;
  EXPECT_TRUE(test::isCharacterDevice(dev)) << dev << " was replaced by a regular file";
  const test::CommandResult i =
      test::runLcpr("index --descriptors " + f.p("db.npy") + " --tokens " + f.p("tokens.txt") +
                    " --positions " + f.p("xy.npy") + " --out " + shellQuote(dev.string()));
  EXPECT_EQ(i.exit_code, 0) << i.output;
  EXPECT_TRUE(test::isCharacterDevice(dev)) << dev << " was replaced by a regular file";
  for (const auto& e : std::filesystem::directory_iterator(f.tmp.path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << "left behind: " << e.path();
  // An empty --out is one clear line, not ": rename failed".
  const test::CommandResult empty =
      test::runLcpr("index --descriptors " + f.p("db.npy") + " --tokens " + f.p("tokens.txt") +
                    " --positions " + f.p("xy.npy") + " --out ''");
  EXPECT_EQ(empty.exit_code, 1) << empty.output;
  EXPECT_NE(empty.output.find("output path is empty"), std::string::npos) << empty.output;
}

TEST(IndexQueryCli, BadInputsExitOneWithTheFile) {
  CliFixture f;
  writeNpy(f.tmp / "short.npy", std::vector<double>{1, 2}, {1, 2});
  test::writeText(f.tmp / "broken.lcprdb", "LCPRPLDB but not really a database");
  const auto expectError = [](const test::CommandResult& r, const std::string& needle) {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("lcpr: error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
  };
  expectError(test::runLcpr("index --descriptors " + f.p("missing.npy") + " --tokens " + f.p("tokens.txt") +
                            " --positions " + f.p("xy.npy") + " --out " + f.p("o.lcprdb")),
              "missing.npy");
  expectError(test::runLcpr("index --descriptors " + f.p("db.npy") + " --tokens " + f.p("tokens.txt") +
                            " --positions " + f.p("short.npy") + " --out " + f.p("o.lcprdb")),
              "short.npy: 1 positions");
  expectError(test::runLcpr(f.indexArgs("o.lcprdb") + " --index-factory NoSuch"), "NoSuch");
  expectError(test::runLcpr(f.indexArgs("o.lcprdb") + " --index-factory PQ32"), "cannot be saved");
  expectError(test::runLcpr("query --db " + f.p("broken.lcprdb") + " --descriptors " + f.p("q.npy")),
              "broken.lcprdb: truncated");
  expectError(test::runLcpr("query --db " + f.p("tokens.txt") + " --descriptors " + f.p("q.npy")),
              "bad magic");
  ASSERT_EQ(test::runLcpr(f.indexArgs("ok.lcprdb")).exit_code, 0);
  expectError(test::runLcpr("query --db " + f.p("ok.lcprdb") + " --descriptors " + f.p("xy.npy")), "dim 2");
}

// Hostile inputs: NaN / inf values, wrong dtypes and shapes, forged databases; each a
// one-line error naming the file that holds the problem.
TEST(IndexQueryCli, HostileFilesExitOneNamingTheFile) {
  CliFixture f;
  const auto expectError = [](const test::CommandResult& r, const std::string& needle) {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
  };
  const auto index = [&](const std::string& descriptors, const std::string& positions) {
    return test::runLcpr("index --descriptors " + f.p(descriptors) + " --tokens " + f.p("tokens.txt") +
                         " --positions " + f.p(positions) + " --out " + f.p("o.lcprdb"));
  };
  std::vector<float> nan_db = f.db;
  nan_db[7 * 256 + 3] = std::numeric_limits<float>::quiet_NaN();
  writeNpy(f.tmp / "nan.npy", nan_db, {f.n, 256});
  expectError(index("nan.npy", "xy.npy"), (f.tmp / "nan.npy").string() + ": ");
  std::vector<double> inf_xy(2 * f.n, 1.0);
  inf_xy[2 * 11 + 1] = -std::numeric_limits<double>::infinity();
  writeNpy(f.tmp / "inf_xy.npy", inf_xy, {f.n, 2});
  expectError(index("db.npy", "inf_xy.npy"), (f.tmp / "inf_xy.npy").string() + ": position 11 is not finite");
  writeNpy(f.tmp / "flat.npy", f.db, {f.n * 256});  // 1-D: a wrong shape
  expectError(index("flat.npy", "xy.npy"),
              (f.tmp / "flat.npy").string() + ": descriptors must be an N x dim");
  std::vector<std::int64_t> ints(f.n * 256, 1);
  writeNpy(f.tmp / "ints.npy", ints, {f.n, 256});
  expectError(index("ints.npy", "xy.npy"), (f.tmp / "ints.npy").string() + ": descriptors must be float32");
  EXPECT_FALSE(std::filesystem::exists(f.tmp / "o.lcprdb"));

  ASSERT_EQ(test::runLcpr(f.indexArgs("ok.lcprdb")).exit_code, 0);
  const auto query = [&](const std::string& db, const std::string& descriptors) {
    return test::runLcpr("query --db " + f.p(db) + " --descriptors " + f.p(descriptors));
  };
  std::vector<float> inf_q = f.queries;
  inf_q[3 * 256] = std::numeric_limits<float>::infinity();
  writeNpy(f.tmp / "inf_q.npy", inf_q, {f.nq, 256});
  expectError(query("ok.lcprdb", "inf_q.npy"), (f.tmp / "inf_q.npy").string() + ": ");
  test::writeText(f.tmp / "empty.lcprdb", "");
  expectError(query("empty.lcprdb", "q.npy"),
              (f.tmp / "empty.lcprdb").string() + ": not an lcpr place database");
  // Consistent checksums around absurd declared sizes: 2^40 entries.
  std::vector<std::uint8_t> huge = PlaceDatabase::load(f.tmp / "ok.lcprdb").serialize();
  const std::uint64_t n = std::uint64_t{1} << 40;
  std::memcpy(huge.data() + 16, &n, 8);
  PlaceDatabase::resealChecksums(huge);
  test::writeBytes(f.tmp / "huge.lcprdb", huge.data(), huge.size());
  expectError(query("huge.lcprdb", "q.npy"), (f.tmp / "huge.lcprdb").string() + ": 1099511627776 entries");
  // Random bytes behind a valid magic.
  std::vector<std::uint8_t> noise(4096);
  for (std::size_t i = 0; i < noise.size(); ++i)
    noise[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 11);
  std::memcpy(noise.data(), "LCPRPLDB\x01\x00\x00\x00", 12);
  test::writeBytes(f.tmp / "noise.lcprdb", noise.data(), noise.size());
  expectError(query("noise.lcprdb", "q.npy"),
              (f.tmp / "noise.lcprdb").string() + ": header checksum mismatch");
}

// A full disk while `lcpr index` writes, in a child process: RLIMIT_FSIZE (`ulimit -f`,
// in the shell's blocks of 512 or 1024 bytes) makes every write past 16 blocks fail with EFBIG as
// ENOSPC would; SIGXFSZ, whose default action would kill the process, is ignored by lcpr itself
// (no `trap` here: that is what is tested). No privileges needed. The previous database stays byte-identical
// and loadable. Not less than 16 blocks: LLVM's OpenMP runtime (the clang sanitizer build) sizes a 1 KiB
// shared-memory file at start-up and aborts if it cannot.
TEST(IndexQueryCli, AFullDiskKeepsThePreviousDatabase) {
  CliFixture f;
  ASSERT_EQ(test::runLcpr(f.indexArgs("places.lcprdb")).exit_code, 0);
  const std::vector<char> before = test::readBytes(f.tmp / "places.lcprdb");
  ASSERT_GT(before.size(), 65536u);
  const test::CommandResult r = test::run("ulimit -f 16; " + shellQuote(test::lcprBinary().string()) + " " +
                                          f.indexArgs("places.lcprdb"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find((f.tmp / "places.lcprdb").string() + ": write failed (File too large)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("the previous file, if any, is intact"), std::string::npos) << r.output;
  EXPECT_EQ(test::readBytes(f.tmp / "places.lcprdb"), before);
  EXPECT_EQ(PlaceDatabase::load(f.tmp / "places.lcprdb").size(), f.n);
  for (const auto& e : std::filesystem::directory_iterator(f.tmp.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();
}

// Settings and token files nested 300000 deep: nlohmann parses them, and copying the result
// used to overflow the stack (a segfault); now a one-line error naming the file.
TEST(IndexQueryCli, DeeplyNestedSettingsAndTokensAreErrors) {
  CliFixture f;
  test::writeText(f.tmp / "deep.json",
                  "{\"a\": " + std::string(300000, '[') + std::string(300000, ']') + "}");
  test::writeText(f.tmp / "deep_tokens.json", std::string(300000, '[') + std::string(300000, ']'));
  const test::CommandResult s = test::runLcpr(
      "index --descriptors " + f.p("db.npy") + " --tokens " + f.p("tokens.txt") + " --positions " +
      f.p("xy.npy") + " --settings " + f.p("deep.json") + " --out " + f.p("o.lcprdb"));
  EXPECT_EQ(s.exit_code, 1) << s.output;
  EXPECT_EQ(s.output, "lcpr: error: " + (f.tmp / "deep.json").string() + ": JSON nested deeper than 31\n");
  const test::CommandResult t =
      test::runLcpr("index --descriptors " + f.p("db.npy") + " --tokens " + f.p("deep_tokens.json") +
                    " --positions " + f.p("xy.npy") + " --out " + f.p("o.lcprdb"));
  EXPECT_EQ(t.exit_code, 1) << t.output;
  EXPECT_EQ(t.output,
            "lcpr: error: " + (f.tmp / "deep_tokens.json").string() + ": JSON nested deeper than 32\n");
  EXPECT_FALSE(std::filesystem::exists(f.tmp / "o.lcprdb"));
}

}  // namespace
}  // namespace lcpr
