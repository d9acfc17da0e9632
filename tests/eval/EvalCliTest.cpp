// lcpr eval end to end on a tiny synthetic dataset: results.json agrees with the metrics that
// NumPy recomputes from descriptors.npy and the position files, report.html is well-formed XML
// holding every plot, an unreadable frame is listed and skipped (and --strict stops at it).
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "eval/EvalSamples.hpp"
#include "eval/EvalTestData.hpp"
#include "support/JsonFile.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

using nlohmann::json;

/// Recomputes every applicable experiment's Recall@N and both max F1 values by brute force from
/// the .npy files, and checks the day / night subsets; exits 1 listing the differences.
const char* kRecompute = R"PY(
import json, sys
import numpy as np
out = sys.argv[1]
r = json.load(open(out + '/results.json'))
dbxy = np.load(out + '/database_positions.npy')
qxy = np.load(out + '/query_positions.npy')
night = np.load(out + '/query_night.npy').astype(bool)
ns = r['settings']['recall_ns']
radius = r['settings']['positive_radius_m']
problems, checked = [], 0

def f1_of(acc, ok):
    tp = int((acc & ok).sum()); fp = int((acc & ~ok).sum()); fn = int((~acc & ok).sum())
    if tp + fp == 0 or tp + fn == 0:
        return None
    p, rc = tp / (tp + fp), tp / (tp + fn)
    return 2 * p * rc / (p + rc) if p + rc > 0 else 0.0

def check(name, db, Q, metrics, mask):
    global checked
    dbv = ~np.isnan(db).any(1)
    qv = ~np.isnan(Q).any(1) & mask
    d2 = ((Q[qv][:, None, :] - db[dbv][None, :, :]) ** 2).sum(-1)
    geo = np.sqrt(((qxy[qv][:, None, :] - dbxy[dbv][None, :, :]) ** 2).sum(-1))
    order = np.argsort(d2, axis=1, kind='stable')[:, :max(ns)]
    match = np.take_along_axis(geo, order, 1) <= radius
    has = (geo <= radius).any(1)
    if metrics['queries_evaluated'] != int(has.sum()):
        problems.append('%s: %d evaluated, numpy %d' % (name, metrics['queries_evaluated'], has.sum()))
    for n in ns:
        c = int(match[has, :n].any(1).sum())
        if c != metrics['correct_at_n'][str(n)]:
            problems.append('%s: R@%d correct %s, numpy %d' % (name, n, metrics['correct_at_n'][str(n)], c))
    top1 = np.take_along_axis(d2, order[:, :1], 1)[:, 0][has]
    ok = match[has, 0]
    lo = top1.min() - 0.1 if top1.min() - 0.1 > 0 else top1.min()
    sweep = [f1_of(top1 < t, ok) for t in np.linspace(lo, top1.max() + 0.1, 1000)]
    sweep = max([f for f in sweep if f is not None] or [0.0])
    exact = [f1_of(top1 <= t, ok) for t in np.unique(top1)]
    exact = max([f for f in exact if f is not None] or [0.0])
    if abs(sweep - metrics['max_f1_sweep']) > 1e-6:
        problems.append('%s: max F1 %.6f, numpy %.6f' % (name, metrics['max_f1_sweep'], sweep))
    if abs(exact - metrics['max_f1_exact']) > 1e-6:
        problems.append('%s: exact max F1 %.6f, numpy %.6f' % (name, metrics['max_f1_exact'], exact))
    checked += 1

for m in r['models']:
    D = np.load(out + '/' + r['files']['descriptors'][m['label']]).astype(np.float64)
    nd = m['descriptor_rows']['database'][1]
    if D.shape != (m['descriptor_rows']['total'], 256):
        problems.append('shape %s' % (D.shape,))
    for e in m['experiments']:
        a, b = e['descriptor_rows']
        if e['metrics'] is None:
            base = m['experiments'][0]['descriptor_rows']
            if not np.array_equal(D[a:b], D[base[0]:base[1]], equal_nan=True):
                problems.append(e['id'] + ': not applicable but differs from the baseline')
            continue
        check(m['label'] + ' ' + e['id'], D[:nd], D[a:b], e['metrics'], np.ones(b - a, bool))
    base = m['experiments'][0]['descriptor_rows']
    for name, mask in (('day', ~night), ('night', night)):
        if name in m['subsets']:
            check(m['label'] + ' ' + name, D[:nd], D[base[0]:base[1]], m['subsets'][name]['metrics'], mask)
print('checked %d metric sets' % checked)
if problems:
    print('\n'.join(problems))
    sys.exit(1)
)PY";

/// Parses report.html as XML (it is written as XHTML) and with html.parser; checks the ids of the
/// plots and tables given, that each chart draws something, and that nothing is loaded from outside.
const char* kCheckReport = R"PY(
import sys, re
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
text = open(sys.argv[1], encoding='utf-8').read()
root = ET.fromstring(text)
ids = {el.get('id'): el for el in root.iter() if el.get('id')}
missing = [i for i in sys.argv[2].split(',') if i and i not in ids]
problems = ['missing #' + i for i in missing]
for i, el in ids.items():
    if el.tag.endswith('}svg'):
        drawn = [x for x in el.iter() if x.tag.split('}')[1] in ('polyline', 'rect', 'circle')]
        if len(drawn) < 2:
            problems.append('#%s draws nothing' % i)
class P(HTMLParser):
    tags = 0
    def handle_starttag(self, tag, attrs):
        self.tags += 1
p = P(); p.feed(text); p.close()
for bad in ('<script', '<link', 'src=', 'url(', 'https://', '@import'):
    if bad in text:
        problems.append('external or active content: ' + bad)
urls = set(re.findall(r'http://[^"]+', text)) - {'http://www.w3.org/2000/svg', 'http://www.w3.org/1999/xhtml'}
if urls:
    problems.append('urls: %s' % urls)
print('%d elements, %d ids, %d tags' % (len(list(root.iter())), len(ids), p.tags))
if problems:
    print('\n'.join(problems)); sys.exit(1)
)PY";

struct EvalFixture {
  test::TempDir dir;
  test::SynthEvalData data;
  std::filesystem::path checkpoint;
  EvalFixture() : data(test::SynthEvalData::make(dir.path())), checkpoint(dir / "lcpr.pth") {
    test::writeRandomCheckpoint(checkpoint, Variant::Lcpr, 21);
  }
  std::string common() const {
    return " --dataroot " + test::shellQuote(data.dataroot.string()) + " --splits " +
           test::shellQuote(data.splits.string()) + " --image-size " + test::kTestImageSize +
           " --range-size " + test::kTestRangeSize + " --threads 1";
  }
};

TEST(EvalCli, AllExperimentsMatchTheDescriptorsAndTheReportHoldsEveryPlot) {
  EvalFixture f;
  const auto out = f.dir / "eval";
  const auto r = test::runLcpr("eval --checkpoint " + test::shellQuote(f.checkpoint.string()) + f.common() +
                               " --batch-size 4 --out " + test::shellQuote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("database: "), std::string::npos) << "no progress lines:\n" << r.output;
  EXPECT_NE(r.output.find("Recall@1 "), std::string::npos);
  EXPECT_NE(r.output.find("report: "), std::string::npos);

  const json res = test::readJson(out / "results.json");
  EXPECT_EQ(res["format"], "lcpr-eval");
  ASSERT_EQ(res["models"].size(), 1u);
  const json& m = res["models"][0];
  EXPECT_EQ(m["label"], "LCPR");
  EXPECT_EQ(m["variant"], "lcpr");
  EXPECT_EQ(m["load"]["layout"], "net");
  EXPECT_EQ(m["experiments"].size(), 19u);
  EXPECT_TRUE(m["failures"].empty());
  ASSERT_TRUE(m["subsets"].contains("night")) << m["subsets"].dump();
  for (const json& e : m["experiments"]) {
    ASSERT_TRUE(e["metrics"].is_object()) << e["id"];
    EXPECT_EQ(e["metrics"]["pr_curve_sweep"]["threshold"].size(),
              e["metrics"]["pr_curve_sweep"]["recall"].size());
  }
  EXPECT_EQ(res["settings"]["lidar_occlusion"]["rows"], json::array({0, 2}));

  const auto check = test::runPython(kRecompute, {out.string()});
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("checked 21 metric sets"), std::string::npos) << check.output;
  const auto html =
      test::runPython(kCheckReport, {(out / "report.html").string(),
                                     "summary,pr,chart-pr,occlusion,table-occlusion,chart-occlusion,"
                                     "lighting,chart-brightness,table-day-night,chart-day-night,yaw,"
                                     "chart-yaw,table-experiments,failures,settings"});
  EXPECT_EQ(html.exit_code, 0) << html.output;
}

TEST(EvalCli, SigtermKeepsThePreviousOutputsWhole) {
  EvalFixture f;
  const auto out = f.dir / "eval";
  const auto args = [&](const std::filesystem::path& checkpoint) {
    return "eval --checkpoint " + test::shellQuote(checkpoint.string()) + f.common() + " --out " +
           test::shellQuote(out.string());
  };
  const auto first = test::runLcpr(args(f.checkpoint));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::string old_results = test::readText(out / "results.json");
  const std::string old_descriptors = test::readText(out / "descriptors.npy");
  test::writeText(out / "notes.txt", "the user's own file");
  // Other weights, so that a new set would differ from the old one.
  const std::filesystem::path other = f.dir / "other.pth";
  test::writeRandomCheckpoint(other, Variant::Lcpr, 22);
  const std::filesystem::path log = f.dir / "terminated.log";
  const int pid = test::spawnLcpr(args(other), log);
  ASSERT_GT(pid, 0);
  const auto staging = out.string() + ".tmp." + std::to_string(pid);
  for (int i = 0; i < 6000 && !std::filesystem::exists(staging); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(std::filesystem::exists(staging)) << test::readText(log);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ::kill(pid, SIGTERM);
  EXPECT_EQ(test::waitForExit(pid, 120), 128 + SIGTERM) << test::readText(log);
  const std::string text = test::readText(log);
  EXPECT_NE(
      text.find("lcpr: SIGTERM: evaluation stopped; the previous outputs in " + out.string() + " are kept"),
      std::string::npos)
      << text;
  EXPECT_EQ(test::readText(out / "results.json"), old_results);
  EXPECT_EQ(test::readText(out / "descriptors.npy"), old_descriptors);
  EXPECT_TRUE(std::filesystem::exists(out / "notes.txt"));
  EXPECT_FALSE(std::filesystem::exists(staging));
  // Uninterrupted, the new set replaces the old one whole and the user's file stays.
  const auto second = test::runLcpr(args(other));
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_NE(test::readText(out / "descriptors.npy"), old_descriptors);
  EXPECT_EQ(test::readText(out / "notes.txt"), "the user's own file");
  for (const auto& e : std::filesystem::directory_iterator(f.dir.path()))
    EXPECT_EQ(e.path().filename().string().find("eval.tmp."), std::string::npos)
        << "left behind: " << e.path();
}

TEST(EvalCli, SeveralCheckpointsMakeTheAblationTable) {
  EvalFixture f;
  const auto lidar = f.dir / "lidar.pth";
  test::writeRandomCheckpoint(lidar, Variant::LcprL, 22);
  const auto out = f.dir / "ablation";
  const auto r =
      test::runLcpr("eval --checkpoint " + test::shellQuote(f.checkpoint.string()) + " --checkpoint " +
                    test::shellQuote(lidar.string()) + " --label full --label lidar-only" + f.common() +
                    " --experiments occlusion,yaw --yaw 180 --quiet --out " + test::shellQuote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json res = test::readJson(out / "results.json");
  ASSERT_EQ(res["models"].size(), 2u);
  EXPECT_EQ(res["models"][1]["label"], "lidar-only");
  EXPECT_EQ(res["models"][1]["variant"], "lcpr-l");  // read from the checkpoint's keys
  for (const json& e : res["models"][1]["experiments"]) {
    EXPECT_EQ(e["applicable"], e["kind"] != "camera-blackout") << e["id"];
  }
  EXPECT_TRUE(std::filesystem::exists(out / "descriptors_lidar-only.npy"));
  const auto check = test::runPython(kRecompute, {out.string()});
  EXPECT_EQ(check.exit_code, 0) << check.output;
  const auto html = test::runPython(
      kCheckReport, {(out / "report.html").string(), "ablation,table-ablation,chart-occlusion,chart-yaw"});
  EXPECT_EQ(html.exit_code, 0) << html.output;
  // Experiments not run are said so, and the page is still whole.
  const auto none =
      test::runLcpr("eval --checkpoint " + test::shellQuote(f.checkpoint.string()) + f.common() +
                    " --experiments none --quiet --out " + test::shellQuote((f.dir / "none").string()));
  ASSERT_EQ(none.exit_code, 0) << none.output;
  const std::string page = test::readText(f.dir / "none/report.html");
  EXPECT_NE(page.find("not run in this evaluation"), std::string::npos);
  EXPECT_EQ(
      test::runPython(kCheckReport, {(f.dir / "none/report.html").string(), "chart-pr,table-experiments"})
          .exit_code,
      0);
  // A training run's metrics.jsonl puts its curves (validation Recall@N and loss per epoch) in the
  // report; a line that is not JSON is an error naming the file and the line.
  test::writeText(f.dir / "metrics.jsonl",
                  "{\"kind\":\"run\",\"epochs\":2}\n"
                  "{\"kind\":\"validation\",\"epoch\":0,\"recall@1\":70.0,\"recall@5\":90.0}\n"
                  "{\"kind\":\"step\",\"epoch\":1,\"step\":1,\"loss\":0.4}\n"
                  "{\"kind\":\"epoch\",\"epoch\":1,\"loss\":0.3,\"recall@1\":60.0,\"recall@5\":85.0}\n"
                  "{\"kind\":\"epoch\",\"epoch\":2,\"loss\":0.2,\"recall@1\":80.0,\"recall@5\":95.0}\n");
  const auto curves = test::runLcpr("eval --checkpoint " + test::shellQuote(f.checkpoint.string()) +
                                    f.common() + " --experiments none --quiet --training-log " +
                                    test::shellQuote((f.dir / "metrics.jsonl").string()) + " --out " +
                                    test::shellQuote((f.dir / "curves").string()));
  ASSERT_EQ(curves.exit_code, 0) << curves.output;
  const auto doc = nlohmann::json::parse(test::readText(f.dir / "curves/results.json"));
  ASSERT_EQ(doc["training"]["epochs"].size(), 3u);
  EXPECT_EQ(doc["training"]["epochs"][2]["recall@1"], 80.0);
  EXPECT_EQ(test::runPython(kCheckReport, {(f.dir / "curves/report.html").string(),
                                           "training,chart-training-recall,chart-training-loss"})
                .exit_code,
            0);
  // lcpr report puts the runs side by side: the ablation's two models, the run without
  // experiments and the one with training curves, as a table on stdout, JSON rows and a page.
  const auto q = [](const std::filesystem::path& p) { return " " + test::shellQuote(p.string()); };
  const auto cmp = test::runLcpr("report" + q(out) + q(f.dir / "none") + q(f.dir / "curves") + " --out" +
                                 q(f.dir / "cmp.html") + " --json" + q(f.dir / "cmp.json"));
  ASSERT_EQ(cmp.exit_code, 0) << cmp.output;
  const json rows = test::readJson(f.dir / "cmp.json")["rows"];
  ASSERT_EQ(rows.size(), 4u) << rows.dump();
  EXPECT_EQ(rows[0]["run"], "ablation");
  EXPECT_EQ(rows[1]["model"], "lidar-only");
  EXPECT_EQ(rows[1]["variant"], "lcpr-l");
  for (std::size_t m = 0; m < 2; ++m) {
    for (const json& e : res["models"][m]["experiments"]) {
      const json& metrics = e["metrics"];
      const json want = metrics.is_object() ? metrics["recall_at_n_percent"]["1"] : json(nullptr);
      if (e["id"] == "baseline")
        EXPECT_EQ(rows[m]["recall@1"], want);
      else
        EXPECT_EQ(rows[m]["experiments"][e["id"].get<std::string>()], want) << e["id"];
    }
  }
  EXPECT_TRUE(rows[2]["training"].is_null());
  EXPECT_EQ(rows[3]["run"], "curves");
  EXPECT_EQ(rows[3]["training"]["initial_recall@1"], 70.0);
  EXPECT_EQ(rows[3]["training"]["best_recall@1"], 80.0);
  EXPECT_EQ(rows[3]["training"]["best_epoch"], 2.0);
  EXPECT_EQ(rows[3]["training"]["last_loss"], 0.2);
  EXPECT_NE(cmp.output.find("| ablation / lidar-only | lcpr-l |"), std::string::npos) << cmp.output;
  EXPECT_NE(cmp.output.find("70.00 -> 80.00 (best 80.00 @ 2)"), std::string::npos) << cmp.output;
  const auto page_check =
      test::runPython(kCheckReport, {(f.dir / "cmp.html").string(),
                                     "runs,table-runs,experiments,table-runs-experiments,"
                                     "curves,chart-runs-validation,chart-runs-loss,table-sources"});
  EXPECT_EQ(page_check.exit_code, 0) << page_check.output;
  // Runs named by the same folder name get their parents' names; what is not a run is one line.
  std::filesystem::create_directories(f.dir / "a/eval");
  std::filesystem::create_directories(f.dir / "b/eval");
  std::filesystem::copy_file(f.dir / "curves/results.json", f.dir / "a/eval/results.json");
  std::filesystem::copy_file(f.dir / "metrics.jsonl", f.dir / "b/eval/metrics.jsonl");
  const auto same = test::runLcpr("report" + q(f.dir / "a/eval") + q(f.dir / "b/eval/metrics.jsonl"));
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.output.find("| a/eval |"), std::string::npos) << same.output;
  EXPECT_NE(same.output.find("| b/eval | - |"), std::string::npos) << same.output;
  std::filesystem::create_directories(f.dir / "empty");
  for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
           {q(f.dir / "empty"), "neither results.json"},
           {q(f.dir / "nothing-here"), "nothing-here: no such file or folder"},
           {q(f.dir / "a/eval") + q(f.dir / "none") + " --label x", "--label: 1 labels for 2 runs"},
           {q(f.dir / "cmp.json"), "cmp.json: not an lcpr-eval results document"},
       }) {
    const auto bad = test::runLcpr("report" + args);
    EXPECT_EQ(bad.exit_code, 1) << args << "\n" << bad.output;
    EXPECT_NE(bad.output.find("lcpr: error: "), std::string::npos) << bad.output;
    EXPECT_NE(bad.output.find(says), std::string::npos) << bad.output;
  }
  test::writeText(f.dir / "metrics.jsonl", "{\"kind\":\"run\"}\n{broken\n");
  const auto broken = test::runLcpr("eval --checkpoint " + test::shellQuote(f.checkpoint.string()) +
                                    f.common() + " --experiments none --quiet --training-log " +
                                    test::shellQuote((f.dir / "metrics.jsonl").string()) + " --out " +
                                    test::shellQuote((f.dir / "curves").string()));
  EXPECT_EQ(broken.exit_code, 1) << broken.output;
  EXPECT_EQ(std::count(broken.output.begin(), broken.output.end(), '\n'), 1) << broken.output;
  EXPECT_NE(broken.output.find((f.dir / "metrics.jsonl").string() + ":2: not JSON"), std::string::npos)
      << broken.output;
  // A line nested far deeper than a metrics line is (copying it would recurse once per level and
  // overflow the stack): refused at once, by the report and by the evaluation's training curves.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  std::filesystem::create_directories(f.dir / "deep");
  test::writeText(f.dir / "deep/metrics.jsonl",
                  "{\"kind\":\"run\"}\n{\"kind\":\"epoch\",\"epoch\":1,\"loss\":" + deep + "}\n");
  const std::string deep_log = (f.dir / "deep/metrics.jsonl").string();
  for (const std::string& args :
       {"report " + test::shellQuote(deep_log),
        "eval --checkpoint " + test::shellQuote(f.checkpoint.string()) + f.common() +
            " --experiments none --quiet --training-log " + test::shellQuote(deep_log) + " --out " +
            test::shellQuote((f.dir / "deep/eval").string())}) {
    const auto refused = test::runLcpr(args);
    EXPECT_EQ(refused.exit_code, 1) << args << "\n" << refused.output;
    EXPECT_NE(refused.output.find(deep_log + ":2: JSON nested deeper than 32"), std::string::npos)
        << refused.output;
    // One line: the log is read before anything is evaluated.
    EXPECT_EQ(std::count(refused.output.begin(), refused.output.end(), '\n'), 1) << refused.output;
  }
}

TEST(EvalCli, AnUnreadableFrameIsListedAndSkippedUnlessStrict) {
  EvalFixture f;
  const EvalSamples samples = EvalSamples::load(f.data.dataroot, f.data.splits, SplitRole::Test);
  const std::string token = samples.queries[0].token;
  const std::filesystem::path sweep = samples.queries[0].lidar.path;
  test::writeText(sweep, "1234567");  // 7 bytes: not whole points
  const auto out = f.dir / "skip";
  const auto r = test::runLcpr("eval --checkpoint " + test::shellQuote(f.checkpoint.string()) + f.common() +
                               " --experiments lidar-occlusion --out " + test::shellQuote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json res = test::readJson(out / "results.json");
  const json& failures = res["models"][0]["failures"];
  ASSERT_EQ(failures.size(), 1u) << failures.dump();
  EXPECT_EQ(failures[0]["token"], token);
  EXPECT_EQ(failures[0]["set"], "queries");
  EXPECT_NE(failures[0]["message"].get<std::string>().find(sweep.filename().string()), std::string::npos);
  EXPECT_EQ(res["models"][0]["queries_described"], samples.queries.size() - 1);
  EXPECT_EQ(res["models"][0]["experiments"][0]["metrics"]["queries"], samples.queries.size() - 1);
  EXPECT_NE(test::readText(out / "report.html").find(sweep.filename().string()), std::string::npos);
  EXPECT_EQ(test::runPython(kRecompute, {out.string()}).exit_code, 0);

  const auto strict = test::runLcpr("eval --checkpoint " + test::shellQuote(f.checkpoint.string()) +
                                    f.common() + " --experiments none --strict --quiet --out " +
                                    test::shellQuote((f.dir / "strict").string()));
  EXPECT_EQ(strict.exit_code, 1) << strict.output;
  const std::vector<std::string> errors = test::errorLines(strict.output);
  EXPECT_EQ(errors.size(), 1u) << strict.output;
  for (const std::string& line : errors) EXPECT_NE(line.find(sweep.string()), std::string::npos) << line;
  EXPECT_FALSE(std::filesystem::exists(f.dir / "strict/results.json"));
}

TEST(EvalCli, AnEditedSplitsFileOrOneOfAnotherDatarootIsRefused) {
  EvalFixture f;
  const std::string text = test::readText(f.data.splits);
  const auto evalWith = [&](const std::filesystem::path& splits, const std::filesystem::path& dataroot) {
    return test::runLcpr(
        "eval --checkpoint " + test::shellQuote(f.checkpoint.string()) + " --dataroot " +
        test::shellQuote(dataroot.string()) + " --splits " + test::shellQuote(splits.string()) +
        " --image-size " + test::kTestImageSize + " --range-size " + test::kTestRangeSize +
        " --threads 1 --experiments none --quiet --out " + test::shellQuote((f.dir / "o").string()));
  };
  const auto expectRefused = [&](const test::CommandResult& r, const std::vector<std::string>& pieces) {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    for (const std::string& p : pieces)
      EXPECT_NE(r.output.find(p), std::string::npos) << p << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(f.dir / "o" / "results.json"));
  };
  // A test query moved by 1000 m (it would silently drop out of the evaluation).
  const nlohmann::json doc = nlohmann::json::parse(text);
  std::string token;
  double x = 0.0;
  for (const auto& e : doc["samples"])
    if (e["role"] == "test") {
      token = e["token"].get<std::string>();
      x = e["x"].get<double>();
      break;
    }
  ASSERT_FALSE(token.empty());
  const std::string from = "\"token\":\"" + token + "\",\"x\":" + nlohmann::json(x).dump();
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  std::string moved = text;
  moved.replace(at, from.size(), "\"token\":\"" + token + "\",\"x\":" + nlohmann::json(x + 1000.0).dump());
  test::writeText(f.dir / "moved.json", moved);
  expectRefused(evalWith(f.dir / "moved.json", f.data.dataroot),
                {"moved.json", "checksum", "does not match"});
  // A well-formed file of another dataroot: the same synthetic recipe with another seed.
  const std::filesystem::path other = f.dir / "other";
  ASSERT_EQ(
      test::runLcpr("synth --quiet --out " + test::shellQuote(other.string()) +
                    " --seed 99 --locations synth-city-a --logs 2 --scenes 1 --frames 6 --image-size 36x64 "
                    "--city-size 500 --threads 1")
          .exit_code,
      0);
  ASSERT_EQ(
      test::runLcpr("prepare --dataroot " + test::shellQuote(other.string()) +
                    " --location synth-city-a --out " + test::shellQuote((f.dir / "other.json").string()))
          .exit_code,
      0);
  expectRefused(evalWith(f.dir / "other.json", f.data.dataroot), {"other.json", "lcpr prepare"});
}

TEST(EvalCli, BadOptionsAreOneLineErrors) {
  test::TempDir dir;
  test::writeRandomCheckpoint(dir / "ck.pth", Variant::Lcpr, 1);
  test::writeText(dir / "splits.json", "{}");
  const std::string base = "eval --dataroot " + test::shellQuote(dir.path().string()) + " --splits " +
                           test::shellQuote((dir / "splits.json").string()) + " --out " +
                           test::shellQuote((dir / "o").string());
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {" --checkpoint " + test::shellQuote((dir / "missing.pth").string()), "missing.pth"},
      {" --checkpoint " + test::shellQuote((dir / "ck.pth").string()) + " --image-size 64x100", "64x100"},
      {" --checkpoint " + test::shellQuote((dir / "ck.pth").string()) + " --experiments yaw,rain", "rain"},
      {" --checkpoint " + test::shellQuote((dir / "ck.pth").string()) + " --queries dropped", "--queries"},
      {" --checkpoint " + test::shellQuote((dir / "ck.pth").string()) + " --brightness=-1", "-1"},
      {" --checkpoint " + test::shellQuote((dir / "ck.pth").string()), "splits.json"},
  };
  for (const Case& c : cases) {
    const auto r = test::runLcpr(base + c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
}

}  // namespace
}  // namespace lcpr
