// The Python module (python/lcpr_module.cpp) against the command line: on the real keyframe, its
// descriptors (from files, and from NumPy images at camera size and at full size), its range
// image, and its place database's answers equal what lcpr describe / project / index / query
// write; on a synthetic world, its descriptors of the database frames (from files and from
// arrays) and a range image too; the world's splits file reads back; bad inputs raise lcpr.Error with the
// CLI's message. Runs /usr/bin/python3 with the module built into <build>/python.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "eval/EvalTestData.hpp"
#include "support/TestEnv.hpp"

namespace lcpr::test {
namespace {

namespace fs = std::filesystem;

const char* kInputs = R"PY(
import sys
import numpy as np
out = sys.argv[1]
rng = np.random.default_rng(5)
db = rng.standard_normal((50, 256)).astype(np.float32)
db /= np.linalg.norm(db, axis=1, keepdims=True)
queries = (db[:7] + 0.05 * rng.standard_normal((7, 256))).astype(np.float32)
np.save(out + '/db.npy', db)
np.save(out + '/queries.npy', queries)
np.save(out + '/positions.npy', rng.uniform(-100, 100, (50, 2)))
open(out + '/tokens.txt', 'w').write(''.join('place-%02d\n' % i for i in range(50)))
)PY";

const char* kCompare = R"PY(
import json, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
import lcpr
d, ck, lidar = sys.argv[2], sys.argv[3], sys.argv[4]
cams = sys.argv[5:11]
problems = []
def check(ok, what):
    if not ok:
        problems.append(what)

m = lcpr.Model(ck, image_size=(64, 192), range_size=(8, 288))
check(m.variant == 'lcpr', 'variant ' + m.variant)
cli = np.array(json.load(open(d + '/describe.json'))['descriptor'], dtype=np.float32)
files = m.describe_files(lidar, cams)
check(files.dtype == np.float32 and files.shape == (256,), 'shape %s' % (files.shape,))
check(np.array_equal(files, cli), 'describe_files differs from lcpr describe by %g' % np.abs(files - cli).max())
points = np.fromfile(lidar, dtype=np.float32).reshape(-1, 5)
small = lcpr.camera_images(cams, 64, 192)
check(small.shape == (6, 64, 192, 3) and small.dtype == np.uint8, 'camera_images shape %s' % (small.shape,))
check(np.array_equal(m.describe(list(small), points), cli), 'describe(arrays at camera size) differs')
full = lcpr.camera_images(cams, 900, 1600)
check(np.array_equal(m.describe([full[i] for i in range(6)], points), cli), 'describe(full-size arrays) differs')

r = lcpr.range_image(points, 8, 288)
cli_r = np.fromfile(d + '/range.f32', dtype=np.float32).reshape(8, 288)
check(np.array_equal(r, cli_r), 'range_image differs from lcpr project')

db = lcpr.PlaceDatabase(256)
tokens = [t for t in open(d + '/tokens.txt').read().split('\n') if t]
db.add(np.load(d + '/db.npy'), tokens, np.load(d + '/positions.npy'))
check(len(db) == 50 and db.dim == 256, 'database size')
queries = np.load(d + '/queries.npy')
answer = json.load(open(d + '/query.json'))['queries']
for name, base in (('built', db), ('loaded', lcpr.PlaceDatabase.load(d + '/places.lcprdb'))):
    ids, dist = base.search(queries, 5)
    check(ids.shape == (7, 5), name + ' ids shape')
    for i, a in enumerate(answer):
        want = [x['token'] for x in a['matches']]
        got = [base.tokens()[j] for j in ids[i]]
        check(got == want, '%s query %d: %s, lcpr query %s' % (name, i, got, want))
        check(np.allclose(dist[i], [x['distance'] for x in a['matches']], rtol=1e-6, atol=1e-7), '%s distances %d' % (name, i))
db.save(d + '/py.lcprdb')
check(lcpr.PlaceDatabase.load(d + '/py.lcprdb').tokens() == tokens, 'saved database tokens')

splits = lcpr.read_splits(d + '/splits.json')
doc = json.load(open(d + '/splits.json'))
check([s['token'] for s in splits['samples']] == [s['token'] for s in doc['samples']], 'splits tokens')
check([s['role'] for s in splits['samples']] == [s['role'] for s in doc['samples']], 'splits roles')
check(splits['counts']['database'] == doc['counts']['database'], 'splits counts')

# The synthetic world's database frames: from their files and from arrays, the descriptors of
# lcpr describe --splits (one frame a batch); the first sweep's range image, lcpr project's.
frames = [line.split() for line in open(d + '/frames.txt').read().split('\n') if line]
cli_synth = np.load(d + '/synth.npy')
check(len(frames) == cli_synth.shape[0] and len(frames) >= 3, 'synthetic frames %d' % len(frames))
for i, f in enumerate(frames):
    lidar_f, cams_f = f[3], f[4:10]
    got = m.describe_files(lidar_f, cams_f)
    check(np.array_equal(got, cli_synth[i]), 'synthetic frame %d: describe_files differs by %g' % (i, np.abs(got - cli_synth[i]).max()))
    sweep = np.fromfile(lidar_f, dtype=np.float32).reshape(-1, 5)
    check(np.array_equal(m.describe(list(lcpr.camera_images(cams_f, 64, 192)), sweep), cli_synth[i]),
          'synthetic frame %d: describe(arrays) differs' % i)
first = np.fromfile(frames[0][3], dtype=np.float32).reshape(-1, 5)
check(np.array_equal(lcpr.range_image(first, 8, 288), np.fromfile(d + '/synth_range.f32', dtype=np.float32).reshape(8, 288)),
      'synthetic range_image differs from lcpr project')

def raises(call, message, what):
    try:
        call()
    except lcpr.Error as e:
        check(str(e) == message, '%s: %r, expected %r' % (what, str(e), message))
        return
    except Exception as e:
        problems.append('%s raised %s: %s' % (what, type(e).__name__, e))
        return
    problems.append(what + ' did not raise')
cli_errors = json.load(open(d + '/cli_errors.json'))
raises(lambda: lcpr.Model(d + '/missing.pth', (64, 192), (8, 288)), cli_errors['missing'], 'a missing checkpoint')
raises(lambda: lcpr.PlaceDatabase.load(d + '/damaged.lcprdb'), cli_errors['damaged'], 'a damaged database')
raises(lambda: lcpr.read_splits(d + '/edited.json'), cli_errors['edited'], 'an edited splits file')
raises(lambda: m.describe(list(small)[:5], points), 'images: expected 6 H x W x 3 uint8 arrays in camera order, got 5', 'five images')
raises(lambda: lcpr.range_image(points[:, :4]), 'points: expected an N x 5 float32 array (x, y, z, intensity, ring), got 2 dimensions', 'four columns')
raises(lambda: lcpr.Model(ck, (64, 100), (8, 288)), 'image size 64x100: the camera width must be a multiple of 32 (the image branch has stride 32)', 'a width not a multiple of 32')
m8 = lcpr.Model(ck, (64, 192), (8, 288), precision='int8', calibration=d + '/calibration.json')
cli8 = np.array(json.load(open(d + '/describe-int8.json'))['descriptor'], dtype=np.float32)
check(np.array_equal(m8.describe_files(lidar, cams), cli8), 'int8: describe_files differs from lcpr describe --precision int8')
check(m8.info['precision'] == 'int8', 'int8: info precision %r' % m8.info['precision'])
raises(lambda: lcpr.Model(ck, (64, 192), (8, 288), precision='int8'), cli_errors['int8'], 'int8 without a calibration')
# layout='measured': timed once into LCPR_CACHE_DIR, the same descriptor within float rounding.
import os
os.environ['LCPR_CACHE_DIR'] = d + '/layout-cache'
mm = lcpr.Model(ck, (64, 192), (8, 288), layout='measured')
check(os.path.isfile(d + '/layout-cache/inference-layouts.json'), 'layout=measured: no cache file')
check(mm.info['inference_layout'] in mm.info['inference_layout_ms'], 'layout=measured: info %r' % mm.info)
check(m.info['inference_layout'] != '', 'layout=cpu: no inference_layout in info')
check(np.abs(mm.describe_files(lidar, cams) - cli).max() < 1e-4, 'layout=measured: descriptor differs')
raises(lambda: lcpr.Model(ck, (64, 192), (8, 288), layout='fast'), 'layout: "fast" is neither "cpu" nor "measured"', 'an unknown layout')
print('checked %d descriptor values, %d range pixels, %d queries, %d synthetic frames' % (cli.size, r.size, len(answer), len(frames)))
if problems:
    print('\n'.join(problems))
    sys.exit(1)
)PY";

/// The message of the CLI's one error line, without "lcpr: error: " and the newline.
std::string cliMessage(const CommandResult& r) {
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const std::string prefix = "lcpr: error: ";
  EXPECT_EQ(r.output.rfind(prefix, 0), 0u) << r.output;
  std::string m = r.output.substr(std::min(prefix.size(), r.output.size()));
  while (!m.empty() && m.back() == '\n') m.pop_back();
  return m;
}

TEST(PythonModule, EqualsTheCommandLineOnTheRealKeyframeAndRaisesItsErrors) {
  TempDir dir;
  const RealKeyframeFiles frame = RealKeyframeFiles::find();
  const fs::path& lidar = frame.lidar;
  const fs::path ck = dir / "lcpr.pth";
  writeRandomCheckpoint(ck, Variant::Lcpr, 31);
  const std::string camera_args = frame.cameraOptions();
  const std::string sizes = " --image-size 64x192 --range-size 8x288 --threads 1";
  const CommandResult d = runLcpr("describe --checkpoint" + shellArg(ck) + " --lidar" + shellArg(lidar) +
                                  camera_args + sizes + " --out" + shellArg(dir / "describe.json"));
  ASSERT_EQ(d.exit_code, 0) << d.output;
  const CommandResult p = runLcpr("project --lidar" + shellArg(lidar) + " --range-size 8x288 --out" +
                                  shellArg(dir / "range.f32"));
  ASSERT_EQ(p.exit_code, 0) << p.output;
  const CommandResult in = runPython(kInputs, {dir.path().string()});
  ASSERT_EQ(in.exit_code, 0) << in.output;
  const CommandResult index =
      runLcpr("index --descriptors" + shellArg(dir / "db.npy") + " --tokens" + shellArg(dir / "tokens.txt") +
              " --positions" + shellArg(dir / "positions.npy") + " --out" + shellArg(dir / "places.lcprdb"));
  ASSERT_EQ(index.exit_code, 0) << index.output;
  const CommandResult query =
      runLcpr("query --db" + shellArg(dir / "places.lcprdb") + " --descriptors" +
              shellArg(dir / "queries.npy") + " -k 5 --out" + shellArg(dir / "query.json"));
  ASSERT_EQ(query.exit_code, 0) << query.output;

  // A synthetic world: its database frames described by the CLI (one frame a batch, as the module
  // describes), the first sweep projected; its splits file, an edited copy, a damaged database:
  // the CLI's messages.
  const SynthEvalData world = SynthEvalData::make(dir.path());
  writeText(dir / "frames.txt", world.frameList(SplitRole::Database));
  const CommandResult synth_d =
      runLcpr("describe --checkpoint" + shellArg(ck) + " --dataroot" + shellArg(world.dataroot) +
              " --splits" + shellArg(world.splits) + " --role database --batch-size 1 --quiet" + sizes +
              " --out" + shellArg(dir / "synth.npy"));
  ASSERT_EQ(synth_d.exit_code, 0) << synth_d.output;
  const CommandResult synth_p =
      runLcpr("project --lidar" + shellArg(world.samplesOf(SplitRole::Database).at(0).lidar.path) +
              " --range-size 8x288 --out" + shellArg(dir / "synth_range.f32"));
  ASSERT_EQ(synth_p.exit_code, 0) << synth_p.output;
  std::string text = readText(world.splits);
  const std::string role = "\"role\":\"database\"";
  ASSERT_NE(text.find(role), std::string::npos);
  text.replace(text.find(role), role.size(), "\"role\":\"test\"");
  writeText(dir / "edited.json", text);
  std::string db = readText(dir / "places.lcprdb");
  db[db.size() / 2] ^= 0x5a;
  writeText(dir / "damaged.lcprdb", db);
  nlohmann::json errors = {
      {"missing",
       cliMessage(runLcpr("describe --checkpoint" + shellArg(dir / "missing.pth") + " --lidar" +
                          shellArg(lidar) + camera_args + sizes + " --out" + shellArg(dir / "x.json")))},
      {"damaged", cliMessage(runLcpr("query --db" + shellArg(dir / "damaged.lcprdb") + " --descriptors" +
                                     shellArg(dir / "queries.npy") + " --out" + shellArg(dir / "x.json")))},
      {"edited", cliMessage(runLcpr("describe --checkpoint" + shellArg(ck) + " --dataroot" +
                                    shellArg(world.dataroot) + " --splits" + shellArg(dir / "edited.json") +
                                    " --role database" + sizes + " --out" + shellArg(dir / "x.npy")))},
  };
  // int8: the world's calibration of the checkpoint, the real keyframe described with it.
  const CommandResult cal =
      runLcpr("calibrate --checkpoint" + shellArg(ck) + " --dataroot" + shellArg(world.dataroot) +
              " --splits" + shellArg(world.splits) + " --frames 4 --held-out 2 --quiet" + sizes + " --out" +
              shellArg(dir / "calibration.json"));
  ASSERT_EQ(cal.exit_code, 0) << cal.output;
  const std::string int8 = " --precision int8 --calibration" + shellArg(dir / "calibration.json");
  const CommandResult d8 =
      runLcpr("describe --checkpoint" + shellArg(ck) + " --lidar" + shellArg(lidar) + camera_args + sizes +
              int8 + " --out" + shellArg(dir / "describe-int8.json"));
  ASSERT_EQ(d8.exit_code, 0) << d8.output;
  errors["int8"] =
      cliMessage(runLcpr("describe --checkpoint" + shellArg(ck) + " --lidar" + shellArg(lidar) + camera_args +
                         sizes + " --precision int8 --out" + shellArg(dir / "x.json")));
  writeText(dir / "cli_errors.json", errors.dump());

  std::vector<std::string> args = {(binaryDir() / "python").string(), dir.path().string(), ck.string()};
  for (const std::string& f : frame.paths()) args.push_back(f);
  const CommandResult r = runPython(kCompare, args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::printf("%s", r.output.c_str());
}

// Online loop closure from Python (lcpr.LoopCloser): the frames of a drive there and back, fed in
// time order, give the loop closures `lcpr loops --verify` gives at the same threshold, with the
// same relative poses.
const char* kLoops = R"PY(
import json, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
import lcpr
d, ck = sys.argv[2], sys.argv[3]
lines = [l.split() for l in open(d + '/frames.txt') if l.strip()]
mount = [float(x) for x in open(d + '/mount.txt').read().split()]
m = lcpr.Model(ck, image_size=(64, 192), range_size=(8, 288))
lc = lcpr.LoopCloser(m, threshold=10.0, exclude_recent=10.0, lidar_to_vehicle=mount)
got = {}
for token, t, lidar, *cams in lines:
    images = lcpr.camera_images(cams, 64, 192)
    c = lc.add_frame(list(images), np.fromfile(lidar, dtype=np.float32).reshape(-1, 5), int(t), token)
    if c is not None:
        assert c['information'].shape == (6, 6) and c['verified']
        got[(c['id'], c['matched_id'])] = c
assert len(lc) == len(lines) and len(lc.closures) == len(got)
edges = json.load(open(d + '/edges.json'))['edges']
want = {(e['from_token'], e['to_token']): e for e in edges}
print('python loop closures %d, lcpr loops %d' % (len(got), len(want)))
assert set(got) == set(want), (sorted(got), sorted(want))
for k, e in want.items():
    assert np.allclose(got[k]['translation'], e['translation'], atol=1e-3), (got[k]['translation'], e['translation'])
    assert abs(got[k]['fitness'] - e['fitness']) < 1e-3
try:
    lcpr.LoopCloser(m)
    raise SystemExit('a LoopCloser without a threshold was accepted')
except lcpr.Error as e:
    assert 'threshold' in str(e), str(e)
try:
    lcpr.LoopCloser(m, thresholds=d + '/missing.json')
    raise SystemExit('a missing thresholds file was accepted')
except lcpr.Error as e:
    assert 'missing.json' in str(e), str(e)
print('ok')
)PY";

TEST(PythonModule, LoopCloserGivesTheLoopsOfTheCommandLine) {
  TempDir dir;
  const SynthEvalData world = SynthEvalData::make(dir.path(), 8);
  const std::filesystem::path ck = dir / "lcpr.pth";
  writeRandomCheckpoint(ck, Variant::Lcpr, 3);
  const CommandResult cli =
      runLcpr("loops --checkpoint" + shellArg(ck) +
              " --image-size 64x192 --range-size 8x288 --threads 1 --quiet "
              "--batch-size 1 --dataroot" +
              shellArg(world.dataroot) +
              " --scene scene-0001,scene-0002 --exclude-recent 10 --threshold 10 --verify --edges" +
              shellArg(dir / "edges.json"));
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  const std::vector<SampleRecord> drive = world.driveThereAndBack();
  ASSERT_EQ(drive.size(), 16u);
  writeText(dir / "frames.txt", SynthEvalData::timedFrameList(drive));
  writeText(dir / "mount.txt", SynthEvalData::mountText(drive.front(), ' ') + "\n");
  const CommandResult r =
      runPython(kLoops, {(binaryDir() / "python").string(), dir.path().string(), ck.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ok"), std::string::npos) << r.output;
  std::printf("%s", r.output.c_str());
}

}  // namespace
}  // namespace lcpr::test
