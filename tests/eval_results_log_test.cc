// The eval results log, --resume, shards and --merge: records round-trip exactly, a cut last
// line is dropped, shards are stable and cover every scan once, a merge checks its shards, and
// end to end through the CLI an interrupted run keeps its finished scans, --resume completes
// it, and both a resumed run and a merge of shards equal one uninterrupted run (but timings).
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "core/check.h"
#include "eval/dataset.h"
#include "eval/evaluate.h"
#include "eval/report.h"
#include "eval/results_log.h"
#include "io/scan_io.h"
#include "test_scenes.h"

extern char** environ;

namespace ironkit::eval {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) out.push_back(line);
  return out;
}

TEST(Shards, ParseAndRange) {
  EXPECT_EQ(ParseShard("3/8").index, 3);
  EXPECT_EQ(ParseShard("3/8").count, 8);
  EXPECT_EQ(ParseShard("3/8").FileStem(), "shard-03-of-08");
  for (const char* bad : {"0/4", "5/4", "1/0", "a/4", "1/4x", "14", "-1/4", "1/1e3"})
    EXPECT_THROW(ParseShard(bad), Error) << bad;
}

TEST(Shards, EveryNameInOneShardAndTheShardsBalanced) {
  const int n = 8, names = 4000;
  std::vector<int> per(n + 1, 0);
  for (int i = 0; i < names; ++i) {
    const std::string name = "scan_" + std::to_string(i);
    const int s = ShardOf(name, n);
    ASSERT_GE(s, 1);
    ASSERT_LE(s, n);
    EXPECT_EQ(s, ShardOf(name, n));  // a function of the name only
    ++per[s];
  }
  for (int s = 1; s <= n; ++s) {
    EXPECT_GT(per[s], 0.85 * names / n) << s;
    EXPECT_LT(per[s], 1.15 * names / n) << s;
  }
  EXPECT_EQ(ShardOf("anything", 1), 1);
}

ScanEval SampleScan() {
  ScanEval s;
  s.entry.name = "x01";
  s.entry.path = "/data/x01.ply";
  s.status = "ok";
  s.message = "a \"quoted\"\nmessage";
  s.points = 12345;
  s.garment_points = 2345;
  s.labelled_points = 345;
  s.label_source = "property:label";
  s.segmentation_jsi = 0.1 + 0.2;  // not exact in binary: must round-trip bit for bit
  s.evaluated = true;
  s.figures = {"/out/figures/x01_wild_labels.png"};
  DescriptorEval d;
  d.status = "ok";
  d.scores.detected = 10;
  d.scores.labelled = 20;
  d.scores.intersection = 7;
  d.scores.union_size = 23;
  d.scores.jsi = 7.0 / 23.0;
  d.scores.precision = 0.7;
  d.scores.recall = std::nullopt;
  d.scores.f1 = 1.0 / 3.0;
  d.wrinkleness = 1e-300;
  d.descriptor_time_s = 0.123456789012345;
  d.thresholds = {0.35, 0.95};
  d.garment_points = 2345;
  d.sweep_reproduces_run = false;
  s.descriptors["wild"] = d;
  DescriptorEval e;
  e.status = "labels_unreadable";
  s.descriptors["rsd"] = e;
  return s;
}

TEST(ResultsLog, ScanRecordsRoundTripExactly) {
  const ScanEval s = SampleScan();
  const json line = json::parse(ScanEvalToJson(s, "/out").dump());
  EXPECT_EQ(line["figures"][0], "figures/x01_wild_labels.png");  // relative to the output folder
  const ScanEval back = ScanEvalFromJson(line, s.entry, "/out");
  DatasetEval a, b;
  a.descriptors = b.descriptors = {"wild", "rsd"};
  a.scans = {s};
  b.scans = {back};
  a.summary = Summarize(a.scans, a.descriptors);
  b.summary = Summarize(b.scans, b.descriptors);
  ReportInputs in;
  EXPECT_EQ(ResultsJson(a, in).dump(), ResultsJson(b, in).dump());
  EXPECT_EQ(ResultsCsv(a), ResultsCsv(b));
  EXPECT_EQ(*back.segmentation_jsi, 0.1 + 0.2);
  EXPECT_EQ(back.descriptors.at("wild").wrinkleness, 1e-300);
  EXPECT_FALSE(back.descriptors.at("wild").scores.recall.has_value());
  EXPECT_FALSE(back.descriptors.at("wild").sweep_reproduces_run);
  EXPECT_EQ(back.figures[0], "/out/figures/x01_wild_labels.png");
  json broken = line;
  broken["descriptors"]["wild"].erase("scores");
  EXPECT_THROW(ScanEvalFromJson(broken, s.entry, "/out"), Error);
}

// The keys every results log header must carry (ReadResultsLog refuses a header without them).
json MinimalHeader(int n) {
  return {{"kind", "header"}, {"n", n}, {"fingerprint", json::object()}, {"dataset_path", "d"}, {"descriptors", json::array()}};
}

TEST(ResultsLog, CutLastLineDroppedAndResumeAppendsAfterTheLastGoodLine) {
  const fs::path dir = fs::temp_directory_path() / ("ironkit_log_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "results.jsonl").string();
  {
    ResultsLogWriter w(path, MinimalHeader(1), std::nullopt);
    w.Append(ScanEvalToJson(SampleScan(), "/out"));
  }
  std::ofstream(path, std::ios::app) << "{\"kind\":\"scan\",\"scan\":\"x0";  // killed mid-write
  ResultsLog log = ReadResultsLog(path);
  ASSERT_EQ(log.scans.size(), 1u);
  EXPECT_TRUE(log.scans.count("x01"));
  EXPECT_FALSE(log.complete);
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find("line 3"), std::string::npos) << log.warnings[0];
  {
    ResultsLogWriter w(path, MinimalHeader(2), log.good_bytes);
    w.Append({{"kind", "done"}});
  }
  log = ReadResultsLog(path);
  EXPECT_TRUE(log.warnings.empty());
  EXPECT_EQ(log.headers.size(), 2u);
  EXPECT_EQ(log.header()["n"], 2);
  EXPECT_TRUE(log.complete);
  EXPECT_EQ(Lines(ReadText(path)).size(), 4u);
  // Garbage in the middle is an error naming the file and the line; no header is an error.
  std::ofstream(path) << "{\"kind\":\"header\"}\nnot json\n{\"kind\":\"done\"}\n";
  try {
    ReadResultsLog(path);
    ADD_FAILURE() << "no throw";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::ofstream(path) << "{\"kind\":\"scan\",\"scan\":\"a\"}\n";
  EXPECT_THROW(ReadResultsLog(path), FileError);
  fs::remove_all(dir);
}

TEST(ResultsLog, FingerprintDifferencesNameThePath) {
  const json a = {{"options", {{"wild", {{"normals", {{"radius", 0.03}}}}}}}, {"build", "x"}};
  json b = a;
  b["options"]["wild"]["normals"]["radius"] = 0.02;
  const std::vector<std::string> d = JsonDifferences(a, b);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], "options.wild.normals.radius: 0.03 vs 0.02");
  EXPECT_TRUE(JsonDifferences(a, a).empty());
}

// --- end to end through the CLI ---

class EvalResumeCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("ironkit_resume_" + std::to_string(::getpid())));
    fs::create_directories(Data());
    for (int i = 0; i < 8; ++i) WriteScene(Data(), "s", i, -0.08 + 0.02 * i, 0.008 + 0.001 * i, {200, 30, 30}, 1 + i);
    // A tuning split of 5 other scenes (for the sharded tuning sweep).
    fs::create_directories(Tune());
    for (int i = 0; i < 5; ++i) WriteScene(Tune(), "t", i, -0.06 + 0.03 * i, 0.007 + 0.0015 * i, {30, 30, 200}, 40 + i);
    // One scan whose sidecar labels are binary garbage: that scan's status, the rest carry on.
    std::ofstream garbage(Data() / "s03.labels.txt", std::ios::binary);
    for (int i = 0; i < 4096; ++i) garbage.put(static_cast<char>((i * 131 + 7) % 256));
  }
  // DIR/<prefix>NN.ply: a board scene with one labelled ridge.
  static void WriteScene(const fs::path& dir, const std::string& prefix, int i, double y, double height,
                         const std::array<std::uint8_t, 3>& color, int seed) {
    testing::RidgeSpec ridge;
    ridge.y = y;
    ridge.height = height;
    const Scan scene = testing::MakeBoardScene({ridge}, 0.005, 0.0005, color, seed);
    PlyMesh mesh;
    mesh.points = scene.points;
    mesh.colors = scene.colors;
    mesh.properties.push_back({"label", PlyProperty::Type::kUChar, *scene.property("label")});
    char name[32];
    std::snprintf(name, sizeof(name), "%s%02d.ply", prefix.c_str(), i);
    WritePly((dir / name).string(), mesh);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path Data() { return *dir_ / "data"; }
  static fs::path Tune() { return *dir_ / "tune"; }
  // --allow-missing: s03's labels are garbage on purpose (its status; the rest carry on), and
  // an evaluation with a scan not scored fails without it (issue 23 item 3).
  static std::string Common() {
    return Data().string() + " --descriptors wild,height --no-tune --no-figures -j 1 --allow-missing";
  }

  // Runs `ironkit eval ARGS`; stderr to *err; exit code.
  static int Run(const std::string& args, std::string* err) {
    const fs::path err_file = *dir_ / "stderr.txt";
    const int rc = std::system((std::string(IRONKIT_BINARY) + " eval " + args + " 2>" + err_file.string() + " >/dev/null").c_str());
    *err = ReadText(err_file);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }

  // results.json without what may differ between equal runs: timings, machine, command, notes.
  static json Stable(const fs::path& results_json) {
    json j = json::parse(ReadText(results_json));
    for (const char* k : {"machine", "command", "notes"}) j.erase(k);
    for (json& s : j["scans"])
      for (auto& [d, e] : s["descriptors"].items()) {
        (void)d;
        e.erase("descriptor_time_s");
        e.erase("total_time_s");
      }
    for (auto& [d, s] : j["summary"].items()) {
      (void)d;
      s.erase("mean_descriptor_time_s");
      s.erase("mean_total_time_s");
    }
    return j;
  }
  static std::string StableCsv(const fs::path& csv) {
    // Every column but the timings (found by name in the header).
    std::string out;
    std::vector<bool> keep;
    for (const std::string& line : Lines(ReadText(csv))) {
      std::vector<std::string> cells;
      std::stringstream ss(line);
      std::string c;
      while (std::getline(ss, c, ',')) cells.push_back(c);
      if (keep.empty())
        for (const std::string& name : cells) keep.push_back(name != "descriptor_time_s" && name != "total_time_s");
      cells.resize(keep.size());
      for (std::size_t i = 0; i < cells.size(); ++i)
        if (keep[i]) out += cells[i] + ",";
      out += "\n";
    }
    return out;
  }
  // One uninterrupted run, shared by the tests.
  static fs::path Whole() {
    const fs::path whole = *dir_ / "whole";
    if (!fs::exists(whole / "results.json")) {
      std::string err;
      EXPECT_EQ(Run(Common() + " -o " + whole.string(), &err), 0) << err;
    }
    return whole;
  }
  static int ScanLines(const fs::path& log) {
    int n = 0;
    for (const std::string& l : Lines(ReadText(log))) n += l.find("\"kind\":\"scan\"") != std::string::npos;
    return n;
  }
  static fs::path* dir_;
};
fs::path* EvalResumeCli::dir_ = nullptr;

TEST_F(EvalResumeCli, InterruptedRunKeepsFinishedScansAndResumeEqualsAnUninterruptedRun) {
  std::string err;
  const fs::path whole = Whole();
  const json expected = Stable(whole / "results.json");
  ASSERT_EQ(expected["scans"].size(), 8u);
  EXPECT_EQ(expected["scans"][3]["status"], "labels_unreadable");  // the garbage sidecar
  for (int i = 0; i < 8; ++i)  // the others carry on: read, labelled and scored
    if (i != 3) {
      EXPECT_TRUE(expected["scans"][i]["labelled_points"].is_number()) << i;
    }
  EXPECT_EQ(ScanLines(whole / "results.jsonl"), 8);

  // Interrupt a run with SIGINT once its log holds a finished scan.
  const fs::path cut = *dir_ / "cut";
  std::vector<std::string> args{IRONKIT_BINARY, "eval", Data().string(), "--descriptors", "wild,height",
                                "--no-tune", "--no-figures", "-j", "1", "-q", "-o", cut.string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    std::error_code ec;
    if (fs::exists(cut / "results.jsonl", ec) && ScanLines(cut / "results.jsonl") >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 130) << "the run ended before the signal or did not stop cleanly";
  const int kept = ScanLines(cut / "results.jsonl");
  EXPECT_GE(kept, 2);
  EXPECT_LT(kept, 8);
  // The report of what finished was written, and says so.
  const json partial = json::parse(ReadText(cut / "results.json"));
  EXPECT_EQ(static_cast<int>(partial["scans"].size()), kept);
  ASSERT_FALSE(partial["notes"].empty());
  EXPECT_NE(partial["notes"][0].get<std::string>().find("Interrupted"), std::string::npos);

  // --resume with other options is refused with the difference named.
  EXPECT_EQ(Run(Common() + " -o " + cut.string() + " --resume --set normals.radius=0.03", &err), 2);
  EXPECT_NE(err.find("normals.radius"), std::string::npos) << err;
  {  // its first line is `ironkit eval: FILE: problem` (issue 27), the differences follow
    const std::string refusal = "ironkit eval: " + (cut / "results.jsonl").string() + ": ";
    const std::size_t at = err.find(refusal);
    ASSERT_NE(at, std::string::npos) << err;
    const std::string line = err.substr(at, err.find('\n', at) - at);
    EXPECT_NE(line.find("written with other options"), std::string::npos) << line;
    EXPECT_NE(line.find("without --resume"), std::string::npos) << line;
  }
  EXPECT_EQ(ScanLines(cut / "results.jsonl"), kept);

  // --resume completes it without redoing the finished scans; the result equals the whole run.
  ASSERT_EQ(Run(Common() + " -o " + cut.string() + " --resume", &err), 0) << err;
  EXPECT_EQ(ScanLines(cut / "results.jsonl"), 8);  // each scan once
  std::set<std::string> names;
  for (const std::string& l : Lines(ReadText(cut / "results.jsonl")))
    if (l.find("\"kind\":\"scan\"") != std::string::npos) names.insert(json::parse(l)["scan"].get<std::string>());
  EXPECT_EQ(names.size(), 8u);
  EXPECT_EQ(Stable(cut / "results.json"), expected);
  EXPECT_EQ(StableCsv(cut / "results.csv"), StableCsv(whole / "results.csv"));
}

TEST_F(EvalResumeCli, MergedShardsEqualOneProcessAndTheMergeChecksItsShards) {
  std::string err;
  const fs::path whole = Whole();
  const fs::path sharded = *dir_ / "sharded";
  ASSERT_EQ(Run(Common() + " -o " + sharded.string() + " --tune-only", &err), 0) << err;
  const std::string thresholds = " --thresholds " + (sharded / "thresholds.json").string();
  ASSERT_EQ(Run(Common() + " -o " + sharded.string() + thresholds + " --shard 1/3", &err), 0) << err;
  ASSERT_EQ(Run(Common() + " -o " + sharded.string() + thresholds + " --shard 3/3", &err), 0) << err;
  EXPECT_FALSE(fs::exists(sharded / "results.json"));  // shards write no report
  // A missing shard is named.
  EXPECT_EQ(Run("--merge " + sharded.string(), &err), 1);
  EXPECT_NE(err.find("shard 2/3 is missing"), std::string::npos) << err;
  ASSERT_EQ(Run(Common() + " -o " + sharded.string() + thresholds + " --shard 2/3", &err), 0) << err;
  ASSERT_EQ(Run("--merge " + sharded.string() + " --allow-missing", &err), 0) << err;
  EXPECT_EQ(Stable(sharded / "results.json"), Stable(whole / "results.json"));
  EXPECT_EQ(StableCsv(sharded / "results.csv"), StableCsv(whole / "results.csv"));
  for (const char* f : {"report.md", "report.html"}) EXPECT_TRUE(fs::exists(sharded / f)) << f;
  // Every scan in exactly one shard log.
  int lines = 0;
  for (int i = 1; i <= 3; ++i) lines += ScanLines(sharded / "shards" / ShardSpec{i, 3}.FileStem().append(".jsonl"));
  EXPECT_EQ(lines, 8);

  // A shard run with other options is named by the merge.
  ASSERT_EQ(Run(Common() + " -o " + sharded.string() + thresholds + " --shard 2/3 --set normals.radius=0.03", &err), 2)
      << "the thresholds file must refuse other options";
  EXPECT_NE(err.find("normals.radius"), std::string::npos) << err;
  fs::copy_file(sharded / "shards" / "shard-02-of-03.jsonl", *dir_ / "shard2.bak");
  ASSERT_EQ(Run(Data().string() + " --descriptors wild,height --no-tune --no-figures -j 1 --label-field label -o " +
                    sharded.string() + " --shard 2/3",
                &err),
            0)
      << err;
  EXPECT_EQ(Run("--merge " + sharded.string(), &err), 1);
  EXPECT_NE(err.find("shard-02-of-03.jsonl: different options"), std::string::npos) << err;
  // An incomplete shard (no "done" line) is named too.
  std::string text = ReadText(*dir_ / "shard2.bak");
  const std::size_t done = text.rfind("\"kind\":\"done\"");
  ASSERT_NE(done, std::string::npos);
  text = text.substr(0, text.rfind('\n', done) + 1);
  std::ofstream(sharded / "shards" / "shard-02-of-03.jsonl", std::ios::binary) << text;
  EXPECT_EQ(Run("--merge " + sharded.string(), &err), 1);
  EXPECT_NE(err.find("shard-02-of-03.jsonl: incomplete"), std::string::npos) << err;
}

// The tuning sweep as shards: each shard's tuning scans (with their sweeps) in its log, the
// tune merge chooses exactly the thresholds of one --tune-only process.
TEST_F(EvalResumeCli, ShardedTuningThenTuneMergeEqualsOneProcessTuning) {
  std::string err;
  const std::string common = Data().string() + " --tune " + Tune().string() +
                             " --descriptors wild,rsd,height --no-figures -j 1 --tune-only";
  const fs::path one = *dir_ / "tune_one", sharded = *dir_ / "tune_sharded";
  ASSERT_EQ(Run(common + " -o " + one.string(), &err), 0) << err;
  ASSERT_EQ(Run(common + " -o " + sharded.string() + " --shard 1/3", &err), 0) << err;
  ASSERT_EQ(Run(common + " -o " + sharded.string() + " --shard 3/3", &err), 0) << err;
  EXPECT_FALSE(fs::exists(sharded / "thresholds.json"));  // a tuning shard chooses nothing
  // A missing tuning shard is named, with its file.
  EXPECT_EQ(Run("--tune-merge " + sharded.string(), &err), 1);
  EXPECT_NE(err.find("shard 2/3 is missing (shard-02-of-03.jsonl)"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(sharded / "thresholds.json"));
  ASSERT_EQ(Run(common + " -o " + sharded.string() + " --shard 2/3", &err), 0) << err;
  // Every tuning scan in exactly one tuning shard log, with its sweep.
  int lines = 0;
  for (int i = 1; i <= 3; ++i) {
    const fs::path log = sharded / kTuneShardsFolder / ShardSpec{i, 3}.FileStem().append(".jsonl");
    lines += ScanLines(log);
    for (const std::string& l : Lines(ReadText(log))) {
      if (l.find("\"kind\":\"scan\"") != std::string::npos) {
        EXPECT_EQ(json::parse(l)["descriptors"]["rsd"]["sweep"].size(), 210u);
      }
    }
  }
  EXPECT_EQ(lines, 5);
  ASSERT_EQ(Run("--tune-merge " + sharded.string(), &err), 0) << err;

  json a = json::parse(ReadText(one / "thresholds.json"));
  json b = json::parse(ReadText(sharded / "thresholds.json"));
  EXPECT_NE(b["command"].get<std::string>().find("--tune-merge"), std::string::npos);
  for (const char* k : {"command", "machine", "created_utc"}) a.erase(k), b.erase(k);  // provenance
  EXPECT_EQ(a, b);
  // rsd was really tuned (a band away from its registered one), wild keeps the paper's.
  EXPECT_EQ(a["thresholds"]["rsd"]["source"].get<std::string>().rfind("tuned on", 0), 0u) << a.dump();
  EXPECT_EQ(a["thresholds"]["wild"]["lower"], 0.4);
  EXPECT_EQ(a["tuning_scans"], 5);
  EXPECT_EQ(ReadText(sharded / "threshold_sweep.csv"), ReadText(one / "threshold_sweep.csv"));

  // A tuning shard with other options is named by the merge.
  ASSERT_EQ(Run(common + " -o " + sharded.string() + " --shard 2/3 --set normals.radius=0.03", &err), 0) << err;
  EXPECT_EQ(Run("--tune-merge " + sharded.string(), &err), 1);
  EXPECT_NE(err.find("shard-02-of-03.jsonl: different options"), std::string::npos) << err;
  // Without a tuning split there is nothing to shard.
  EXPECT_EQ(Run(Common() + " --tune-only -o " + sharded.string() + " --shard 1/3", &err), 2);
  EXPECT_NE(err.find("needs a tuning split"), std::string::npos) << err;
}

}  // namespace
}  // namespace ironkit::eval
