// The orchestration of `ironkit eval` in the eval library (eval/run.h, issue 24 item 5), tested
// without the command line: gates and floors of a finished evaluation, the registered
// thresholds and the thresholds file's checks; and (through the CLI) the paper-preset row,
// which is the paper's pipeline whatever --config and --set say.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/check.h"
#include "eval/metrics.h"
#include "eval/policy.h"
#include "eval/run.h"
#include "perception/detectors.h"
#include "perception/presets.h"

namespace ironkit::eval {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("eval_run_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Two scans, both scored by "wild": JSI 0.5 and 1.0 (mean 0.75).
DatasetEval TwoScans() {
  DatasetEval e;
  e.dataset.root = e.dataset.name = "mini";
  e.descriptors = {"wild"};
  for (int i = 0; i < 2; ++i) {
    ScanEval s;
    s.entry.name = "scan_" + std::to_string(i);
    s.evaluated = true;
    DescriptorEval d;
    d.status = "ok";
    d.scores = i == 0 ? ScoreMasks({1, 0}, {1, 1}) : ScoreMasks({1, 1}, {1, 1});
    s.descriptors["wild"] = d;
    e.scans.push_back(s);
  }
  e.summary = Summarize(e.scans, e.descriptors);
  return e;
}

TEST(FinishReport, GatesAndFloorsDecideAndEveryLineIsReportedAndWritten) {
  const fs::path out = TempDir("finish");
  const DatasetEval e = TwoScans();
  std::vector<std::string> errors;
  int reports = 0;
  RunHooks hooks;
  hooks.error = [&](const std::string& line) { errors.push_back(line); };
  hooks.report = [&](const std::string& dir, const DatasetEval& r, const ReportInputs& in) {
    ++reports;
    EXPECT_EQ(dir, out.string());
    EXPECT_EQ(r.scans.size(), 2u);
    EXPECT_EQ(in.gates.size(), 2u);
  };
  ReportOptions o;
  o.gates = ParseGates({"wild.mean_jsi>=0.7", "wild.mean_jsi>=0.8"});
  ReportInputs inputs;
  ReportOutcome outcome = FinishReport(out.string(), e, &inputs, o, hooks);
  EXPECT_FALSE(outcome.passed);
  EXPECT_FALSE(outcome.incomplete);
  ASSERT_EQ(errors.size(), 1u);  // only the failed gate
  EXPECT_NE(errors[0].find("wild.mean_jsi>=0.8"), std::string::npos) << errors[0];
  EXPECT_EQ(reports, 1);
  for (const char* f : {"results.json", "results.csv", "report.md", "report.html"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_NE(ReadText(out / "report.md").find("wild.mean_jsi>=0.8"), std::string::npos);

  // A per-scan floor above scan_0's 0.5 fails although the mean holds.
  Floors floors;
  floors.source = "floors.json";
  floors.descriptors["wild"].mean_jsi = 0.7;
  floors.descriptors["wild"].scans = {{"scan_0", 0.6}, {"scan_1", 0.9}};
  ReportOptions with_floors;
  with_floors.floors = floors;
  with_floors.gate_prefix = "mini: ";
  errors.clear();
  ReportInputs inputs2;
  hooks.report = nullptr;
  outcome = FinishReport(out.string(), e, &inputs2, with_floors, hooks);
  EXPECT_FALSE(outcome.passed);
  ASSERT_GE(errors.size(), 2u);
  EXPECT_NE(errors[0].find("scan_0"), std::string::npos) << errors[0];
  for (const std::string& line : errors) EXPECT_EQ(line.rfind("mini: ", 0), 0u) << line;
  floors.descriptors["wild"].scans["scan_0"] = 0.45;
  with_floors.floors = floors;
  errors.clear();
  ReportInputs inputs3;
  EXPECT_TRUE(FinishReport(out.string(), e, &inputs3, with_floors, hooks).passed);
  EXPECT_TRUE(errors.empty());
  fs::remove_all(out);
}

TEST(FinishReport, AScanNotScoredFailsEveryGate) {
  const fs::path out = TempDir("partial");
  DatasetEval e = TwoScans();
  e.scans[1].descriptors["wild"].status = "error";
  e.scans[1].descriptors["wild"].message = "threw";
  e.summary = Summarize(e.scans, e.descriptors);
  std::vector<std::string> errors;
  RunHooks hooks;
  hooks.error = [&](const std::string& line) { errors.push_back(line); };
  ReportOptions o;
  o.gates = ParseGates({"wild.mean_jsi>=0.1"});  // would pass on the scored scan alone
  ReportInputs inputs;
  const ReportOutcome outcome = FinishReport(out.string(), e, &inputs, o, hooks);
  EXPECT_TRUE(outcome.incomplete);
  EXPECT_FALSE(outcome.passed);
  ASSERT_EQ(errors.size(), 2u);  // the missing score, then the failed gate
  EXPECT_NE(errors[0].find("scan_1"), std::string::npos) << errors[0];
  fs::remove_all(out);
}

TEST(Gates, UsageProblemsNameTheGate) {
  const Gate ref = ParseGate("wild.mean_jsi>=ref.wild.mean_jsi-0.02");
  EXPECT_EQ(GateUsageProblem(ref, {"wild"}, true), "");
  EXPECT_EQ(GateUsageProblem(ref, {"wild"}, false),
            "gate 'wild.mean_jsi>=ref.wild.mean_jsi-0.02' uses 'ref.wild.mean_jsi' but no --reference was given");
  EXPECT_EQ(GateUsageProblem(ParseGate("rsd.mean_jsi>=0.1"), {"wild", "height"}, false),
            "gate 'rsd.mean_jsi>=0.1' needs descriptor 'rsd', which is not in --descriptors (wild, height)");
  EXPECT_THROW(ParseGates({"wild.mean_jsi>=0.1", "wild.mean_jsi=>"}), Error);
}

TEST(Shards, ScansOfShardKeepOrderAndCoverEveryScanOnce) {
  std::vector<DatasetScan> scans;
  for (int i = 0; i < 20; ++i) scans.push_back(DatasetScan{});
  for (int i = 0; i < 20; ++i) scans[i].name = "scan_" + std::to_string(i);
  EXPECT_EQ(ScansOfShard(scans, ShardSpec{}).size(), 20u);
  std::size_t total = 0;
  for (int k = 1; k <= 3; ++k) {
    const std::vector<DatasetScan> mine = ScansOfShard(scans, ShardSpec{k, 3});
    total += mine.size();
    for (std::size_t i = 1; i < mine.size(); ++i)
      EXPECT_LT(std::stoi(mine[i - 1].name.substr(5)), std::stoi(mine[i].name.substr(5)));
    for (const DatasetScan& s : mine) EXPECT_EQ(ShardOf(s.name, 3), k);
  }
  EXPECT_EQ(total, 20u);
}

EvalOptions WildAndPaper() {
  EvalOptions o;
  o.descriptors = {"wild", kPaperRun, "rsd"};
  o.perception_for["wild"] = DefaultOptionsFor("wild");
  o.perception_for[kPaperRun] = PaperOptions(DefaultOptionsFor("wild"));
  o.perception_for["rsd"] = DefaultOptionsFor("rsd");
  o.perception = o.perception_for.at("wild");
  return o;
}

TEST(Thresholds, RegisteredOnesAreWrittenAndAFileIsOnlyUsedByTheSameRun) {
  const fs::path out = TempDir("thresholds");
  EvalOptions options = WildAndPaper();
  ThresholdsOptions o;
  o.outdir = out.string();
  o.command = "test";
  o.build = {{"version", "test"}};
  std::vector<std::string> errors;
  RunHooks hooks;
  hooks.error = [&](const std::string& line) { errors.push_back(line); };
  const ThresholdsRun run = ChooseThresholds(options, o, hooks);
  ASSERT_EQ(run.status, RunStatus::kOk);
  EXPECT_EQ(run.written, (out / "thresholds.json").string());
  EXPECT_EQ(run.thresholds.choices.at(kPaperRun).source, FindDetector("wild")->thresholds_source + " (paper preset)");
  EXPECT_DOUBLE_EQ(run.thresholds.choices.at("rsd").thresholds.lower, FindDetector("rsd")->lower_threshold);

  // The file, read back by a run with the same options: the same thresholds.
  ThresholdsOptions from_file = o;
  from_file.outdir = (out / "second").string();
  from_file.thresholds_file = run.written;
  const ThresholdsRun again = ChooseThresholds(options, from_file, hooks);
  ASSERT_EQ(again.status, RunStatus::kOk) << (errors.empty() ? "" : errors[0]);
  EXPECT_EQ(again.written, "");  // a run with a thresholds file writes none
  EXPECT_EQ(ChoicesJson(again.thresholds.choices), ChoicesJson(run.thresholds.choices));

  // ... and refused, naming the file and the difference, by a run with other options.
  options.perception_for["rsd"].normals.radius *= 1.5;
  const ThresholdsRun refused = ChooseThresholds(options, from_file, hooks);
  EXPECT_EQ(refused.status, RunStatus::kUsage);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].rfind(run.written + ": its thresholds were chosen with other options", 0), 0u) << errors[0];
  EXPECT_NE(errors[0].find("options.rsd.normals.radius"), std::string::npos) << errors[0];
  fs::remove_all(out);
}

// --- the paper row through the CLI ---

// `ironkit eval ARGS` (stdout and stderr to files in dir); its exit code.
int RunEval(const fs::path& dir, const std::string& args) {
  const std::string command = std::string(IRONKIT_BINARY) + " eval " + args + " >" + (dir / "stdout.txt").string() +
                              " 2>" + (dir / "stderr.txt").string();
  const int rc = std::system(command.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// The thresholds file's per-run options and thresholds of `--tune-only` with `extra` options
// (no scan is run: the registered thresholds of each run, from its options).
json TuneOnly(const fs::path& dir, const std::string& name, const std::string& extra) {
  const fs::path out = dir / name;
  const std::string data = std::string(IRONKIT_SOURCE_DIR) + "/datasets/paper10";
  EXPECT_EQ(RunEval(dir, data + " -o " + out.string() + " --descriptors wild,paper --no-tune --tune-only -q " + extra),
            0)
      << ReadText(dir / "stderr.txt");
  std::ifstream in(out / "thresholds.json");
  return json::parse(in, nullptr, false);
}

TEST(PaperRow, IsThePapersPipelineWhateverConfigAndSetSay) {
  if (!fs::exists(std::string(IRONKIT_SOURCE_DIR) + "/datasets/paper10")) GTEST_SKIP() << "datasets/paper10 absent";
  const fs::path dir = TempDir("paper_row");
  const json plain = TuneOnly(dir, "plain", "");
  std::ofstream(dir / "config.json") << R"({"normals": {"radius": 0.025}, "region": {"min_blob_area_m2": 0.001}})";
  const json changed = TuneOnly(dir, "changed",
                                "--config " + (dir / "config.json").string() +
                                    " --set region.lower_threshold=0.3 --set wild.radius=0.025");
  ASSERT_TRUE(plain.is_object() && changed.is_object());
  const json& before = plain["fingerprint"]["options"];
  const json& after = changed["fingerprint"]["options"];
  // --config and --set reach ironkit's WiLD ...
  EXPECT_EQ(after["wild"]["region"]["lower_threshold"], 0.3);
  EXPECT_EQ(after["wild"]["normals"]["radius"], 0.025);
  EXPECT_EQ(after["wild"]["wild"]["radius"], 0.025);
  EXPECT_EQ(changed["thresholds"]["wild"]["source"], "--config/--set");
  // ... but not the paper row: every option as without them, the paper's band and its source.
  EXPECT_EQ(after["paper"], before["paper"]);
  EXPECT_EQ(after["paper"]["region"]["lower_threshold"], 0.4);
  EXPECT_EQ(changed["thresholds"]["paper"], plain["thresholds"]["paper"]);
  EXPECT_NE(changed["thresholds"]["paper"]["source"].get<std::string>().find("(paper preset)"), std::string::npos);
  // The help says so.
  EXPECT_EQ(RunEval(dir, "--help"), 0);
  EXPECT_NE(ReadText(dir / "stdout.txt").find("--config and --set do not apply to it"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ironkit::eval
