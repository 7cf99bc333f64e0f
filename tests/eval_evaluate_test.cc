// End to end on small analytic scenes: statuses per scan, scores equal to a direct
// computation, the sweep reproducing the pipeline's own region, the report files, and the
// CLI's exit codes for gates.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "eval/dataset.h"
#include "eval/evaluate.h"
#include "eval/metrics.h"
#include "eval/paper_claims.h"
#include "eval/report.h"
#include "eval/sweep.h"
#include "io/scan_io.h"
#include "perception/pipeline.h"
#include "test_scenes.h"

namespace ironkit::eval {
namespace {
namespace fs = std::filesystem;

void WriteScanPly(const std::string& path, const Scan& scan, bool with_labels) {
  PlyMesh mesh;
  mesh.points = scan.points;
  mesh.colors = scan.colors;
  if (with_labels)
    mesh.properties.push_back({"label", PlyProperty::Type::kUChar, *scan.property("label")});
  WritePly(path, mesh);
}

// One folder shared by the tests of this file (written once: the scenes take a moment).
class EvalEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("ironkit_eval_e2e_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    testing::RidgeSpec ridge;  // 1.5 cm high ridge along x
    const Scan scene = testing::MakeBoardScene({ridge}, 0.004, 0.0005);
    WriteScanPly(Path("a_ridge.ply"), scene, true);
    WriteScanPly(Path("b_wrong_length.ply"), scene, true);
    std::ofstream(Path("b_wrong_length.labels.txt")) << "0 1 0\n";
    WriteScanPly(Path("c_unlabelled.ply"), scene, false);
    // A wall: every point on x = const, so no plane is aligned with +z.
    std::vector<Vec3f> wall;
    for (int i = 0; i < 80; ++i)
      for (int j = 0; j < 80; ++j) wall.emplace_back(0.f, 0.005f * i, 0.005f * j);
    Scan wall_scan = MakeScan(wall, std::vector<Rgb>(wall.size(), Rgb{100, 100, 100}));
    std::vector<double> wall_labels(wall.size(), 0.0);
    wall_labels[10] = 1.0;
    wall_scan.vertex_properties["label"] = wall_labels;
    WriteScanPly(Path("d_wall.ply"), wall_scan, true);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }
  static EvalOptions WildOnly() {
    EvalOptions o;
    o.descriptors = {"wild"};
    o.perception.threads = 2;
    return o;
  }
  static fs::path* dir_;
};
fs::path* EvalEndToEnd::dir_ = nullptr;

TEST_F(EvalEndToEnd, StatusesPerScanAndTheRestStillEvaluated) {
  const Dataset ds = ReadDataset(dir_->string());
  ASSERT_EQ(ds.scans.size(), 4u);
  EvalOptions options = WildOnly();
  options.jobs = 2;
  int callbacks = 0;
  options.on_scan_done = [&](std::size_t done, std::size_t total, const ScanEval&) {
    ++callbacks;
    EXPECT_LE(done, total);
  };
  const DatasetEval result = EvaluateDataset(ds, options);
  EXPECT_EQ(callbacks, 4);
  ASSERT_EQ(result.scans.size(), 4u);
  EXPECT_EQ(result.scans[0].status, "ok") << result.scans[0].message;
  EXPECT_EQ(result.scans[1].status, "labels_wrong_length");
  EXPECT_NE(result.scans[1].message.find("b_wrong_length.labels.txt"), std::string::npos);
  EXPECT_EQ(result.scans[2].status, "no_labels");
  EXPECT_EQ(result.scans[3].status, "no_plane") << result.scans[3].message;
  EXPECT_TRUE(result.scans[3].evaluated);
  // The wall is labelled but nothing is detected: JSI 0, counted in the mean.
  ASSERT_TRUE(result.scans[3].descriptors.at("wild").scores.jsi);
  EXPECT_EQ(*result.scans[3].descriptors.at("wild").scores.jsi, 0.0);
  const DescriptorSummary& s = result.summary.at("wild");
  EXPECT_EQ(s.scans, 2);
  EXPECT_EQ(s.scored_scans, 2);
  ASSERT_TRUE(result.scans[0].descriptors.at("wild").scores.jsi);
  EXPECT_DOUBLE_EQ(*s.mean_jsi, *result.scans[0].descriptors.at("wild").scores.jsi / 2.0);
}

TEST_F(EvalEndToEnd, ScoresEqualADirectComputationAndTheSweepReproducesThePipeline) {
  const Dataset ds = ReadDataset(dir_->string());
  const EvalOptions options = WildOnly();
  ScanEval scan_eval = EvaluateScan(ds, ds.scans[0], options, 2);
  ASSERT_TRUE(scan_eval.evaluated);
  const Scan scan = ReadScan(ds.scans[0].path);
  const Labels labels = LoadLabels(scan, ds.scans[0], options.labels);
  ASSERT_EQ(labels.status, LabelStatus::kOk);
  EXPECT_EQ(scan_eval.labelled_points, labels.count());
  PerceptionOptions p = OptionsFor("wild", ds, &ds.scans[0], options);
  p.threads = 2;
  const PerceptionResult result = RunPerception(scan, p);
  ASSERT_FALSE(result.garment.empty());
  // Independent count of A n B and A u B over the input vertices.
  std::vector<char> a(scan.input_vertex_count, 0);
  for (std::size_t g = 0; g < result.garment.size(); ++g)
    if (result.garment_wrinkle[g]) a[scan.input_index[result.garment[g]]] = 1;
  std::size_t inter = 0, uni = 0;
  for (std::size_t v = 0; v < a.size(); ++v) {
    inter += a[v] && labels.per_vertex[v];
    uni += a[v] || labels.per_vertex[v];
  }
  ASSERT_GT(uni, 0u);
  const DescriptorEval& d = scan_eval.descriptors.at("wild");
  ASSERT_TRUE(d.scores.jsi);
  EXPECT_DOUBLE_EQ(*d.scores.jsi, double(inter) / double(uni));
  EXPECT_DOUBLE_EQ(d.wrinkleness, result.wrinkleness);
  // The descriptor time is the sum of the detector's own stages of that same run (issue 12
  // item 7: two runs' times were compared with a 0.5 s tolerance on millisecond values).
  ASSERT_TRUE(d.descriptor_time_s);
  const DescriptorEval same = ScoreResult(scan, result, labels.per_vertex);
  ASSERT_TRUE(same.descriptor_time_s);
  EXPECT_DOUBLE_EQ(*same.descriptor_time_s, result.Timing("normals") + result.Timing("descriptor"));
  EXPECT_GT(*d.descriptor_time_s, 0.0);

  // Re-thresholding the normalised image at the pipeline's thresholds gives its own region.
  const std::vector<ThresholdPair> grid = {{p.region.lower_threshold, p.region.upper_threshold},
                                           {0.0, 0.05}};
  const std::vector<Scores> sweep = SweepScan(scan, result, labels.per_vertex, grid, p.region);
  ASSERT_EQ(sweep.size(), 2u);
  EXPECT_EQ(sweep[0].intersection, inter);
  EXPECT_EQ(sweep[0].union_size, uni);
  EXPECT_NE(sweep[1].detected, sweep[0].detected);

  // The evaluation's own consistency flag agrees (WiLD's region is a band on its image).
  EvalOptions with_sweep = options;
  with_sweep.sweep_grid = grid;
  const ScanEval swept = EvaluateScan(ds, ds.scans[0], with_sweep, 2);
  EXPECT_TRUE(swept.descriptors.at("wild").sweep_reproduces_run);
  ASSERT_EQ(swept.descriptors.at("wild").sweep.size(), 2u);
  EXPECT_EQ(swept.descriptors.at("wild").sweep[0].intersection, inter);
}

// Issue 25: the PCL way is timed on the named scans only (eval --pcl-way-scans), and the
// speed verdict names them; the scores do not change.
TEST_F(EvalEndToEnd, PclWayIsTimedOnTheFirstScansOnlyAndTheVerdictNamesThem) {
  const Dataset ds = ReadDataset(dir_->string());
  ASSERT_EQ(ds.scans.size(), 4u);
  EXPECT_EQ(FirstScanNames(ds, -1).size(), 4u);
  EXPECT_TRUE(FirstScanNames(ds, 0).empty());
  EXPECT_EQ(FirstScanNames(ds, 1), std::set<std::string>{"a_ridge"});
  EvalOptions options = WildOnly();
  options.descriptors = {"wild", "rsd"};
  options.jobs = 2;
  const DatasetEval every = EvaluateDataset(ds, options);
  options.pcl_way_only = FirstScanNames(ds, 1);
  const DatasetEval first = EvaluateDataset(ds, options);
  ASSERT_EQ(first.scans.size(), 4u);
  ASSERT_TRUE(every.scans[0].pcl_way);
  ASSERT_TRUE(first.scans[0].pcl_way);
  EXPECT_GT(first.scans[0].pcl_way->garment_points, 0u);
  for (std::size_t i = 1; i < 4; ++i) EXPECT_FALSE(first.scans[i].pcl_way) << first.scans[i].entry.name;
  EXPECT_EQ(first.scans[0].descriptors.at("rsd").scores.intersection,
            every.scans[0].descriptors.at("rsd").scores.intersection);
  EXPECT_EQ(first.scans[0].descriptors.at("wild").scores.jsi, every.scans[0].descriptors.at("wild").scores.jsi);
  const PclWaySummary pcl = SummarizePclWay(first.scans);
  EXPECT_EQ(pcl.scans, 1);
  EXPECT_EQ(pcl.of_scans, 4);
  EXPECT_EQ(pcl.scan_names, std::vector<std::string>{"a_ridge"});
  bool named = false;
  for (const ClaimVerdict& v : CheckPaperClaims(first.summary, pcl))
    if (v.wild_run == "pcl") named = v.text.find("1 of 4 scans: a_ridge") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST_F(EvalEndToEnd, ReportFilesAndSchema) {
  const Dataset ds = ReadDataset(dir_->string());
  const DatasetEval result = EvaluateDataset(ds, WildOnly());
  ReportInputs inputs;
  inputs.command_line = "ironkit eval test";
  inputs.machine = DetectMachine();
  inputs.thresholds["wild"] = {{0.4, 0.95}, "paper III-B"};
  const fs::path out = *dir_ / "report";
  WriteReport(out.string(), result, inputs);
  for (const char* f : {"results.json", "results.csv", "report.md", "report.html"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "results.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* k : {"dataset", "options", "scans", "summary"}) EXPECT_TRUE(j.contains(k)) << k;
  ASSERT_EQ(j["scans"].size(), 4u);
  const nlohmann::json& s0 = j["scans"][0];
  for (const char* k : {"scan", "file", "points", "garment_points", "labelled_points", "descriptors"})
    EXPECT_TRUE(s0.contains(k)) << k;
  for (const char* k : {"jsi", "precision", "recall", "f1", "wrinkleness", "descriptor_time_s",
                        "total_time_s", "status"})
    EXPECT_TRUE(s0["descriptors"]["wild"].contains(k)) << k;
  EXPECT_EQ(j["scans"][2]["status"], "no_labels");
  EXPECT_TRUE(j["summary"]["wild"].contains("mean_jsi"));
  EXPECT_EQ(j["summary"]["wild"]["scans"], 2);
  // The summary round-trips for --reference gates.
  const auto summary = ReadSummary((out / "results.json").string());
  EXPECT_DOUBLE_EQ(*summary.at("wild").mean_jsi, *result.summary.at("wild").mean_jsi);
  std::ifstream md(out / "report.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("| WiLD (paper thresholds) | JSI (%) |"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("64.43"), std::string::npos);
  // Issue 12 item 1: the count behind every mean, in every format.
  for (const char* k : {"scored_scans", "precision_scans", "recall_scans", "f1_scans", "time_scans"})
    EXPECT_TRUE(j["summary"]["wild"].contains(k)) << k;
  EXPECT_EQ(summary.at("wild").f1_scans, result.summary.at("wild").f1_scans);
  // Two of the four scans are not scored (no labels, labels of the wrong length): partial.
  const std::string n = "(n=" + std::to_string(result.summary.at("wild").scored_scans) + " of 4, PARTIAL)";
  EXPECT_NE(text.str().find(n), std::string::npos) << text.str();
  std::ifstream html(out / "report.html");
  std::stringstream html_text;
  html_text << html.rdbuf();
  EXPECT_NE(html_text.str().find(n), std::string::npos);
}

TEST_F(EvalEndToEnd, ReportShowsNoBandForADetectorWithItsOwnRegionStage) {
  const Dataset ds = ReadDataset(dir_->string());
  EvalOptions options = WildOnly();
  options.descriptors = {"wild", "height"};
  const DatasetEval result = EvaluateDataset(ds, options);
  ReportInputs inputs;
  inputs.thresholds["wild"] = {{0.4, 0.95}, "paper III-B"};
  inputs.thresholds["height"] = {{0.4, 0.95}, "absolute heights"};
  const std::string md = ReportMarkdown(result, inputs, dir_->string());
  EXPECT_NE(md.find("| WiLD (paper thresholds) | 0.40 | 0.95 | paper III-B |"), std::string::npos) << md;
  EXPECT_NE(md.find("| height | - | - | absolute heights |"), std::string::npos) << md;
}

int RunCli(const std::string& args, std::string* err) {
  const std::string err_file = (fs::temp_directory_path() / ("ironkit_eval_err_" + std::to_string(::getpid()))).string();
  const int rc = std::system((std::string(IRONKIT_BINARY) + " eval " + args + " 2>" + err_file + " >/dev/null").c_str());
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  *err = ss.str();
  fs::remove(err_file);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST_F(EvalEndToEnd, CliGateExitCodes) {
  const std::string data = Path("a_ridge.ply");
  const std::string out = Path("cli_out");
  std::string err;
  EXPECT_EQ(RunCli(data + " -o " + out + " --descriptors wild --no-tune --require 'wild.mean_jsi>=0'", &err), 0) << err;
  EXPECT_TRUE(fs::exists(fs::path(out) / "report.html"));
  EXPECT_EQ(RunCli(data + " -o " + out + " --descriptors wild --no-tune --require 'wild.mean_jsi>=1.01'", &err), 3);
  EXPECT_NE(err.find("wild.mean_jsi>=1.01"), std::string::npos) << err;
  // Usage errors: a gate on a descriptor that is not run, an unknown descriptor.
  EXPECT_EQ(RunCli(data + " -o " + out + " --descriptors wild --require 'rsd.mean_jsi>=0'", &err), 2);
  EXPECT_NE(err.find("rsd"), std::string::npos) << err;
  EXPECT_EQ(RunCli(data + " -o " + out + " --descriptors nope", &err), 2);
  // A missing dataset is an error naming it.
  EXPECT_EQ(RunCli(Path("missing") + " -o " + out, &err), 1);
  EXPECT_NE(err.find("missing"), std::string::npos) << err;
}

}  // namespace
}  // namespace ironkit::eval

namespace ironkit::eval {
namespace {

// Issue 11 item 6: garment IoU per scan and its mean (with its n) in every report format.
TEST(GarmentIou, MeanWithCountInJsonCsvMarkdownAndHtml) {
  DatasetEval e;
  e.dataset.name = "g";
  e.dataset.root = "g";
  e.descriptors = {"wild"};
  const std::optional<double> ious[] = {0.9, std::nullopt, 0.5};
  for (int i = 0; i < 3; ++i) {
    ScanEval s;
    s.entry.name = "s" + std::to_string(i);
    s.entry.path = "g/s" + std::to_string(i) + ".ply";
    s.evaluated = true;
    s.segmentation_jsi = ious[i];
    s.descriptors["wild"].status = "ok";
    e.scans.push_back(s);
  }
  e.summary = Summarize(e.scans, e.descriptors);
  const GarmentSummary g = SummarizeGarment(e.scans);
  ASSERT_TRUE(g.mean_iou);
  EXPECT_DOUBLE_EQ(*g.mean_iou, 0.7);
  EXPECT_EQ(g.scans, 2);
  EXPECT_EQ(g.evaluated, 3);
  ReportInputs in;
  const nlohmann::json j = ResultsJson(e, in);
  EXPECT_DOUBLE_EQ(j["garment_iou"]["mean"].get<double>(), 0.7);
  EXPECT_EQ(j["garment_iou"]["scans"], 2);
  EXPECT_DOUBLE_EQ(j["scans"][0]["segmentation_jsi"].get<double>(), 0.9);
  const std::string csv = ResultsCsv(e);
  EXPECT_NE(csv.find("garment_points,garment_iou,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",0.9,"), std::string::npos) << csv;
  const std::string want = "mean 70.00 % (n=2 of 3 scans";
  EXPECT_NE(ReportMarkdown(e, in, ".").find(want), std::string::npos);
  EXPECT_NE(ReportHtml(e, in).find(want), std::string::npos);
  // No truth anywhere: said so, no mean.
  for (ScanEval& s : e.scans) s.segmentation_jsi.reset();
  EXPECT_FALSE(SummarizeGarment(e.scans).mean_iou);
  EXPECT_TRUE(ResultsJson(e, in)["garment_iou"]["mean"].is_null());
  EXPECT_NE(ReportMarkdown(e, in, ".").find("not scored"), std::string::npos);
}

// The report states where the labels come from, in its first lines, from dataset.json.
TEST(EvalReport, PrintsTheDatasetsLabelRuleFirst) {
  DatasetEval e;
  e.dataset.name = "d";
  ReportInputs in;
  e.dataset.manifest_json = R"({"labels": "synthetic, rule: relief above 0.25 of its own peak"})";
  const std::string md = ReportMarkdown(e, in, ".");
  const std::size_t at = md.find("Labels: synthetic, rule: relief above 0.25 of its own peak.");
  ASSERT_NE(at, std::string::npos) << md;
  EXPECT_LT(at, md.find("Table I"));
  e.dataset.manifest_json = R"({"label_rule": "older rule text"})";
  EXPECT_NE(ReportMarkdown(e, in, ".").find("Labels: synthetic, rule: older rule text."), std::string::npos);
  e.dataset.manifest_json = "{}";
  EXPECT_NE(ReportHtml(e, in).find("Labels: not stated"), std::string::npos);
}

}  // namespace
}  // namespace ironkit::eval
