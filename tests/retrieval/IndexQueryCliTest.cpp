// `lcpr index` and `lcpr query` end to end on .npy files, and their errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "data/NpyArray.hpp"
#include "retrieval/PlaceDatabase.hpp"
#include "retrieval/SyntheticDescriptors.hpp"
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
  // --append adds to an existing database.
  const test::CommandResult again = test::runLcpr(f.indexArgs("Flat.lcprdb") + " --append");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(PlaceDatabase::load(f.tmp / "Flat.lcprdb").size(), 600u);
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

}  // namespace
}  // namespace lcpr
