#include <gtest/gtest.h>

#include <cmath>

#include "core/CameraOrder.hpp"
#include "data/NuScenesDataset.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/NuScenesFixture.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;
using test::FixturePose;
using test::FixtureScene;
using test::NuScenesFixture;

constexpr std::int64_t kT0 = 1533000000000000;  // 2018-07-31

std::vector<FixturePose> line(double x0, double y0, double step, int n, std::int64_t t0) {
  std::vector<FixturePose> p;
  for (int i = 0; i < n; ++i) p.push_back({x0 + step * i, y0, 0.25 * i, t0 + 500000LL * i});
  return p;
}

// v1.0-trainval: the real scene-0061 + scene-9001 (boston-seaport, 5) + scene-9002 (singapore-onenorth, 3);
// v1.0-test: scene-9101 (boston-seaport, 4).
const std::vector<FixtureScene> kTrainval = {
    {"scene-9001", "boston-seaport", line(100, 200, 2, 5, kT0)},
    {"scene-9002", "singapore-onenorth", line(400, 1100, 3, 3, kT0 + 4000000000LL)}};
const std::vector<FixtureScene> kTest = {
    {"scene-9101", "boston-seaport", line(100, 201, 2.5, 4, kT0 + 86400000000LL * 120)}};

class NuScenesDatasetTest : public ::testing::Test {
 protected:
  NuScenesDatasetTest() : fixture(dir.path()) {
    trainval = fixture.tables(kTrainval, true);
    test = fixture.tables(kTest, false);
  }
  void write() {
    fixture.write("v1.0-trainval", trainval);
    fixture.write("v1.0-test", test);
  }
  NuScenesDataset load(std::vector<std::string> versions = {}, std::vector<std::string> locations = {}) {
    write();
    NuScenesOptions o;
    o.dataroot = dir.path();
    o.versions = std::move(versions);
    o.locations = std::move(locations);
    o.require_files = true;
    return NuScenesDataset::load(o);
  }
  std::string loadError(const std::vector<std::string>& pieces) {
    return test::expectError([&] { load(); }, pieces);
  }
  std::string tablePath(const std::string& version, const std::string& table) const {
    return (dir.path() / version / (table + ".json")).string();
  }

  test::TempDir dir;
  NuScenesFixture fixture;
  test::FixtureTables trainval, test;
};

TEST(NuScenesRealKeyframe, LoadsTheOneSampleDataroot) {
  NuScenesOptions o;
  o.dataroot = test::sharedDir() / "data/nuscenes-keyframe";
  o.require_files = true;
  const NuScenesDataset d = NuScenesDataset::load(o);
  EXPECT_EQ(d.versions, std::vector<std::string>{"v1.0-mini"});
  ASSERT_EQ(d.samples.size(), 1u);
  ASSERT_EQ(d.scenes.size(), 1u);
  const SampleRecord& s = d.samples[0];
  EXPECT_EQ(s.token, "ca9a282c9e77460f8360f564131a8af5");
  EXPECT_EQ(s.location, "singapore-onenorth");
  EXPECT_EQ(s.scene_name, "scene-0061");
  EXPECT_EQ(d.scenes[0].logfile, "n015-2018-07-24-11-22-45+0800");
  EXPECT_NEAR(s.x, 411.30393, 1e-5);
  EXPECT_NEAR(s.y, 1180.89038, 1e-5);
  EXPECT_EQ(s.x, s.ego_pose.translation[0]);
  EXPECT_NEAR(s.yaw, s.ego_pose.yaw(), 0.0);
  EXPECT_EQ(s.timestamp, 1532402927647951);
  EXPECT_EQ(s.lidar.timestamp, 1532402927647951);
  EXPECT_EQ(s.lidar.sample_data_token, "9d9bf11fb0e144c8b446d54a8a00184f");
  EXPECT_TRUE(fs::is_regular_file(s.lidar.path)) << s.lidar.path;
  EXPECT_FALSE(s.lidar.calibration.has_intrinsic);
  for (std::size_t c = 0; c < kNumCameras; ++c) {
    const SensorRecord& cam = s.cameras[c];
    EXPECT_EQ(cam.channel, kCameraChannels[c]);
    EXPECT_TRUE(fs::is_regular_file(cam.path)) << cam.path;
    EXPECT_NE(fs::path(cam.path).filename().string().find("__" + cam.channel + "__"), std::string::npos)
        << cam.path;
    EXPECT_NE(cam.path.find("/samples/" + cam.channel + "/"), std::string::npos) << cam.path;
    // The file name carries the capture time.
    EXPECT_NE(fs::path(cam.path).filename().string().find(std::to_string(cam.timestamp)), std::string::npos)
        << cam.path;
    EXPECT_TRUE(cam.calibration.has_intrinsic);
    EXPECT_EQ(cam.width, 1600);
    EXPECT_EQ(cam.height, 900);
    // Each camera has the ego pose at its own time: within 0.5 m of the lidar's, not equal to it.
    const double dx = cam.ego_pose.translation[0] - s.x, dy = cam.ego_pose.translation[1] - s.y;
    EXPECT_GT(std::hypot(dx, dy), 0.001);
    EXPECT_LT(std::hypot(dx, dy), 0.5);
  }
  const SensorRecord& front = s.cameras[0];
  EXPECT_EQ(front.timestamp, 1532402927612460);
  EXPECT_DOUBLE_EQ(front.calibration.intrinsic[0], 1266.417203046554);
  EXPECT_DOUBLE_EQ(front.calibration.intrinsic[2], 816.2670197447984);
  EXPECT_DOUBLE_EQ(front.calibration.intrinsic[5], 491.50706579294757);
  EXPECT_DOUBLE_EQ(front.calibration.intrinsic[8], 1.0);
  EXPECT_EQ(front.calibration.token, "1d31c729b073425e8e0202c5c6e66ee1");
  EXPECT_DOUBLE_EQ(front.calibration.sensor_to_ego.translation[0], 1.7007912397384644);
}

TEST_F(NuScenesDatasetTest, TwoVersionsLoadSceneBySceneAlongNext) {
  const NuScenesDataset d = load();
  EXPECT_EQ(d.versions, (std::vector<std::string>{"v1.0-trainval", "v1.0-test"}));
  ASSERT_EQ(d.scenes.size(), 4u);
  EXPECT_EQ(d.scenes[0].name, "scene-0061");
  EXPECT_EQ(d.scenes[1].name, "scene-9001");
  EXPECT_EQ(d.scenes[2].name, "scene-9002");
  EXPECT_EQ(d.scenes[3].name, "scene-9101");
  EXPECT_EQ(d.scenes[3].version, "v1.0-test");
  EXPECT_EQ(d.scenes[3].first_sample, 9u);
  EXPECT_EQ(d.scenes[3].num_samples, 4u);
  ASSERT_EQ(d.samples.size(), 1u + 5 + 3 + 4);
  EXPECT_EQ(d.samples[0].token, test::RealKeyframe::kSampleToken);
  EXPECT_EQ(d.locations(), (std::vector<std::string>{"singapore-onenorth", "boston-seaport"}));
  const auto index = d.indexByToken();
  ASSERT_EQ(index.size(), d.samples.size());
  for (std::size_t i = 0; i < d.samples.size(); ++i) EXPECT_EQ(index.at(d.samples[i].token), i);

  std::size_t k = 1;
  for (const auto* scenes : {&kTrainval, &kTest}) {
    for (const FixtureScene& sc : *scenes) {
      for (std::size_t i = 0; i < sc.samples.size(); ++i, ++k) {
        const SampleRecord& s = d.samples[k];
        const FixturePose& p = sc.samples[i];
        ASSERT_EQ(s.token, NuScenesFixture::sampleToken(sc.name, i)) << k;
        EXPECT_EQ(s.scene_token, NuScenesFixture::sceneToken(sc.name));
        EXPECT_EQ(s.location, sc.location);
        EXPECT_EQ(s.timestamp, p.timestamp);
        // The key frame's ego pose, not a sweep's (those are 1 km off).
        EXPECT_DOUBLE_EQ(s.x, p.x);
        EXPECT_DOUBLE_EQ(s.y, p.y);
        EXPECT_NEAR(s.yaw, p.yaw, 1e-12);
        EXPECT_EQ(s.lidar.sample_data_token, NuScenesFixture::sampleDataToken(sc.name, i, "LIDAR_TOP"));
        EXPECT_EQ(s.lidar.path,
                  (dir.path() / NuScenesFixture::keyFrameFile(sc.name, i, "LIDAR_TOP")).string());
        for (std::size_t c = 0; c < kNumCameras; ++c) {
          const std::string ch(kCameraChannels[c]);
          const SensorRecord& cam = s.cameras[c];
          EXPECT_EQ(cam.channel, ch);
          EXPECT_EQ(cam.sample_data_token, NuScenesFixture::sampleDataToken(sc.name, i, ch));
          EXPECT_EQ(cam.path, (dir.path() / NuScenesFixture::keyFrameFile(sc.name, i, ch)).string());
          EXPECT_EQ(cam.timestamp, p.timestamp + NuScenesFixture::channelOffset(1 + c));
          EXPECT_NEAR(cam.ego_pose.translation[0], p.x + 0.001 * (1 + c), 1e-9);
          EXPECT_TRUE(cam.calibration.has_intrinsic);
        }
      }
    }
  }
}

TEST_F(NuScenesDatasetTest, ExplicitVersionsInTheGivenOrder) {
  NuScenesDataset d = load({"v1.0-test"});
  ASSERT_EQ(d.samples.size(), 4u);
  EXPECT_EQ(d.samples[0].version, "v1.0-test");
  d = load({"v1.0-test", "v1.0-trainval"});
  ASSERT_EQ(d.samples.size(), 13u);
  EXPECT_EQ(d.samples[0].scene_name, "scene-9101");
  EXPECT_EQ(d.samples[4].token, test::RealKeyframe::kSampleToken);
}

TEST_F(NuScenesDatasetTest, LocationFilterKeepsOnlyThoseScenes) {
  const NuScenesDataset d = load({}, {"boston-seaport"});
  ASSERT_EQ(d.samples.size(), 9u);
  for (const auto& s : d.samples) EXPECT_EQ(s.location, "boston-seaport");
  ASSERT_EQ(d.scenes.size(), 2u);
  EXPECT_EQ(d.scenes[1].first_sample, 5u);
}

TEST_F(NuScenesDatasetTest, DetectVersionsPrefersTrainvalAndTest) {
  write();
  fixture.write("v1.0-mini", fixture.tables({}, true));
  EXPECT_EQ(NuScenesDataset::detectVersions(dir.path()),
            (std::vector<std::string>{"v1.0-trainval", "v1.0-test"}));
  fs::remove_all(dir.path() / "v1.0-trainval");
  fs::remove_all(dir.path() / "v1.0-test");
  EXPECT_EQ(NuScenesDataset::detectVersions(dir.path()), std::vector<std::string>{"v1.0-mini"});
  fs::remove_all(dir.path() / "v1.0-mini");
  test::expectError([&] { NuScenesDataset::detectVersions(dir.path()); },
                    {dir.path().string(), "no nuScenes table folder"});
  test::expectError([&] { NuScenesDataset::detectVersions(dir.path() / "nope"); }, {"nope", "not a folder"});
}

TEST_F(NuScenesDatasetTest, MissingTable) {
  write();
  fs::remove(dir.path() / "v1.0-test/ego_pose.json");
  NuScenesOptions o;
  o.dataroot = dir.path();
  test::expectError([&] { NuScenesDataset::load(o); },
                    {tablePath("v1.0-test", "ego_pose"), "table file is missing"});
  o.versions = {"v1.0-nope"};
  test::expectError([&] { NuScenesDataset::load(o); }, {"v1.0-nope", "table folder is missing"});
}

TEST_F(NuScenesDatasetTest, MalformedJsonNamesTheByteOffset) {
  write();
  // "is_key_frame": true -> tru: the lexer stops at the comma after it.
  std::string text = test::readText(dir.path() / "v1.0-test/sample_data.json");
  const std::size_t at = text.find("true", text.size() / 2);
  text.replace(at, 4, "tru");
  test::writeText(dir.path() / "v1.0-test/sample_data.json", text);
  NuScenesOptions o;
  o.dataroot = dir.path();
  test::expectError([&] { NuScenesDataset::load(o); },
                    {tablePath("v1.0-test", "sample_data"),
                     "malformed JSON at byte offset " + std::to_string(at + 3), "invalid literal"});
}

TEST_F(NuScenesDatasetTest, TruncatedAndNonArrayTables) {
  write();
  std::string text = test::readText(dir.path() / "v1.0-test/ego_pose.json");
  test::writeText(dir.path() / "v1.0-test/ego_pose.json", text.substr(0, text.size() - 40));
  NuScenesOptions o;
  o.dataroot = dir.path();
  test::expectError([&] { NuScenesDataset::load(o); },
                    {tablePath("v1.0-test", "ego_pose"), "malformed JSON at byte offset"});
  test::writeText(dir.path() / "v1.0-test/ego_pose.json", "");
  test::expectError(
      [&] { NuScenesDataset::load(o); },
      {tablePath("v1.0-test", "ego_pose"), "malformed JSON at byte offset 0 (line 1, column 1)"});
  test::writeText(dir.path() / "v1.0-test/ego_pose.json", "{\"token\": \"x\"}");
  test::expectError([&] { NuScenesDataset::load(o); },
                    {tablePath("v1.0-test", "ego_pose"), "must be a JSON array"});
  test::writeText(dir.path() / "v1.0-test/ego_pose.json", "[1, 2]");
  test::expectError([&] { NuScenesDataset::load(o); },
                    {tablePath("v1.0-test", "ego_pose"), "row 0 is a scalar, not an object"});
  test::writeText(dir.path() / "v1.0-test/ego_pose.json", "[] []");
  test::expectError([&] { NuScenesDataset::load(o); },
                    {tablePath("v1.0-test", "ego_pose"), "malformed JSON at byte offset"});
}

TEST_F(NuScenesDatasetTest, MissingFieldAndWrongType) {
  const std::string s2 = NuScenesFixture::sampleToken("scene-9101", 2);
  test.row("sample", s2).erase("timestamp");
  loadError({tablePath("v1.0-test", "sample"), "row 2 (token " + s2 + ")", "field 'timestamp' is missing"});
  test.row("sample", s2)["timestamp"] = "1533000000000000";
  loadError({tablePath("v1.0-test", "sample"), "token " + s2,
             "field 'timestamp' must be an integer, not a string"});
  test.row("sample", s2)["timestamp"] = 1.5;
  loadError({"field 'timestamp' must be an integer, not a number"});
  test.row("sample", s2)["timestamp"] = kT0;

  const std::string sd = NuScenesFixture::sampleDataToken("scene-9101", 1, "LIDAR_TOP");
  test.row("ego_pose", sd)["translation"] = {1.0, 2.0};
  loadError({tablePath("v1.0-test", "ego_pose"), "token " + sd,
             "field 'translation' must be an array of 3 numbers"});
  test.row("ego_pose", sd)["translation"] = {1.0, "2", 3.0};
  loadError({"field 'translation' must be an array of 3 numbers"});
  test.row("ego_pose", sd)["translation"] = {1.0, 2.0, 3.0};
  test.row("ego_pose", sd)["rotation"] = {0.5, 0.0, 0.0, 0.0};
  loadError({tablePath("v1.0-test", "ego_pose"), "not a unit quaternion"});
}

TEST_F(NuScenesDatasetTest, FileNamesStayInsideTheDatarootAndImageSizesAreSane) {
  const std::string sd = NuScenesFixture::sampleDataToken("scene-9101", 1, "CAM_FRONT");
  const std::string good = test.row("sample_data", sd)["filename"];
  // /dev/zero would be read forever; anything outside the dataroot is not the dataset's to name.
  for (const char* bad : {"/dev/zero", "../../../../etc/passwd", "samples/../../outside.jpg", ""}) {
    test.row("sample_data", sd)["filename"] = bad;
    loadError(
        {tablePath("v1.0-test", "sample_data"), "token " + sd,
         "field 'filename' must be a relative path inside the dataroot, not '" + std::string(bad) + "'"});
  }
  test.row("sample_data", sd)["filename"] = good;
  test.row("sample_data", sd)["width"] = 4294967296LL + 1600;  // would wrap to 1600 as an int
  loadError(
      {tablePath("v1.0-test", "sample_data"), "token " + sd, "field 'width' is 4294968896, not 0..65535"});
  test.row("sample_data", sd)["width"] = 1600;
  test.row("sample_data", sd)["height"] = -900;
  loadError({tablePath("v1.0-test", "sample_data"), "field 'height' is -900, not 0..65535"});
  test.row("sample_data", sd)["height"] = 900;
  EXPECT_NO_THROW(load());
}

TEST_F(NuScenesDatasetTest, NonFiniteNumber) {
  write();
  const std::string sd = NuScenesFixture::sampleDataToken("scene-9101", 1, "LIDAR_TOP");
  std::string text = test::readText(dir.path() / "v1.0-test/ego_pose.json");
  const std::size_t row = text.find(sd);
  const std::size_t tr = text.find("\"translation\": [", row) + 16;
  text.insert(tr, "1e999");
  text.erase(tr + 5, text.find(',', tr + 5) - (tr + 5));
  test::writeText(dir.path() / "v1.0-test/ego_pose.json", text);
  NuScenesOptions o;
  o.dataroot = dir.path();
  // JSON has no infinity; nlohmann rejects the overflowing literal.
  test::expectError([&] { NuScenesDataset::load(o); },
                    {tablePath("v1.0-test", "ego_pose"), "malformed JSON at byte offset",
                     "number overflow parsing '1e999'"});
}

TEST_F(NuScenesDatasetTest, CameraWithoutIntrinsics) {
  for (auto& r : trainval["calibrated_sensor"])
    if (r["token"] == "1d31c729b073425e8e0202c5c6e66ee1") r["camera_intrinsic"] = test::OrderedJson::array();
  loadError({tablePath("v1.0-trainval", "calibrated_sensor"), "token 1d31c729b073425e8e0202c5c6e66ee1",
             "field 'camera_intrinsic' must be an array of 3 arrays of 3 numbers"});
}

TEST_F(NuScenesDatasetTest, DanglingSampleDataTokens) {
  const std::string sd = NuScenesFixture::sampleDataToken("scene-9101", 3, "CAM_BACK");
  test.row("sample_data", sd)["sample_token"] = std::string(32, 'a');
  loadError({tablePath("v1.0-test", "sample_data"), "token " + sd,
             "sample_token '" + std::string(32, 'a') + "' is not in", tablePath("v1.0-test", "sample")});
  test.row("sample_data", sd)["sample_token"] = NuScenesFixture::sampleToken("scene-9101", 3);
  test.row("sample_data", sd)["calibrated_sensor_token"] = std::string(32, 'b');
  loadError({tablePath("v1.0-test", "sample_data"),
             "calibrated_sensor_token '" + std::string(32, 'b') + "' is not in"});
  test.row("sample_data", sd)["calibrated_sensor_token"] =
      test.row("sample_data",
               NuScenesFixture::sampleDataToken("scene-9101", 2, "CAM_BACK"))["calibrated_sensor_token"];
  test.row("sample_data", sd)["ego_pose_token"] = std::string(32, 'c');
  loadError(
      {tablePath("v1.0-test", "sample_data"), "sample_data " + sd, "CAM_BACK",
       "ego_pose_token '" + std::string(32, 'c') + "' is not in " + tablePath("v1.0-test", "ego_pose")});
}

TEST_F(NuScenesDatasetTest, DanglingSceneSampleAndSensorTokens) {
  const std::string scene = NuScenesFixture::sceneToken("scene-9101");
  test.row("scene", scene)["log_token"] = std::string(32, 'd');
  loadError({tablePath("v1.0-test", "scene"), "token " + scene,
             "log_token '" + std::string(32, 'd') + "' is not in"});
  test = fixture.tables(kTest, false);
  const std::string s0 = NuScenesFixture::sampleToken("scene-9101", 0);
  test.row("sample", s0)["scene_token"] = std::string(32, 'e');
  loadError({tablePath("v1.0-test", "sample"), "token " + s0,
             "scene_token '" + std::string(32, 'e') + "' is not in"});
  test = fixture.tables(kTest, false);
  test["calibrated_sensor"][0]["sensor_token"] = std::string(32, 'f');
  loadError(
      {tablePath("v1.0-test", "calibrated_sensor"), "sensor_token '" + std::string(32, 'f') + "' is not in"});
  test = fixture.tables(kTest, false);
  test.row("scene", scene)["first_sample_token"] = std::string(32, '1');
  loadError({tablePath("v1.0-test", "scene"), "first_sample_token '" + std::string(32, '1') + "' is not in"});
}

TEST_F(NuScenesDatasetTest, BrokenLoopingAndForeignNextChains) {
  const std::string s1 = NuScenesFixture::sampleToken("scene-9101", 1);
  test.row("sample", s1)["next"] = std::string(32, '2');
  loadError({tablePath("v1.0-test", "sample"), "token " + s1, "next '" + std::string(32, '2') + "' is not in",
             "breaks"});

  test = fixture.tables(kTest, false);
  test.row("sample", NuScenesFixture::sampleToken("scene-9101", 3))["next"] =
      NuScenesFixture::sampleToken("scene-9101", 1);
  loadError({tablePath("v1.0-test", "scene"), "scene-9101", "loops back to sample " + s1});

  // scene-9001's chain runs into scene-9002's samples.
  test = fixture.tables(kTest, false);
  trainval.row("sample", NuScenesFixture::sampleToken("scene-9001", 4))["next"] =
      NuScenesFixture::sampleToken("scene-9002", 0);
  loadError(
      {tablePath("v1.0-trainval", "sample"), "reached along the next chain of scene-9001", "scene_token"});

  trainval = fixture.tables(kTrainval, true);
  test.row("sample", NuScenesFixture::sampleToken("scene-9101", 2))["next"] = "";
  loadError({tablePath("v1.0-test", "scene"),
             "ends at sample " + NuScenesFixture::sampleToken("scene-9101", 2), "not at last_sample_token"});

  test = fixture.tables(kTest, false);
  test.row("scene", NuScenesFixture::sceneToken("scene-9101"))["nbr_samples"] = 5;
  loadError({tablePath("v1.0-test", "scene"), "nbr_samples is 5", "has 4 samples"});
}

TEST_F(NuScenesDatasetTest, SampleWithoutLidarOrCamera) {
  const std::string s2 = NuScenesFixture::sampleToken("scene-9101", 2);
  test.row("sample_data", NuScenesFixture::sampleDataToken("scene-9101", 2, "LIDAR_TOP"))["is_key_frame"] =
      false;
  loadError({tablePath("v1.0-test", "sample_data"), "sample " + s2, "has no LIDAR_TOP key frame"});
  test = fixture.tables(kTest, false);
  auto& rows = test["sample_data"];
  const std::string gone = NuScenesFixture::sampleDataToken("scene-9101", 2, "CAM_BACK_LEFT");
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i]["token"] == gone) rows.erase(i);
  loadError({tablePath("v1.0-test", "sample_data"), "sample " + s2, "(scene-9101)",
             "has no CAM_BACK_LEFT key frame"});
}

TEST_F(NuScenesDatasetTest, TwoKeyFramesOfOneChannel) {
  const std::string sweep = test["sample_data"][1]["token"];
  ASSERT_FALSE(test["sample_data"][1]["is_key_frame"].get<bool>());
  test["sample_data"][1]["is_key_frame"] = true;
  loadError({tablePath("v1.0-test", "sample_data"), "token " + sweep, "already has a", "key frame"});
}

TEST_F(NuScenesDatasetTest, DuplicateTokens) {
  test["sample"].push_back(test["sample"][0]);
  loadError({tablePath("v1.0-test", "sample"), "row 4", "token appears twice"});
  test = fixture.tables(kTest, false);
  // The same scene in both versions.
  test = fixture.tables(kTrainval, false);
  loadError({"sample " + NuScenesFixture::sampleToken("scene-9001", 0), "is also in v1.0-trainval"});
}

TEST_F(NuScenesDatasetTest, MissingSensorFileWhenRequired) {
  write();
  const fs::path file = dir.path() / NuScenesFixture::keyFrameFile("scene-9101", 1, "CAM_FRONT_LEFT");
  fs::remove(file);
  NuScenesOptions o;
  o.dataroot = dir.path();
  EXPECT_NO_THROW(NuScenesDataset::load(o));
  o.require_files = true;
  test::expectError([&] { NuScenesDataset::load(o); }, {file.string(), "CAM_FRONT_LEFT", "is missing"});
}

}  // namespace
}  // namespace lcpr
