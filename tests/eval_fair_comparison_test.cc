// Issue 23: fair comparisons. One score definition (a correct nothing on a flat scan is a
// success, every sweep pair over the same scans), complete-or-failed evaluations (partial means
// marked in every format, every gate failing), WiLD tuned like the baselines beside the paper's
// thresholds, speed verdicts per like-for-like pair, rule texts from the options used, and
// dataset roles in the reports' first lines.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/check.h"
#include "eval/dataset.h"
#include "eval/evaluate.h"
#include "eval/gates.h"
#include "eval/metrics.h"
#include "eval/paper_claims.h"
#include "eval/policy.h"
#include "eval/report.h"
#include "eval/sweep.h"
#include "io/scan_io.h"
#include "perception/detectors.h"
#include "perception/options_json.h"
#include "test_scenes.h"

namespace ironkit::eval {
namespace {
namespace fs = std::filesystem;

// --- item 4: one definition of a scan's score ---------------------------------------------

TEST(FairScore, ACorrectNothingOnAFlatScanIsASuccess) {
  const Scores s = ScoreMasks({0, 0, 0}, {0, 0, 0});
  ASSERT_TRUE(s.jsi.has_value());
  EXPECT_DOUBLE_EQ(*s.jsi, 1.0);
  EXPECT_TRUE(s.correct_nothing);
  ASSERT_TRUE(s.f1.has_value());
  EXPECT_DOUBLE_EQ(*s.f1, 1.0);
  EXPECT_FALSE(s.precision.has_value());  // no detection to be precise about
  // A detection on the flat scan is wrong: 0.
  const Scores wrong = ScoreMasks({1, 0, 0}, {0, 0, 0});
  EXPECT_DOUBLE_EQ(*wrong.jsi, 0.0);
  EXPECT_FALSE(wrong.correct_nothing);
}

TEST(FairScore, EverySweepPairIsScoredOnTheSameScans) {
  // Scan 1 is flat: pair 0 detects nothing (correct), pair 1 detects a vertex (wrong).
  // Scan 2 is labelled: both pairs score 0.5.
  const std::vector<ThresholdPair> grid = {{0.0, 0.1}, {0.1, 0.2}};
  const std::vector<std::vector<Scores>> per_scan = {
      {ScoreMasks({0, 0}, {0, 0}), ScoreMasks({1, 0}, {0, 0})},
      {ScoreMasks({1, 1}, {1, 0}), ScoreMasks({1, 1}, {1, 0})}};
  const std::vector<SweepRow> rows = AggregateSweep(grid, per_scan);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].scored_scans, 2);
  EXPECT_EQ(rows[1].scored_scans, 2);
  EXPECT_DOUBLE_EQ(*rows[0].mean_jsi, (1.0 + 0.5) / 2);
  EXPECT_DOUBLE_EQ(*rows[1].mean_jsi, (0.0 + 0.5) / 2);
  EXPECT_DOUBLE_EQ(BestThresholds(rows)->thresholds.lower, 0.0);
  // A score without a JSI would score pairs on different scans: refused.
  std::vector<std::vector<Scores>> broken = per_scan;
  broken[0][1].jsi.reset();
  EXPECT_THROW(AggregateSweep(grid, broken), Error);
}

// --- item 3: complete or failed -----------------------------------------------------------

DatasetEval ThreeScansOneUnreadableOneFailed() {
  DatasetEval e;
  e.dataset.root = "mini";
  e.dataset.name = "mini";
  e.descriptors = {"wild", "rsd"};
  for (int i = 0; i < 3; ++i) {
    ScanEval s;
    s.entry.name = "scan_" + std::to_string(i);
    s.evaluated = i != 1;
    s.status = i == 1 ? "labels_unreadable" : "ok";
    if (i == 1) s.message = "scan_1.labels.txt: not a number at line 3";
    for (const std::string& d : e.descriptors) {
      DescriptorEval de;
      de.status = s.evaluated ? "ok" : s.status;
      de.scores = ScoreMasks({1, 0}, {1, 1});  // 0.5
      if (i == 2 && d == "rsd") {
        de.status = "error";
        de.message = "RSD threw";
        de.scores = ScoreMasks({0, 0}, {1, 1});
      }
      s.descriptors[d] = de;
    }
    e.scans.push_back(s);
  }
  e.summary = Summarize(e.scans, e.descriptors);
  return e;
}

TEST(CompleteOrFailed, MissingScoresNameEveryScanAndWhy) {
  const DatasetEval e = ThreeScansOneUnreadableOneFailed();
  const std::vector<std::string> missing = MissingScores(e);
  ASSERT_EQ(missing.size(), 3u);  // scan_1 x {wild, rsd}, scan_2 x rsd
  EXPECT_NE(missing[0].find("scan_1"), std::string::npos);
  EXPECT_NE(missing[0].find("labels_unreadable"), std::string::npos) << missing[0];
  EXPECT_NE(missing[0].find("line 3"), std::string::npos) << missing[0];
  EXPECT_NE(missing[2].find("scan_2: rsd"), std::string::npos) << missing[2];
  EXPECT_NE(missing[2].find("RSD threw"), std::string::npos) << missing[2];
  const DescriptorSummary& rsd = e.summary.at("rsd");
  EXPECT_EQ(rsd.expected_scans, 3);
  EXPECT_EQ(rsd.scored_scans, 1);  // the failed run is not scored as a 0
  EXPECT_TRUE(rsd.partial());
  EXPECT_DOUBLE_EQ(*rsd.mean_jsi, 0.5);
  EXPECT_TRUE(e.summary.at("wild").partial());
}

TEST(CompleteOrFailed, PartialMeansAreMarkedInEveryFormat) {
  const DatasetEval e = ThreeScansOneUnreadableOneFailed();
  ReportInputs in;
  const std::string md = ReportMarkdown(e, in, ".");
  EXPECT_NE(md.find("(n=1 of 3, PARTIAL)"), std::string::npos) << md;
  EXPECT_NE(md.find("(n=2 of 3, PARTIAL)"), std::string::npos) << md;
  EXPECT_NE(md.find("PARTIAL EVALUATION"), std::string::npos) << md;
  EXPECT_NE(md.find("Not scored: scan_2: rsd"), std::string::npos) << md;
  EXPECT_NE(ReportHtml(e, in).find("(n=1 of 3, PARTIAL)"), std::string::npos);
  const nlohmann::json j = ResultsJson(e, in);
  EXPECT_TRUE(j["summary"]["rsd"]["partial"].get<bool>());
  EXPECT_EQ(j["summary"]["rsd"]["expected_scans"], 3);
  EXPECT_EQ(j["missing_scores"].size(), 3u);
  const std::string csv = ResultsCsv(e);
  EXPECT_NE(csv.find("mean,,partial 1 of 3,,,,,rsd,"), std::string::npos) << csv;
  // No verdict on partial means.
  for (const ClaimVerdict& v : CheckPaperClaims(e.summary)) EXPECT_FALSE(v.reproduced.has_value()) << v.text;
  // Every gate fails.
  const std::vector<std::string> fails =
      PartialGateFailures({ParseGate("rsd.mean_jsi>=0.0"), ParseGate("wild.mean_jsi>=0")}, true, 3);
  ASSERT_EQ(fails.size(), 3u);
  EXPECT_NE(fails[0].find("rsd.mean_jsi>=0.0"), std::string::npos);
  EXPECT_NE(fails[0].find("partial"), std::string::npos);
}

// The command line: a dataset with a corrupted label file fails (exit 1, naming the scan);
// --allow-missing finishes, and a --require gate that any mean passes fails then (exit 3).
int RunCli(const std::string& args, std::string* err, std::string* out = nullptr) {
  const std::string base = (fs::temp_directory_path() / ("ironkit_fair_" + std::to_string(::getpid()))).string();
  const int rc = std::system((std::string(IRONKIT_BINARY) + " eval " + args + " 2>" + base + ".err >" + base + ".out").c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  *err = slurp(base + ".err");
  if (out) *out = slurp(base + ".out");
  fs::remove(base + ".err");
  fs::remove(base + ".out");
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

void WriteLabelledScan(const std::string& path, const Scan& scan) {
  PlyMesh mesh;
  mesh.points = scan.points;
  mesh.colors = scan.colors;
  WritePly(path, mesh);
}

TEST(CompleteOrFailed, TheCommandFailsNamingTheScanUnlessAllowMissing) {
  const fs::path dir = fs::temp_directory_path() / ("ironkit_fair_ds_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  testing::RidgeSpec ridge;
  const Scan scene = testing::MakeBoardScene({ridge}, 0.004, 0.0005);
  const std::vector<double>& labels = *scene.property("label");
  WriteLabelledScan((dir / "a_good.ply").string(), scene);
  WriteLabelledScan((dir / "b_corrupt.ply").string(), scene);
  {
    std::ofstream good(dir / "a_good.labels.txt");
    for (double v : labels) good << (v != 0 ? 1 : 0) << "\n";
    std::ofstream bad(dir / "b_corrupt.labels.txt");
    bad << "0\n1\nnot-a-label\n";
  }
  const std::string out = (dir / "out").string();
  std::string err, stdout_text;
  EXPECT_EQ(RunCli(dir.string() + " -o " + out + " --descriptors wild --no-tune --no-figures", &err), 1) << err;
  EXPECT_NE(err.find("b_corrupt: wild: not scored"), std::string::npos) << err;
  EXPECT_EQ(RunCli(dir.string() + " -o " + out + " --descriptors wild --no-tune --no-figures --allow-missing", &err,
                   &stdout_text),
            0)
      << err;
  EXPECT_NE(stdout_text.find("PARTIAL"), std::string::npos) << stdout_text;
  EXPECT_EQ(RunCli(dir.string() + " -o " + out +
                       " --descriptors wild --no-tune --no-figures --allow-missing --require 'wild.mean_jsi>=0.0'",
                   &err),
            3)
      << err;
  EXPECT_NE(err.find("partial"), std::string::npos) << err;
  fs::remove_all(dir);
}

// --- items 1 and 2: WiLD tuned like the baselines; speed like for like ---------------------

TEST(FairTuning, WildTunedIsTunedByTheBaselinesProtocol) {
  const std::vector<std::string> runs = AllRuns();
  const auto wild = std::find(runs.begin(), runs.end(), "wild");
  ASSERT_NE(wild, runs.end());
  ASSERT_NE(wild + 1, runs.end());
  EXPECT_EQ(*(wild + 1), kWildTunedRun);
  EXPECT_TRUE(IsKnownRun(kWildTunedRun));
  EXPECT_EQ(DetectorOfRun(kWildTunedRun), "wild");
  EXPECT_FALSE(KeepsPaperThresholds(kWildTunedRun));
  EXPECT_TRUE(KeepsPaperThresholds("wild"));
  EXPECT_EQ(RunDisplayName("wild"), "WiLD (paper thresholds)");
  EXPECT_EQ(RunDisplayName(kWildTunedRun), "WiLD (tuned like the baselines)");
}

DescriptorSummary Complete(double jsi, double time_s) {
  DescriptorSummary s;
  s.mean_jsi = jsi;
  s.mean_descriptor_time_s = time_s;
  s.scans = s.scored_scans = s.expected_scans = s.time_scans = 10;
  return s;
}

TEST(FairClaims, AccuracyForBothWildRunsAndSpeedPerPair) {
  std::map<std::string, DescriptorSummary> summary;
  summary["wild"] = Complete(0.3657, 0.045);
  summary[kWildTunedRun] = Complete(0.80, 0.045);
  summary["rsd"] = Complete(0.5736, 1.736);
  PclWaySummary pcl;
  pcl.mean_wild_s = 1.0;
  pcl.mean_rsd_s = 1.3;  // ratio 1.30 < 1.40
  pcl.scans = 10;
  const std::vector<ClaimVerdict> v = CheckPaperClaims(summary, pcl);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0].claim, "accuracy");
  EXPECT_EQ(v[0].wild_run, "wild");
  EXPECT_EQ(v[0].reproduced, false);
  EXPECT_NE(v[0].text.find("WiLD (paper thresholds)"), std::string::npos) << v[0].text;
  EXPECT_EQ(v[1].wild_run, kWildTunedRun);
  EXPECT_EQ(v[1].reproduced, true);  // 0.80 > 1.25 x 0.5736
  EXPECT_NE(v[1].text.find("WiLD (tuned like the baselines)"), std::string::npos) << v[1].text;
  // The like-for-like PCL pair decides: 1.30 is below 1.40.
  EXPECT_EQ(v[2].claim, "speed");
  EXPECT_EQ(v[2].wild_run, "pcl");
  EXPECT_EQ(v[2].reproduced, false);
  EXPECT_NE(v[2].text.find("PCL way"), std::string::npos) << v[2].text;
  EXPECT_NE(v[2].text.find("speed ratio 1.30"), std::string::npos) << v[2].text;
  // ironkit's fast WiLD against PCL's RSD is shown, not judged (while RSD is PCL's).
  EXPECT_EQ(v[3].wild_run, "ironkit");
  const DetectorInfo* rsd = FindDetector("rsd");
  ASSERT_NE(rsd, nullptr);
  if (rsd->implementation != "ironkit") {
    EXPECT_FALSE(v[3].reproduced.has_value()) << v[3].text;
    EXPECT_NE(v[3].text.find("not like for like"), std::string::npos) << v[3].text;
  } else {
    EXPECT_EQ(v[3].reproduced, true) << v[3].text;  // 1.736 / 0.045
  }
}

// --- item 7: rule texts from the options used ----------------------------------------------

TEST(RuleTexts, FollowTheOptionsOfTheRun) {
  PerceptionOptions height = DefaultOptionsFor("height");
  height.height.extent_fraction = 0.6;
  const std::string rule = DescribeDetector(*FindDetector("height"), height);
  EXPECT_NE(rule.find("extent >= 0.6 x peak"), std::string::npos) << rule;
  EXPECT_EQ(rule.find("0.4 x peak"), std::string::npos) << rule;
  PerceptionOptions rsd = DefaultOptionsFor("rsd");
  rsd.rsd.radius = 0.05;
  EXPECT_NE(DescribeDetector(*FindDetector("rsd"), rsd).find("radius 0.05 m"), std::string::npos);

  DatasetEval e;
  e.dataset.name = e.dataset.root = "mini";
  e.descriptors = {"height"};
  e.summary = Summarize(e.scans, e.descriptors);
  ReportInputs in;
  in.options["height"] = ToJson(height);
  const std::string md = ReportMarkdown(e, in, ".");
  EXPECT_NE(md.find("extent >= 0.6 x peak"), std::string::npos) << md;
  EXPECT_EQ(md.find("0.4 x peak"), std::string::npos) << md;
  EXPECT_NE(ResultsJson(e, in)["rules"]["height"].get<std::string>().find("0.6 x peak"), std::string::npos);
}

// --- item 9: dataset roles ----------------------------------------------------------------

TEST(DatasetRoles, ReadPrintedAndChecked) {
  const fs::path dir = fs::temp_directory_path() / ("ironkit_fair_role_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  testing::RidgeSpec ridge;
  WriteLabelledScan((dir / "a.ply").string(), testing::MakeBoardScene({ridge}, 0.01, 0.0));
  std::ofstream(dir / "dataset.json") << R"({"role": "held-out"})";
  Dataset ds = ReadDataset(dir.string());
  EXPECT_EQ(ds.role, "held-out");
  DatasetEval e;
  e.dataset = ds;
  e.descriptors = {"wild"};
  e.summary = Summarize(e.scans, e.descriptors);
  ReportInputs in;
  const std::string md = ReportMarkdown(e, in, ".");
  // In the first lines: the title and the dataset line.
  const std::string head = md.substr(0, md.find("```"));
  EXPECT_NE(head.find("Role: held-out"), std::string::npos) << head;
  EXPECT_EQ(ResultsJson(e, in)["dataset_role"], "held-out");
  std::ofstream(dir / "dataset.json") << R"({"role": "evaluation"})";
  EXPECT_THROW(ReadDataset(dir.string()), FileError);
  fs::remove_all(dir);
}

TEST(DatasetRoles, TheBundledDatasetsStateTheirs) {
  EXPECT_EQ(ReadDataset(std::string(IRONKIT_SOURCE_DIR) + "/datasets/paper10").role, "development");
  EXPECT_EQ(ReadDataset(std::string(IRONKIT_SOURCE_DIR) + "/datasets/tune").role, "tuning");
}

}  // namespace
}  // namespace ironkit::eval
