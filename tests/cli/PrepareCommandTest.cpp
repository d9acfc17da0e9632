#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/NuScenesFixture.hpp"
#include "support/NullDevice.hpp"
#include "support/TestEnv.hpp"

namespace lcpr::test {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kT0 = 1533000000000000;
constexpr std::int64_t kDayUs = 86400000000LL;

// As in tests/data/SplitsFileTest.cpp: boston-seaport 20 / 4 / 6 / 2 / 8 (v1.0-trainval, with the
// real singapore-onenorth keyframe); v1.0-test adds one boston-seaport scene 50 m away.
class PrepareCommand : public ::testing::Test {
 protected:
  PrepareCommand() : fixture(dir / "nuscenes") {
    std::vector<FixturePose> a, b, c;
    for (int i = 0; i < 10; ++i) {
      a.push_back({0.5 * i, 0.0, 0.0, kT0 + 500000LL * i});
      b.push_back({0.5 * i, 0.3, 0.0, kT0 + 200 * kDayUs + 500000LL * i});
    }
    for (int i = 0; i < 3; ++i) c.push_back({50.0 + 2.0 * i, 0.0, 0.0, kT0 + 300 * kDayUs + 500000LL * i});
    trainval = fixture.tables({{"scene-1", "boston-seaport", a}, {"scene-2", "boston-seaport", b}}, true);
    test = fixture.tables({{"scene-3", "boston-seaport", c}}, false);
    write();
  }
  void write() {
    fixture.write("v1.0-trainval", trainval);
    fixture.write("v1.0-test", test);
  }
  /// v1.0-trainval with a singapore-queenstown scene beside the two boston-seaport ones: 40
  /// samples 0.4 m apart, so about half are queries, 10 % of which the reference draws as training
  /// queries after the boston-seaport validation draw.
  void writeWithQueenstown() {
    std::vector<FixturePose> q, a, b;
    for (int i = 0; i < 40; ++i) q.push_back({100.0 + 0.4 * i, 5.0, 0.0, kT0 + 10 * kDayUs + 500000LL * i});
    for (int i = 0; i < 10; ++i) {
      a.push_back({0.5 * i, 0.0, 0.0, kT0 + 500000LL * i});
      b.push_back({0.5 * i, 0.3, 0.0, kT0 + 200 * kDayUs + 500000LL * i});
    }
    trainval = fixture.tables({{"scene-1", "boston-seaport", a},
                               {"scene-2", "boston-seaport", b},
                               {"scene-q", "singapore-queenstown", q}},
                              true);
    write();
  }
  std::string out() const { return (dir / "splits.json").string(); }
  CommandResult prepare(const std::string& location, const std::string& extra = "") {
    return runLcpr("prepare --dataroot " + shellQuote(fixture.dataroot().string()) + " --location " +
                   location + " --out " + shellQuote(out()) + " " + extra);
  }
  // One line "lcpr: error: <file>: ...", exit code 1, nothing written.
  void expectOneLineError(const CommandResult& r, const std::vector<std::string>& pieces) {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    for (const auto& p : pieces)
      EXPECT_NE(r.output.find(p), std::string::npos) << "'" << p << "' not in: " << r.output;
    EXPECT_FALSE(fs::exists(out()));
  }
  std::string table(const std::string& version, const std::string& name) const {
    return (fixture.dataroot() / version / (name + ".json")).string();
  }

  TempDir dir;
  NuScenesFixture fixture;
  FixtureTables trainval, test;
};

TEST_F(PrepareCommand, WritesSplitsAndPrintsThePublishedTableForm) {
  const CommandResult r = prepare("boston-seaport");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // scene-3 (v1.0-test): 3 samples 2 m apart, all database.
  EXPECT_NE(r.output.find("read v1.0-trainval + v1.0-test"), std::string::npos) << r.output;
  EXPECT_NE(
      r.output.find(
          "boston-seaport (trains): samples / database / train / val / test = 23 / 7 / 6 / 2 / 8; dropped 0"),
      std::string::npos)
      << r.output;
  const auto doc = nlohmann::json::parse(readText(out()));
  EXPECT_EQ(doc["format"], "lcpr-splits");
  EXPECT_EQ(doc["location"], "boston-seaport");
  EXPECT_EQ(doc["versions"], nlohmann::json({"v1.0-trainval", "v1.0-test"}));
  EXPECT_EQ(doc["counts"]["val"], 2);
  EXPECT_EQ(doc["settings"]["validation_seed"], 1);
  ASSERT_EQ(doc["samples"].size(), 23u);
  EXPECT_EQ(doc["samples"][0]["token"], NuScenesFixture::sampleToken("scene-1", 0));
  EXPECT_EQ(doc["samples"][0]["role"], "database");
  EXPECT_EQ(doc["samples"][22]["x"], 54.0);
  EXPECT_EQ(doc["samples"][22]["timestamp"], kT0 + 300 * kDayUs + 1000000LL);
  // The same run again writes the same file.
  const std::string first = readText(out());
  ASSERT_EQ(prepare("boston-seaport").exit_code, 0);
  EXPECT_EQ(readText(out()), first);
}

TEST_F(PrepareCommand, TestOnlyLocationsAndOverrides) {
  CommandResult r = prepare("singapore-onenorth");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(
      r.output.find(
          "singapore-onenorth (test-only): samples / database / train / val / test = 1 / 1 / - / - / 0"),
      std::string::npos)
      << r.output;
  r = prepare("boston-seaport", "--test-only");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(test-only): samples / database / train / val / test = 23 / 7 / - / - / 16"),
            std::string::npos)
      << r.output;
  r = prepare("singapore-onenorth", "--trains");
  EXPECT_NE(r.output.find("singapore-onenorth (trains)"), std::string::npos) << r.output;
  r = prepare("boston-seaport", "--trains --test-only");
  EXPECT_NE(r.exit_code, 0) << r.output;
  r = prepare("boston-seaport", "--version v1.0-test");
  EXPECT_NE(r.output.find("= 3 / 3 / 0 / 0 / 0"), std::string::npos) << r.output;
  r = prepare("boston-seaport", "--version v1.0-test,v1.0-trainval --val-seed 5 --train-days 1000");
  EXPECT_NE(r.output.find("read v1.0-test + v1.0-trainval"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("= 23 / 7 / 16 / 0 / 0"), std::string::npos) << r.output;
}

TEST_F(PrepareCommand, ADeviceAsOutIsWrittenThroughNotReplaced) {
  const fs::path dev = makeNullDevice(dir.path());
  const CommandResult r = runLcpr("prepare --dataroot " + shellQuote(fixture.dataroot().string()) +
                                  " --location boston-seaport --out " + shellQuote(dev.string()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(isCharacterDevice(dev)) << dev << " was replaced by a regular file";
  const fs::path fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // A FIFO nobody reads: refused at once rather than waited on, and left a FIFO.
  const CommandResult f = runLcpr("prepare --dataroot " + shellQuote(fixture.dataroot().string()) +
                                  " --location boston-seaport --out " + shellQuote(fifo.string()));
  EXPECT_EQ(f.exit_code, 1) << f.output;
  EXPECT_NE(f.output.find("FIFO has no reader"), std::string::npos) << f.output;
  struct stat st {};
  EXPECT_TRUE(::lstat(fifo.c_str(), &st) == 0 && S_ISFIFO(st.st_mode));
}

TEST_F(PrepareCommand, AllLocationsInTheReferenceDrawOrderEqualSingleLocationRuns) {
  writeWithQueenstown();
  const fs::path all = dir / "all";
  const CommandResult r = runLcpr("prepare --dataroot " + shellQuote(fixture.dataroot().string()) +
                                  " --all-locations --out " + shellQuote(all.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* l : {"boston-seaport", "singapore-onenorth", "singapore-queenstown"})
    EXPECT_TRUE(fs::exists(all / (std::string(l) + ".json"))) << l << "\n" << r.output;
  EXPECT_NE(r.output.find("singapore-queenstown (sampled training queries)"), std::string::npos) << r.output;
  for (const char* l : {"boston-seaport", "singapore-queenstown"}) {
    const CommandResult one = prepare(l);
    ASSERT_EQ(one.exit_code, 0) << one.output;
    const auto whole = nlohmann::json::parse(readText(all / (std::string(l) + ".json")));
    const auto single = nlohmann::json::parse(readText(out()));
    EXPECT_EQ(single["samples"], whole["samples"]) << l;
    EXPECT_EQ(single["settings"]["validation_draw"], "reference");
  }
  const auto sq = nlohmann::json::parse(readText(all / "singapore-queenstown.json"));
  const std::size_t queries =
      sq["counts"]["train"].get<std::size_t>() + sq["counts"]["test"].get<std::size_t>();
  EXPECT_EQ(sq["counts"]["train"], static_cast<std::size_t>(queries * 0.10));
  EXPECT_GT(sq["counts"]["train"], 0u);
  // --location and --all-locations together: one clear line.
  fs::remove(out());
  expectOneLineError(runLcpr("prepare --dataroot " + shellQuote(fixture.dataroot().string()) +
                             " --location boston-seaport --all-locations --out " + shellQuote(out())),
                     {"either --location"});
}

/// Writes the reference's prepared files for the splits files in argv[1] (<location>.json each)
/// into argv[2], as gen_info.py and gen_index.py do: nuscenes_infos-<code>.pkl, a pickled list of
/// dicts (here in a shuffled order, which the indices refer to), and float32 arrays of rows
/// (index, x, y) in set order (here shuffled), singapore-queenstown's without the index column.
const char* kWriteReferenceFiles = R"PY(
import json, os, pickle, random, sys
import numpy as np
splits, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)
rng = random.Random(7)
codes = {'boston-seaport': 'bs', 'singapore-onenorth': 'son', 'singapore-queenstown': 'sq'}
files = {'bs': [('db', 'database'), ('train_query', 'train'), ('val_query', 'val'), ('test_query', 'test')],
         'son': [('db', 'database'), ('query', 'test')],
         'sq': [('db', 'database'), ('train_query', 'train'), ('test_query', 'test')]}
for location, code in codes.items():
    doc = json.load(open(os.path.join(splits, location + '.json')))
    samples = list(doc['samples'])
    rng.shuffle(samples)
    infos = []
    for s in samples:
        pose = {'token': 'ep-' + s['token'], 'timestamp': s['timestamp'], 'rotation': [1.0, 0.0, 0.0, 0.0],
                'translation': [s['x'], s['y'], 0.0]}
        lidar = {'sample_token': s['token'], 'ego_pose': pose, 'timestamp': s['timestamp'],
                 'filename': 'samples/LIDAR_TOP/x.pcd.bin', 'calibrated_sensor': {'translation': [0.9, 0.0, 1.8]}}
        infos.append({'sample_token': s['token'], 'timestamp': s['timestamp'], 'scene_token': 'scene',
                      'cam_infos': {}, 'lidar_infos': {'LIDAR_TOP': lidar}})
    with open(os.path.join(out, 'nuscenes_infos-%s.pkl' % code), 'wb') as f:
        pickle.dump(infos, f)
    for name, role in files[code]:
        rows = [[i, s['x'], s['y']] for i, s in enumerate(samples) if s['role'] == role]
        rng.shuffle(rows)
        a = np.array(rows, dtype=np.float32)
        if code == 'sq' and len(rows):
            a = a[:, 1:3]
        np.save(os.path.join(out, '%s_%s.npy' % (code, name)), a)
)PY";

TEST_F(PrepareCommand, TheReferencesPreparedFilesAreImportedWithTheirMembers) {
  writeWithQueenstown();
  const std::string root = shellQuote(fixture.dataroot().string());
  const fs::path own = dir / "own", ref = dir / "reference", imported = dir / "imported";
  ASSERT_EQ(
      runLcpr("prepare --dataroot " + root + " --all-locations --out " + shellQuote(own.string())).exit_code,
      0);
  const CommandResult w = runPython(kWriteReferenceFiles, {own.string(), ref.string()});
  ASSERT_EQ(w.exit_code, 0) << w.output;

  const CommandResult r = runLcpr("prepare --dataroot " + root + " --all-locations --from-reference " +
                                  shellQuote(ref.string()) + " --out " + shellQuote(imported.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* l : {"boston-seaport", "singapore-onenorth", "singapore-queenstown"}) {
    const auto mine = nlohmann::json::parse(readText(own / (std::string(l) + ".json")));
    const auto theirs = nlohmann::json::parse(readText(imported / (std::string(l) + ".json")));
    ASSERT_EQ(theirs["samples"].size(), mine["samples"].size()) << l;
    for (std::size_t i = 0; i < mine["samples"].size(); ++i) {
      EXPECT_EQ(theirs["samples"][i]["token"], mine["samples"][i]["token"]) << l << " " << i;
      EXPECT_EQ(theirs["samples"][i]["role"], mine["samples"][i]["role"]) << l << " " << i;
    }
    EXPECT_EQ(theirs["settings"]["validation_draw"], "imported") << l;
  }
  EXPECT_GT(nlohmann::json::parse(readText(imported / "boston-seaport.json"))["counts"]["val"], 0u);
  EXPECT_GT(nlohmann::json::parse(readText(imported / "singapore-queenstown.json"))["counts"]["train"], 0u);
  // One location alone gives the same file, and lcpr reads it back (its checksum holds).
  const CommandResult one = prepare("singapore-queenstown", "--from-reference " + shellQuote(ref.string()));
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_EQ(readText(out()), readText(imported / "singapore-queenstown.json"));
  fs::remove(out());

  // Damaged files: one line naming the file and what is wrong, nothing written.
  const auto tamper = [&](const std::string& python) {
    const CommandResult t =
        runPython("import numpy as np, pickle, sys, os\nd = sys.argv[1]\n" + python, {ref.string()});
    ASSERT_EQ(t.exit_code, 0) << t.output;
  };
  const auto importBs = [&] {
    return prepare("boston-seaport", "--from-reference " + shellQuote(ref.string()));
  };
  const fs::path test_rows = ref / "bs_test_query.npy", keep = dir / "keep.npy";
  fs::copy_file(test_rows, keep);
  const auto restore = [&] { fs::copy_file(keep, test_rows, fs::copy_options::overwrite_existing); };
  tamper(
      "a = np.load(os.path.join(d, 'bs_test_query.npy')); a[0, 0] = 9999; np.save(os.path.join(d, "
      "'bs_test_query.npy'), a)");
  expectOneLineError(importBs(), {"bs_test_query.npy: row 0: index 9999", "infos"});
  restore();
  tamper(
      "a = np.load(os.path.join(d, 'bs_test_query.npy')); a[1, 1] += 5; np.save(os.path.join(d, "
      "'bs_test_query.npy'), a)");
  expectOneLineError(importBs(), {"bs_test_query.npy: row 1: position"});
  restore();
  tamper(
      "a = np.load(os.path.join(d, 'bs_test_query.npy')); db = np.load(os.path.join(d, 'bs_db.npy'))\n"
      "np.save(os.path.join(d, 'bs_test_query.npy'), np.concatenate([a, db[:1]]))");
  expectOneLineError(importBs(), {"bs_test_query.npy: row", "is in another split already"});
  restore();
  tamper(
      "a = np.load(os.path.join(d, 'bs_test_query.npy')); np.save(os.path.join(d, 'bs_test_query.npy'), a[:, "
      ":1])");
  expectOneLineError(importBs(), {"bs_test_query.npy: expected N x 3 rows"});
  restore();
  fs::rename(ref / "bs_val_query.npy", dir / "val.npy");
  expectOneLineError(importBs(), {"bs_val_query.npy"});
  fs::rename(dir / "val.npy", ref / "bs_val_query.npy");
  const fs::path infos = ref / "nuscenes_infos-bs.pkl", infos_keep = dir / "infos.pkl";
  fs::copy_file(infos, infos_keep);
  tamper("pickle.dump({'not': 'a list'}, open(os.path.join(d, 'nuscenes_infos-bs.pkl'), 'wb'))");
  expectOneLineError(importBs(), {"nuscenes_infos-bs.pkl: not the reference's list of keyframe infos"});
  tamper("pickle.dump([{'sample_token': 'x'}], open(os.path.join(d, 'nuscenes_infos-bs.pkl'), 'wb'))");
  expectOneLineError(importBs(), {"nuscenes_infos-bs.pkl: entry 0:", "timestamp"});
  tamper("pickle.dump(np.zeros(3), open(os.path.join(d, 'nuscenes_infos-bs.pkl'), 'wb'))");
  expectOneLineError(importBs(), {"nuscenes_infos-bs.pkl", "numpy"});
  fs::copy_file(infos_keep, infos, fs::copy_options::overwrite_existing);
  tamper(
      "i = pickle.load(open(os.path.join(d, 'nuscenes_infos-bs.pkl'), 'rb')); i[0]['sample_token'] = "
      "'elsewhere'\n"
      "pickle.dump(i, open(os.path.join(d, 'nuscenes_infos-bs.pkl'), 'wb'))");
  expectOneLineError(
      importBs(), {"nuscenes_infos-bs.pkl: entry 0: keyframe elsewhere is not a keyframe of boston-seaport"});
  fs::copy_file(infos_keep, infos, fs::copy_options::overwrite_existing);
  expectOneLineError(
      prepare("boston-seaport", "--from-reference " + shellQuote(ref.string()) + " --val-draw token-hash"),
      {"--from-reference takes the reference's members as they are"});
  ASSERT_EQ(importBs().exit_code, 0);
}

TEST_F(PrepareCommand, UnknownLocationListsTheKnownOnes) {
  expectOneLineError(prepare("boston"), {fixture.dataroot().string(), "no samples at location 'boston'",
                                         "singapore-onenorth, boston-seaport"});
  expectOneLineError(
      runLcpr("prepare --dataroot /nonexistent/nuscenes --location x --out " + shellQuote(out())),
      {"/nonexistent/nuscenes", "not a folder"});
}

TEST_F(PrepareCommand, MissingTable) {
  fs::remove(table("v1.0-test", "sample_data"));
  expectOneLineError(prepare("boston-seaport"), {table("v1.0-test", "sample_data"), "table file is missing"});
}

TEST_F(PrepareCommand, MalformedJson) {
  // A closing bracket of an array in the middle of the file becomes a brace.
  std::string text = readText(table("v1.0-trainval", "ego_pose"));
  text[text.find("\n],", text.size() / 2) + 1] = '}';
  writeText(table("v1.0-trainval", "ego_pose"), text);
  expectOneLineError(prepare("boston-seaport"),
                     {table("v1.0-trainval", "ego_pose"), "malformed JSON at byte offset"});
}

TEST_F(PrepareCommand, DanglingToken) {
  test["sample_data"][5]["calibrated_sensor_token"] = std::string(32, '9');
  write();
  expectOneLineError(prepare("boston-seaport"),
                     {table("v1.0-test", "sample_data"), "row 5",
                      "calibrated_sensor_token '" + std::string(32, '9') + "' is not in"});
}

TEST_F(PrepareCommand, BrokenChainAndMissingCamera) {
  test.row("sample", NuScenesFixture::sampleToken("scene-3", 0))["next"] = std::string(32, '7');
  write();
  expectOneLineError(prepare("boston-seaport"),
                     {table("v1.0-test", "sample"), "next '" + std::string(32, '7') + "'"});
  test = fixture.tables({{"scene-3", "boston-seaport", {{50, 0, 0, kT0}}}}, false);
  test.tables["scene"][0]["nbr_samples"] = 1;
  auto& rows = test["sample_data"];
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i]["token"] == NuScenesFixture::sampleDataToken("scene-3", 0, "CAM_FRONT")) rows.erase(i);
  write();
  expectOneLineError(prepare("boston-seaport"),
                     {table("v1.0-test", "sample_data"), "has no CAM_FRONT key frame"});
}

}  // namespace
}  // namespace lcpr::test

namespace lcpr::test {
namespace {

// Tables from strangers: empty, binary, a sensor file name that points outside the
// dataroot, an overflowing number; each a one-line error naming the table, nothing written.
TEST_F(PrepareCommand, HostileTablesAreOneLineErrorsNamingTheTable) {
  writeText(table("v1.0-trainval", "sample"), "");
  expectOneLineError(prepare("boston-seaport"),
                     {table("v1.0-trainval", "sample"), "malformed JSON at byte offset 0"});
  write();
  writeText(table("v1.0-test", "scene"), std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
  expectOneLineError(prepare("boston-seaport"),
                     {table("v1.0-test", "scene"), "malformed JSON at byte offset 0"});
  const std::string sd = NuScenesFixture::sampleDataToken("scene-3", 0, "CAM_BACK");
  test.row("sample_data", sd)["filename"] = "/dev/zero";
  write();
  expectOneLineError(prepare("boston-seaport"),
                     {table("v1.0-test", "sample_data"), "token " + sd,
                      "field 'filename' must be a relative path inside the dataroot, not '/dev/zero'"});
}

}  // namespace
}  // namespace lcpr::test
