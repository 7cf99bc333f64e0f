// ironkit eval: detectors on labelled datasets -> results.json/csv, report.md/html, gates.
#include <CLI/CLI.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <ctime>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/perceive_output.h"
#include "cli/scan_input.h"
#include "core/check.h"
#include "core/log.h"
#include "core/threads.h"
#include "eval/dataset.h"
#include "eval/evaluate.h"
#include "eval/floors.h"
#include "eval/gates.h"
#include "eval/policy.h"
#include "eval/report.h"
#include "eval/results_log.h"
#include "eval/sweep.h"
#include "cli/eval_slurm.h"
#include "perception/detectors.h"
#include "perception/options_json.h"
#include "perception/presets.h"
#ifdef IRONKIT_HAVE_RENDER
#include "render/figures.h"
#endif

namespace ironkit::cli {
namespace {
namespace fs = std::filesystem;

// The PCL way is timed on the first scan only by default (issue 25): on paper10 it cost 95 s of
// the main command's 153 s when timed on all 10 scans, and its speed ratio is per scan (each
// side on the same garment and the same PCL normals). `--pcl-way-scans all` times every scan.
const char* const kDefaultPclWayScans = "1";
using eval::ThresholdPair;

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// "[#####.....] 5/10 name"
std::string Bar(std::size_t done, std::size_t total) {
  const int width = 20;
  const int filled = total ? static_cast<int>(width * done / total) : width;
  return "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] " +
         std::to_string(done) + "/" + std::to_string(total);
}

std::string Pct(const std::optional<double>& v) {
  char buf[32];
  if (!v) return "n/a";
  std::snprintf(buf, sizeof(buf), "%.2f %%", 100.0 * *v);
  return buf;
}

// --- stopping on SIGINT / SIGTERM: no new scan starts, the scans in flight finish, the
// report is written for what finished; a second signal abandons the scans in flight at once
// (the log already holds every finished scan).
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void OnStopSignal(int sig) {
  if (g_stop_signal) _exit(128 + sig);
  g_stop_signal = sig;
  static const char kMsg[] =
      "\nironkit eval: stopping after the scans in flight (signal again to abandon them)\n";
  const ssize_t ignored = write(STDERR_FILENO, kMsg, sizeof(kMsg) - 1);
  (void)ignored;
}

class StopSignals {
 public:
  StopSignals() {
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  static bool Stopped() { return g_stop_signal != 0; }
  static int ExitCode() { return 128 + g_stop_signal; }
  static std::string Name() { return g_stop_signal == SIGTERM ? "SIGTERM" : "SIGINT"; }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

std::string UtcNow() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

nlohmann::json OptionsJsonWithoutThreads(const PerceptionOptions& p) {
  nlohmann::json j = ToJson(p);
  j.erase("threads");  // results do not depend on the thread count
  return j;
}

nlohmann::json ChoicesJson(const std::map<std::string, eval::ThresholdChoice>& choices) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [d, c] : choices)
    j[d] = {{"lower", c.thresholds.lower}, {"upper", c.thresholds.upper}, {"source", c.source}};
  return j;
}

std::map<std::string, eval::ThresholdChoice> ChoicesFromJson(const nlohmann::json& j) {
  std::map<std::string, eval::ThresholdChoice> out;
  for (auto it = j.begin(); it != j.end(); ++it)
    out[it.key()] = {{it.value().at("lower").get<double>(), it.value().at("upper").get<double>()},
                     it.value().at("source").get<std::string>()};
  return out;
}

nlohmann::json MachineJson(const eval::MachineInfo& m) {
  return {{"cpu", m.cpu_model}, {"cores", m.cores}, {"os", m.os}};
}

// What the thresholds depend on: a thresholds file is only used by runs with the same.
nlohmann::json TuningFingerprint(const eval::EvalOptions& options, const std::string& tune,
                                 double sweep_step, const nlohmann::json& build) {
  nlohmann::json base = nlohmann::json::object();
  for (const auto& [d, p] : options.perception_for) base[d] = OptionsJsonWithoutThreads(p);
  return {{"build", build},
          {"descriptors", options.descriptors},
          {"options", base},
          {"label_field", options.labels.field},
          {"use_dataset_up", options.use_dataset_up},
          {"use_dataset_label_field", options.use_dataset_label_field},
          {"tuning_split", tune.empty() ? "" : fs::absolute(tune).lexically_normal().string()},
          {"sweep_step", tune.empty() ? 0.0 : sweep_step}};
}

struct Thresholds {
  std::map<std::string, eval::ThresholdChoice> choices;
  std::string tuning_split;
  int tuning_scans = 0;
  std::string sweep_csv;  // file name beside the thresholds file, "" when none
};

nlohmann::json ThresholdsFileJson(const Thresholds& t, const nlohmann::json& fingerprint,
                                  const std::string& command) {
  return {{"kind", "ironkit_thresholds"},
          {"format", 1},
          {"fingerprint", fingerprint},
          {"thresholds", ChoicesJson(t.choices)},
          {"tuning_split", t.tuning_split},
          {"tuning_scans", t.tuning_scans},
          {"sweep_csv", t.sweep_csv},
          {"command", command},
          {"machine", MachineJson(eval::DetectMachine())},
          {"created_utc", UtcNow()}};
}

// @throws FileError.
nlohmann::json ReadJsonFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw FileError(path, "is a directory, not a JSON file");
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) throw FileError(path, "not a JSON object");
  return j;
}

// @throws FileError when it is not a thresholds file.
Thresholds ReadThresholdsFile(const std::string& path, nlohmann::json* fingerprint) {
  const nlohmann::json j = ReadJsonFile(path);
  if (j.value("kind", "") != "ironkit_thresholds")
    throw FileError(path, "not an ironkit thresholds file (write one with `ironkit eval --tune-only`)");
  Thresholds t;
  try {
    t.choices = ChoicesFromJson(j.at("thresholds"));
    t.tuning_split = j.at("tuning_split").get<std::string>();
    t.tuning_scans = j.at("tuning_scans").get<int>();
    t.sweep_csv = j.at("sweep_csv").get<std::string>();
    *fingerprint = j.at("fingerprint");
  } catch (const nlohmann::json::exception& e) {
    throw FileError(path, std::string("bad thresholds file: ") + e.what());
  }
  for (const auto& [name, choice] : t.choices)  // the file's own error, before EvalOptions sees it
    if (!(std::isfinite(choice.thresholds.lower) && std::isfinite(choice.thresholds.upper) &&
          choice.thresholds.lower < choice.thresholds.upper))
      throw FileError(path, "thresholds of " + name + ": need finite lower < upper, got lower " +
                                std::to_string(choice.thresholds.lower) + ", upper " + std::to_string(choice.thresholds.upper));
  return t;
}

std::string DiffLines(const std::vector<std::string>& diff) {
  std::string s;
  for (const std::string& d : diff) s += "\n  " + d;
  return s;
}

// The thresholds chosen from the tuning scans' sweeps, exactly as the one-process tuning
// does (scans in tuning-split order, each with its sweep over `grid`): the best mean JSI per
// tuned descriptor. th holds the registered choices; tune is the split as given (it names the
// source). Writes OUTDIR/threshold_sweep.csv.
void ChooseFromSweeps(const std::vector<eval::ScanEval>& scans, const std::vector<std::string>& descriptors,
                      const std::vector<ThresholdPair>& grid, const std::string& tune, const std::string& outdir,
                      Thresholds* th) {
  std::map<std::string, std::vector<eval::SweepRow>> rows;
  std::map<std::string, std::vector<std::vector<eval::Scores>>> per_scan;
  std::vector<std::string> names;
  std::set<std::string> not_a_band;
  for (const eval::ScanEval& s : scans) {
    if (!s.evaluated) continue;
    names.push_back(s.entry.name);
    for (const std::string& d : descriptors) {
      per_scan[d].push_back(s.descriptors.at(d).sweep);
      if (!s.descriptors.at(d).sweep_reproduces_run) not_a_band.insert(d);
    }
  }
  th->tuning_scans = static_cast<int>(names.size());
  for (const std::string& d : descriptors) {
    if (not_a_band.count(d)) {
      // Its own region stage ignores the band (e.g. absolute heights): nothing to tune.
      per_scan.erase(d);
      th->choices[d].source += " (own region stage, not a band on its image: not tuned)";
      log::Info("tuning: " + d + " has its own region stage; it keeps its registered thresholds");
      continue;
    }
    rows[d] = eval::AggregateSweep(grid, per_scan[d]);
    const std::optional<eval::SweepRow> best = eval::BestThresholds(rows[d]);
    if (eval::KeepsPaperThresholds(d)) continue;  // the method under test: the paper's
    if (!best) {
      log::Warning("tuning: no scored scan for " + d + "; it keeps its registered thresholds");
      continue;
    }
    char source[256];
    std::snprintf(source, sizeof(source), "tuned on %s (%d scans; best mean JSI there %.4f)", tune.c_str(),
                  th->tuning_scans, *best->mean_jsi);
    th->choices[d] = {best->thresholds, source};
  }
  th->sweep_csv = "threshold_sweep.csv";
  eval::WriteTextFile((fs::path(outdir) / th->sweep_csv).string(), eval::SweepCsv(grid, rows, names, per_scan));
}

void WriteThresholdsFile(const std::string& path, const Thresholds& th, const nlohmann::json& fingerprint,
                         const std::string& command, bool quiet) {
  eval::WriteTextFile(path, ThresholdsFileJson(th, fingerprint, command)
                                .dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  if (quiet) return;
  std::printf("thresholds -> %s\n", path.c_str());
  for (const auto& [d, c] : th.choices)
    std::printf("  %-18s %.2f .. %.2f  (%s)\n", d.c_str(), c.thresholds.lower, c.thresholds.upper, c.source.c_str());
}

// The scans of a shard's (or a whole run's) results log that --resume keeps. Returns false
// (after a message) when the log was written with another fingerprint or shard.
struct LogStart {
  std::map<std::string, eval::ScanEval> finished;
  std::optional<std::size_t> keep_bytes;  // none: the log is started afresh
};
bool ResumeLog(const std::string& log_path, const nlohmann::json& fingerprint, const eval::ShardSpec& shard,
               const std::vector<eval::DatasetScan>& mine, const std::string& out, bool resume, LogStart* start) {
  std::error_code ec;
  if (!resume) return true;
  if (!fs::exists(log_path, ec)) {
    log::Info("--resume: no results log " + log_path + " yet; starting from the first scan");
    return true;
  }
  const eval::ResultsLog previous = eval::ReadResultsLog(log_path);
  for (const std::string& w : previous.warnings) log::Warning(w);
  const nlohmann::json& h = previous.header();
  std::vector<std::string> diff = eval::JsonDifferences(h.value("fingerprint", nlohmann::json()), fingerprint);
  if (h.value("shard", nlohmann::json()) != nlohmann::json{{"index", shard.index}, {"count", shard.count}})
    diff.insert(diff.begin(), "shard: " + h.value("shard", nlohmann::json()).dump() + " vs " + shard.Label());
  if (!diff.empty()) {
    // One line saying what is wrong (issue 27: `ironkit eval: FILE: problem`), the differences below it.
    std::fprintf(stderr,
                 "ironkit eval: %s: --resume refused: the log was written with other options, build or "
                 "thresholds (%zu difference%s, log vs this run, below); resume with the same command, or run "
                 "without --resume (or with another -o) to start over%s\n",
                 log_path.c_str(), diff.size(), diff.size() == 1 ? "" : "s", DiffLines(diff).c_str());
    return false;
  }
  for (const eval::DatasetScan& e : mine) {
    auto it = previous.scans.find(e.name);
    if (it != previous.scans.end()) start->finished.emplace(e.name, eval::ScanEvalFromLog(previous, e, out));
  }
  start->keep_bytes = previous.good_bytes;
  log::Info("--resume: " + std::to_string(start->finished.size()) + " of " + std::to_string(mine.size()) +
            " scans already in " + log_path);
  return true;
}

// A tuning record whose sweep has not one score per threshold pair of the grid.
struct SweepMismatch : Error {
  using Error::Error;
};

// The body of --tune-merge once the shards are merged. @throws json::exception (a header
// without its keys), SweepMismatch naming the shard log.
int TuneMergeThresholds(const eval::MergedRun& merged, const std::string& outdir, bool quiet) {
  nlohmann::json fingerprint = merged.header.at("fingerprint");
  Thresholds th;
  th.choices = ChoicesFromJson(fingerprint.at("registered"));
  const std::string tune = merged.header.at("tuning_split_arg").get<std::string>();
  th.tuning_split = tune;
  eval::SweepOptions sweep;
  sweep.step = fingerprint.at("sweep_step").get<double>();
  fingerprint.erase("registered");  // what remains is a one-process run's fingerprint
  fingerprint.erase("tuning_manifest");
  const std::vector<eval::ThresholdPair> grid = eval::SweepGrid(sweep);
  const int count = merged.header.at("shard").at("count").get<int>();
  for (const eval::ScanEval& scan : merged.eval.scans)
    for (const auto& [name, d] : scan.descriptors)
      if (scan.evaluated && d.sweep_reproduces_run && d.sweep.size() != grid.size())
        throw SweepMismatch((fs::path(outdir) / eval::kTuneShardsFolder /
                             (eval::ShardSpec{eval::ShardOf(scan.entry.name, count), count}.FileStem() + ".jsonl"))
                                .string() +
                            ": the record of scan '" + scan.entry.name + "' has " + std::to_string(d.sweep.size()) +
                            " " + name + " sweep scores for " + std::to_string(grid.size()) + " threshold pairs");
  ChooseFromSweeps(merged.eval.scans, merged.eval.descriptors, grid, tune, outdir, &th);
  WriteThresholdsFile((fs::path(outdir) / "thresholds.json").string(), th, fingerprint,
                      "ironkit eval --tune-merge " + outdir + " (" + std::to_string(merged.shard_files.size()) +
                          " tuning shards; shard 1: " + merged.header.at("command").get<std::string>() + ")",
                      quiet);
  return 0;
}

// `ironkit eval --tune-merge OUT`: the thresholds of the tuning shards' logs (OUT/tune-shards),
// chosen as one `--tune-only` process chooses them, to OUT/thresholds.json.
int RunTuneMerge(const std::string& outdir, bool quiet) {
  eval::MergedRun merged;
  try {
    merged = eval::MergeShardLogs(outdir, eval::kTuneShardsFolder);
  } catch (const Error& e) {
    std::fprintf(stderr, "ironkit eval --tune-merge: %s\n", e.what());
    return 1;
  }
  const std::string first_log = merged.shard_files.empty() ? outdir : merged.shard_files.front();
  try {
    return TuneMergeThresholds(merged, outdir, quiet);
  } catch (const nlohmann::json::exception& e) {  // a header made by something else
    std::fprintf(stderr, "ironkit eval --tune-merge: %s: not a tuning shard log's header: %s\n", first_log.c_str(), e.what());
  } catch (const SweepMismatch& e) {
    std::fprintf(stderr, "ironkit eval --tune-merge: %s\n", e.what());
  }
  return 1;
}

// Per-scan figure callback and the Table I charts (render module only).
struct Figures {
  std::vector<std::string> names;  // per-scan figure kinds
  bool charts = false;
};

#ifdef IRONKIT_HAVE_RENDER
std::vector<std::string> WriteCharts(const std::string& out, const eval::DatasetEval& result) {
  std::error_code ec;
  const std::string fig_dir = (fs::path(out) / "figures").string();
  fs::create_directories(fig_dir, ec);
  render::BarChart jsi{"Table I: JSI per experiment", "experiment", "JSI (%)", {}, {}};
  render::BarChart time{"Table I: descriptor time per experiment", "experiment", "detector time (s)", {}, {}};
  for (std::size_t i = 0; i < result.scans.size(); ++i) {
    jsi.categories.push_back("#" + std::to_string(i + 1));
    time.categories.push_back("#" + std::to_string(i + 1));
  }
  for (const std::string& d : result.descriptors) {
    render::BarSeries js{d, {}}, ts{d, {}};
    for (const eval::ScanEval& sc : result.scans) {
      const auto it = sc.descriptors.find(d);
      const bool has = it != sc.descriptors.end();
      js.values.push_back(has && it->second.scores.jsi ? 100.0 * *it->second.scores.jsi : 0.0);
      ts.values.push_back(has && it->second.descriptor_time_s ? *it->second.descriptor_time_s : 0.0);
    }
    jsi.series.push_back(js);
    time.series.push_back(ts);
  }
  try {
    render::FigureOptions fo;
    fo.width = 1000;
    fo.height = 500;
    const std::string jsi_png = (fs::path(fig_dir) / "table1_jsi.png").string();
    const std::string time_png = (fs::path(fig_dir) / "table1_time.png").string();
    render::WriteFigure(jsi_png, render::RenderBarChart(jsi, fo));
    render::WriteFigure(time_png, render::RenderBarChart(time, fo));
    return {jsi_png, time_png};
  } catch (const std::exception& e) {
    log::Warning(std::string("charts failed: ") + e.what());
  }
  return {};
}
#endif

// Charts, gates, the four report files and the summary lines. Returns false when a gate failed.
bool FinishReport(const std::string& out, const eval::DatasetEval& result, eval::ReportInputs& inputs,
                  const std::vector<eval::Gate>& gates,
                  const std::map<std::string, eval::DescriptorSummary>& reference_summary,
                  const std::string& gate_prefix, bool charts, bool quiet,
                  const std::optional<eval::Floors>& floors, bool* incomplete) {
  for (const eval::ScanEval& s : result.scans)
    if (!s.figures.empty()) inputs.figures.per_scan[s.entry.name] = s.figures;
#ifdef IRONKIT_HAVE_RENDER
  if (charts && !result.scans.empty()) inputs.figures.global = WriteCharts(out, result);
#else
  (void)charts;
#endif
  bool passed = true;
  // Complete or failed (issue 23 item 3): every scan not scored is named; with --allow-missing
  // the report is written with partial means and every gate fails.
  const std::vector<std::string> missing = eval::MissingScores(result);
  *incomplete = !missing.empty();
  for (const std::string& m : missing) std::fprintf(stderr, "ironkit eval: %s%s\n", gate_prefix.c_str(), m.c_str());
  if (result.interrupted) {
    if (!gates.empty()) inputs.gates.push_back("gates not evaluated: the run was interrupted");
  } else if (!missing.empty()) {
    for (const std::string& line : eval::PartialGateFailures(gates, floors.has_value(), missing.size())) {
      inputs.gates.push_back(gate_prefix + line);
      std::fprintf(stderr, "ironkit eval: %s%s\n", gate_prefix.c_str(), line.c_str());
      passed = false;
    }
  } else {
    for (const eval::Gate& g : gates) {
      const eval::GateOutcome o = eval::EvaluateGate(g, [&](const eval::GateMetric& m) {
        return eval::SummaryValue(m.reference ? reference_summary : result.summary, m.descriptor, m.field);
      });
      inputs.gates.push_back(gate_prefix + o.message);
      if (!o.passed) {
        passed = false;
        std::fprintf(stderr, "ironkit eval: %s%s\n", gate_prefix.c_str(), o.message.c_str());
      }
    }
    if (floors) {
      const eval::FloorOutcome o = eval::CheckFloors(result, *floors);
      for (const std::string& f : o.failures) {
        inputs.gates.push_back(gate_prefix + f);
        std::fprintf(stderr, "ironkit eval: %s%s\n", gate_prefix.c_str(), f.c_str());
      }
      inputs.gates.push_back(gate_prefix + o.message);
      if (!o.passed) {
        passed = false;
        std::fprintf(stderr, "ironkit eval: %s%s\n", gate_prefix.c_str(), o.message.c_str());
      }
    }
  }
  eval::WriteReport(out, result, inputs);
  if (!quiet) {
    std::printf("%s (role: %s): %zu scans -> %s%s\n", result.dataset.root.c_str(),
                eval::DatasetRoleLine(result.dataset).c_str(), result.scans.size(), out.c_str(),
                result.interrupted ? " (interrupted: report of the finished scans)" : "");
    for (const std::string& d : result.descriptors) {
      const eval::DescriptorSummary& s = result.summary.at(d);
      std::printf("  %-18s mean JSI %-9s (n=%d of %d%s)  F1 %s (n=%d)  precision %s (n=%d)  "
                  "recall %s (n=%d)  detector time %s s (n=%d)\n",
                  d.c_str(), Pct(s.mean_jsi).c_str(), s.scored_scans, s.expected_scans,
                  s.partial() ? ", PARTIAL" : "", Pct(s.mean_f1).c_str(),
                  s.f1_scans, Pct(s.mean_precision).c_str(), s.precision_scans, Pct(s.mean_recall).c_str(),
                  s.recall_scans,
                  s.mean_descriptor_time_s ? std::to_string(*s.mean_descriptor_time_s).c_str() : "n/a",
                  s.time_scans);
    }
    const eval::GarmentSummary g = eval::SummarizeGarment(result.scans);
    if (g.mean_iou) std::printf("  garment IoU        mean %s  (n=%d of %d)\n", Pct(g.mean_iou).c_str(), g.scans, g.evaluated);
    for (const eval::ScanEval& s : result.scans)
      if (s.status != "ok") std::printf("  %s: %s %s\n", s.entry.name.c_str(), s.status.c_str(), s.message.c_str());
    for (const std::string& g : inputs.gates) std::printf("  %s\n", g.c_str());
  }
  return passed;
}

// The "report" object of a results-log header: what a merge needs to write the same report.
nlohmann::json ReportInputsJson(const eval::ReportInputs& in, const std::vector<std::string>& gates,
                                const std::string& reference, const Figures& figures) {
  return {{"command", in.command_line},
          {"options", in.options},
          {"thresholds", ChoicesJson(in.thresholds)},
          {"tuning_split", in.tuning_split},
          {"tuning_scans", in.tuning_scans},
          {"sweep_csv", in.sweep_csv},
          {"jobs", in.jobs},
          {"threads_per_run", in.threads_per_run},
          {"gates", gates},
          {"reference", reference},
          {"charts", figures.charts}};
}

std::vector<eval::Gate> ParseGates(const std::vector<std::string>& gates) {
  std::vector<eval::Gate> parsed;
  for (const std::string& g : gates) parsed.push_back(eval::ParseGate(g));
  return parsed;
}

// `ironkit eval --merge OUT`: one report from the shards' logs.
int RunMerge(const std::string& outdir, std::vector<std::string> gates, std::string reference, bool quiet,
             const std::optional<eval::Floors>& floors, bool allow_missing) {
  std::vector<std::string> dirs;
  std::error_code ec;
  if (fs::is_directory(fs::path(outdir) / "shards", ec)) {
    dirs.push_back(outdir);
  } else if (fs::is_directory(outdir, ec)) {
    for (const auto& e : fs::directory_iterator(outdir, ec))
      if (fs::is_directory(e.path() / "shards", ec)) dirs.push_back(e.path().string());
    std::sort(dirs.begin(), dirs.end());
  }
  if (dirs.empty()) throw FileError(outdir, "no shards/ folder here or in its subfolders: nothing to merge");
  bool all_passed = true, any_incomplete = false;
  for (const std::string& dir : dirs) {
    eval::MergedRun merged;
    try {
      merged = eval::MergeShardLogs(dir);
    } catch (const Error& e) {
      std::fprintf(stderr, "ironkit eval --merge: %s\n", e.what());
      return 1;
    }
    const nlohmann::json& r = merged.header.at("report");
    eval::ReportInputs inputs;
    inputs.command_line = r.at("command").get<std::string>();
    inputs.options = r.at("options");
    inputs.thresholds = ChoicesFromJson(r.at("thresholds"));
    inputs.tuning_split = r.at("tuning_split").get<std::string>();
    inputs.tuning_scans = r.at("tuning_scans").get<int>();
    inputs.sweep_csv = r.at("sweep_csv").get<std::string>();
    inputs.jobs = r.at("jobs").get<int>();
    inputs.threads_per_run = r.at("threads_per_run").get<int>();
    inputs.machine = eval::DetectMachine();
    inputs.notes.push_back("Merged by `ironkit eval --merge " + outdir + "` from " +
                           std::to_string(merged.shard_files.size()) +
                           " shard logs (shards/*.jsonl); the command is shard 1's.");
    std::vector<std::string> run_gates = gates;
    std::string run_reference = reference;
    if (run_gates.empty()) {
      run_gates = r.at("gates").get<std::vector<std::string>>();
      if (run_reference.empty()) run_reference = r.at("reference").get<std::string>();
    }
    std::map<std::string, eval::DescriptorSummary> reference_summary;
    if (!run_reference.empty()) reference_summary = eval::ReadSummary(run_reference);
    std::vector<eval::Gate> parsed;
    try {
      parsed = ParseGates(run_gates);
    } catch (const Error& e) {
      std::fprintf(stderr, "ironkit eval --merge: %s\n", e.what());
      return 2;
    }
    const std::string prefix = dirs.size() > 1 ? merged.eval.dataset.name + ": " : "";
    bool incomplete = false;
    if (!FinishReport(dir, merged.eval, inputs, parsed, reference_summary, prefix,
                      r.at("charts").get<bool>(), quiet, floors, &incomplete))
      all_passed = false;
    any_incomplete |= incomplete;
  }
  if (any_incomplete && !allow_missing) return 1;
  return all_passed ? 0 : kExitGateFailed;
}

// The eval command line without the Slurm options (for the job scripts).
std::vector<std::string> ArgsWithoutSlurm(int argc, char** argv) {
  static const std::set<std::string> kFlags{"--slurm"};
  static const std::set<std::string> kWithValue{"--partition", "--array-size", "--sbatch-arg",
                                                "--max-resubmits", "--tune-array-size"};
  std::vector<std::string> out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const std::string key = a.substr(0, a.find('='));
    if (kFlags.count(a)) continue;
    if (kWithValue.count(key)) {
      if (a.find('=') == std::string::npos) ++i;  // its value is the next word
      continue;
    }
    out.push_back(a);
  }
  return out;
}

}  // namespace

int RunEval(int argc, char** argv) {
  CLI::App app{
      "Evaluate wrinkle detectors on labelled datasets (paper Table I: JSI against hand labels and\n"
      "descriptor time). A dataset is a folder of *.ply/*.pcd scans with per-vertex labels (see\n"
      "datasets/README.md). Writes OUTDIR/results.json, results.csv, report.md, report.html,\n"
      "results.jsonl (one line per finished scan, appended as each finishes: --resume continues\n"
      "from it), thresholds.json and, with a tuning split, threshold_sweep.csv. One tuning\n"
      "protocol: every run with a band (the baselines and wild_tuned) takes the best pair of the\n"
      "tuning split, never of the evaluated scans; wild and paper keep the paper's thresholds\n"
      "(" + eval::PaperBandText() + "). Complete or failed: a scan some detector could not score is named\n"
      "and the exit is 1 (with --allow-missing: partial means, every gate fails). SIGINT/SIGTERM: the scans in flight finish,\n"
      "the report of the finished scans is written, exit 128+signal (a second signal abandons\n"
      "the scans in flight). Shards: --tune-only once (or --tune-only --shard I/N per tuning\n"
      "shard, then --tune-merge OUT), then --shard I/N --thresholds FILE per shard (a scan's\n"
      "shard is a hash of its name), then --merge OUT; --slurm submits all that as Slurm jobs.\n"
      "Exit: 0 ok, 1 error or a scan not scored, 2 usage, 3 a --require gate failed, 130/143 stopped.",
      "ironkit eval"};
  std::vector<std::string> datasets, gates, settings, sbatch_args;
  std::string outdir, descriptors_arg = "wild,rsd", config, label_field = "label", tune, reference, floors_file,
                      up, figures_arg = "labels,wild2d", shard_arg, thresholds_file, merge_dir,
                      watch_dir, tune_merge_dir, pcl_way_scans_arg = kDefaultPclWayScans;
  bool no_tune = false, quiet = false, progress = false, no_figures = false, resume = false,
       tune_only = false, slurm = false, allow_missing = false;
  int jobs = 1, threads = 0;
  double sweep_step = 0.05;
  SlurmOptions slurm_options;
  DepthFrameOptions frame;
  app.add_option("DATASET", datasets, "dataset folders (or single scans)");
  AddFrameOptions(app, frame);
  app.add_option("-o,--output", outdir, "output folder (one subfolder per dataset when several)");
  app.add_option("--descriptors", descriptors_arg,
                 "comma-separated detectors, or 'all' (registered: " + Join(RegisteredDetectors()) +
                     "; 'paper' = WiLD with --preset paper, the paper's exact pipeline)")
      ->capture_default_str();
  app.add_option("--config", config, "perception options JSON (as `perceive --print-options`)");
  app.add_option("--set", settings, "override one option, e.g. --set normals.radius=0.03 (repeatable)");
  app.add_option("--up", up,
                 "scan-frame up axis, e.g. 0,-1,0, or auto (from each scan's largest plane); default: "
                 "dataset.json, else auto");
  app.add_option("--label-field", label_field, "vertex property holding the labels (any numeric type)")
      ->capture_default_str();
  app.add_option("--tune", tune,
                 "tuning split for the baselines' thresholds (default: a sibling folder 'tune' of "
                 "the first dataset, when it exists; refused, exit 2, when it is an evaluated dataset)");
  app.add_flag("--no-tune", no_tune, "no tuning split: baselines use their registered thresholds");
  app.add_option("--sweep-step", sweep_step, "threshold grid step of the tuning sweep")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 0.5));
  app.add_option("--require", gates,
                 "accuracy gate, e.g. wild.mean_jsi>=0.60, wild.mean_jsi>=1.25*rsd.mean_jsi, "
                 "wild.mean_jsi>=ref.wild.mean_jsi-0.02 (repeatable; exit 3 when one fails)");
  app.add_flag("--allow-missing", allow_missing,
               "finish when a scan is not scored by every detector: every mean is marked partial "
               "(n of N), no claim verdict, every --require gate and floor fails (without it: exit 1)");
  app.add_option("--reference", reference, "results.json whose summary the 'ref.' gate terms read");
  app.add_option("--floors", floors_file,
                 "committed absolute JSI floors per descriptor and per scan (e.g. "
                 "eval/floors/paper10.json); exit 3 when one is crossed or cannot be checked");
  app.add_option("-j,--jobs", jobs,
                 "scans evaluated in parallel (memory grows with it; default: 2, 1 with one thread: while "
                 "one scan's figures are drawn or its serial stages run, the other scan keeps the second "
                 "core busy)")
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "total worker threads (default: all cores), split among jobs")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--figures", figures_arg,
                 "per-scan figures to render when built with the render module (comma list, e.g. "
                 "labels,wild2d)")
      ->capture_default_str();
  app.add_flag("--no-figures", no_figures, "no figures");
  app.add_option("--pcl-way-scans", pcl_way_scans_arg,
                 "time the PCL way (PCL normals + PCL-way WiLD and PCL's RSD, for the speed claim) on the "
                 "first N scans of each dataset (its order), or 'all'; 0 = not at all. It costs 5-15 s "
                 "a paper10 scan, more than all the detectors' runs together")
      ->capture_default_str();
  app.add_flag("--resume", resume,
               "continue the run in OUTDIR: scans already in its results log are not redone (the "
               "options, build and thresholds must be the same; starts afresh when there is no log)");
  app.add_option("--shard", shard_arg,
                 "evaluate only shard I of N (I/N, e.g. 3/8): the scans whose name hashes to I; "
                 "writes OUTDIR/shards/shard-II-of-NN.jsonl and no report (see --merge)");
  app.add_flag("--tune-only", tune_only,
               "only choose the thresholds (tuning split, else the registered ones) and write "
               "OUTDIR/thresholds.json with their provenance, for --thresholds. With --shard I/N: "
               "only the tuning scans whose name hashes to I, each with its threshold sweep, to "
               "OUTDIR/tune-shards/shard-II-of-NN.jsonl (see --tune-merge)");
  app.add_option("--thresholds", thresholds_file,
                 "use the thresholds of this file (from --tune-only) instead of tuning");
  app.add_option("--tune-merge", tune_merge_dir,
                 "choose the thresholds from the tuning shards of this output folder (every tuning "
                 "scan once, same options and build) exactly as one --tune-only process does: "
                 "writes OUT/thresholds.json and OUT/threshold_sweep.csv");
  app.add_option("--merge", merge_dir,
                 "merge the shard logs of this output folder into one report (results.json, CSV, "
                 "Markdown, HTML); the shards' gates are used unless --require is given");
  app.add_flag("--slurm", slurm,
               "submit the evaluation as Slurm jobs (a tuning array of --tune-array-size shards and "
               "a tune-merge job, an array of --array-size shards, a merge and a watch job that "
               "resubmits failed shards) and exit; see OUTDIR/slurm/");
  app.add_option("--array-size", slurm_options.array_size, "--slurm: number of shards (array tasks)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--tune-array-size", slurm_options.tune_array_size,
                 "--slurm: tuning shards (array tasks); 0 = --array-size, at most one per tuning "
                 "scan (without a tuning split: one --tune-only job)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  app.add_option("--partition", slurm_options.partition, "--slurm: partition of every job");
  app.add_option("--sbatch-arg", slurm_options.sbatch_args,
                 "--slurm: extra sbatch argument for every job, e.g. --sbatch-arg=--time=30 (repeatable)");
  app.add_option("--max-resubmits", slurm_options.max_resubmits,
                 "--slurm: rounds of resubmitting shards that did not complete")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  app.add_option("--slurm-watch", watch_dir, "(used by the --slurm watch job)")->group("");
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force the progress bar on stderr even when not a terminal");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress, &threads); rc >= 0) return rc;
  if (!app.count("--jobs")) jobs = std::min(2, DefaultThreads());

  if (!watch_dir.empty()) return WatchSlurmEval(watch_dir);
  if (!tune_merge_dir.empty()) {
    if (!datasets.empty() || slurm || !shard_arg.empty() || resume || tune_only || !merge_dir.empty()) {
      std::fprintf(stderr, "ironkit eval: --tune-merge OUT takes no DATASET, --slurm, --shard, --resume, "
                           "--tune-only or --merge\n");
      return 2;
    }
    return RunTuneMerge(tune_merge_dir, quiet);
  }
  if (!merge_dir.empty()) {
    if (!datasets.empty() || slurm || !shard_arg.empty() || resume || tune_only) {
      std::fprintf(stderr, "ironkit eval: --merge OUT takes no DATASET, --slurm, --shard, --resume or --tune-only\n");
      return 2;
    }
    return RunMerge(merge_dir, gates, reference, quiet,
                    floors_file.empty() ? std::nullopt : std::optional<eval::Floors>(eval::ReadFloors(floors_file)),
                    allow_missing);
  }
  if (datasets.empty() || outdir.empty()) {
    std::fprintf(stderr, "ironkit eval: DATASET and -o OUTDIR are required (or --merge OUT)\n");
    return 2;
  }
  eval::ShardSpec shard;
  if (!shard_arg.empty()) {
    try {
      shard = eval::ParseShard(shard_arg);
    } catch (const Error& e) {
      std::fprintf(stderr, "ironkit eval: %s\n", e.what());
      return 2;
    }
  }
  if (slurm && (!shard_arg.empty() || tune_only)) {
    std::fprintf(stderr, "ironkit eval: --slurm makes the shards itself (no --shard or --tune-only)\n");
    return 2;
  }
  if (!thresholds_file.empty() && tune_only) {
    std::fprintf(stderr, "ironkit eval: --thresholds FILE replaces tuning (no --tune-only)\n");
    return 2;
  }
  const std::string tune_arg = tune;  // with --thresholds: must be the file's tuning split
  // Figure names are checked before any work (tuning, scans) and without the renderer module.
  const std::vector<std::string> figure_list = no_figures ? std::vector<std::string>{} : SplitList(figures_arg);
#ifdef IRONKIT_HAVE_RENDER
  try {
    render::CheckScanFigureNames(figure_list);
  } catch (const Error& e) {
    std::fprintf(stderr, "ironkit eval: --figures: %s\n", e.what());
    return 2;
  }
#else
  (void)figure_list;
#endif

  // Descriptors.
  std::vector<std::string> descriptors =
      descriptors_arg == "all" ? eval::AllRuns() : SplitList(descriptors_arg);
  if (descriptors.empty()) {
    std::fprintf(stderr, "ironkit eval: --descriptors is empty\n");
    return 2;
  }
  for (const std::string& d : descriptors) {
    if (!eval::IsKnownRun(d)) {
      std::fprintf(stderr, "ironkit eval: unknown descriptor '%s' (registered: %s)\n", d.c_str(),
                   Join(eval::AllRuns()).c_str());
      return 2;
    }
  }

  // Gates: parsed and checked before any work.
  std::vector<eval::Gate> parsed_gates;
  std::map<std::string, eval::DescriptorSummary> reference_summary;
  if (!reference.empty()) reference_summary = eval::ReadSummary(reference);
  std::optional<eval::Floors> floors;
  if (!floors_file.empty()) floors = eval::ReadFloors(floors_file);
  for (const std::string& g : gates) {
    try {
      parsed_gates.push_back(eval::ParseGate(g));
    } catch (const Error& e) {
      std::fprintf(stderr, "ironkit eval: %s\n", e.what());
      return 2;
    }
    for (const eval::GateMetric& m : parsed_gates.back().Metrics()) {
      if (m.reference && reference.empty()) {
        std::fprintf(stderr, "ironkit eval: gate '%s' uses '%s' but no --reference was given\n",
                     g.c_str(), m.Name().c_str());
        return 2;
      }
      if (!m.reference && std::find(descriptors.begin(), descriptors.end(), m.descriptor) == descriptors.end()) {
        std::fprintf(stderr, "ironkit eval: gate '%s' needs descriptor '%s', which is not in --descriptors (%s)\n",
                     g.c_str(), m.descriptor.c_str(), Join(descriptors).c_str());
        return 2;
      }
    }
  }

  // Tuning split (policy in eval/policy.h: tuning on an evaluated dataset is refused).
  {
    const eval::TuningSplitChoice split = eval::ChooseTuningSplit({datasets, tune, no_tune});
    if (!split.refusal.empty()) {
      std::fprintf(stderr, "ironkit eval: %s\n", split.refusal.c_str());
      return 2;
    }
    tune = split.split;
  }

  std::vector<eval::Dataset> sets;
  for (const std::string& path : datasets) {
    sets.push_back(eval::ReadDataset(path));
    for (eval::DatasetScan& s : sets.back().scans) {  // the command line's frame options win
      if (!frame.intrinsics.empty()) s.frame.intrinsics = frame.intrinsics;
      if (frame.depth_scale > 0) s.frame.depth_scale = frame.depth_scale;
    }
  }
  auto out_of = [&](const eval::Dataset& set) {
    return sets.size() == 1 ? outdir : (fs::path(outdir) / set.name).string();
  };

  if (slurm) {
    std::vector<std::string> out_dirs;
    for (const eval::Dataset& set : sets) out_dirs.push_back(out_of(set));
    // Tuning shards: one per tuning scan at most (a shard without scans would be a wasted job).
    int tune_shards = 0;
    if (thresholds_file.empty() && !tune.empty()) {
      const int scans = static_cast<int>(eval::ReadDataset(tune).scans.size());
      const int asked = slurm_options.tune_array_size > 0 ? slurm_options.tune_array_size : slurm_options.array_size;
      tune_shards = std::max(1, std::min(asked, scans));
    }
    return SubmitEvalToSlurm(outdir, out_dirs, ArgsWithoutSlurm(argc, argv), !thresholds_file.empty(),
                             tune_shards, app.count("--threads") > 0, slurm_options);
  }

  // Options per descriptor: the detector's defaults, then --config, then --set.
  eval::EvalOptions options;
  options.descriptors = descriptors;
  options.labels.field = label_field;
  try {  // an option error, before any scan is read
    options.labels.Check();
  } catch (const Error& e) {
    std::fprintf(stderr, "ironkit eval: --label-field '%s': %s\n", EscapeInvalidUtf8(label_field, true).c_str(),
                 e.what());
    return 2;
  }
  options.jobs = jobs;
  int pcl_way_scans = -1;
  if (pcl_way_scans_arg != "all") {
    try {
      std::size_t used = 0;
      pcl_way_scans = std::stoi(pcl_way_scans_arg, &used);
      if (used != pcl_way_scans_arg.size() || pcl_way_scans < 0) throw std::invalid_argument("");
    } catch (const std::exception&) {
      std::fprintf(stderr, "ironkit eval: --pcl-way-scans '%s': not a count >= 0 or 'all'\n",
                   EscapeInvalidUtf8(pcl_way_scans_arg, true).c_str());
      return 2;
    }
  }
  options.pcl_way_times = pcl_way_scans != 0;
  // Without --up, a config or --set plane.up: the dataset's up where it has one, else auto.
  const std::string up_default = UpComesFromDataset(up, config, settings) ? "auto" : up;
  for (const std::string& d : descriptors) {
    if (d == eval::kPaperRun) {
      // The paper's exact pipeline: the preset, then the user's --set (on top of --config).
      std::vector<std::string> paper = PresetAssignments("paper");
      paper.insert(paper.end(), settings.begin(), settings.end());
      options.perception_for[d] = LoadPerceptionOptions("wild", config, paper, "", up_default, threads);
    } else {
      options.perception_for[d] =
          LoadPerceptionOptions(eval::DetectorOfRun(d), config, settings, "", up_default, threads);
    }
  }
  options.perception = options.perception_for.at(descriptors.front());
  if (!up.empty()) options.use_dataset_up = false;
  if (app.count("--label-field")) options.use_dataset_label_field = false;

  // Tuning split (policy in eval/policy.h: tuning on an evaluated dataset is refused, exit 2).
  {
    const eval::TuningSplitChoice split = eval::ChooseTuningSplit({datasets, tune, no_tune});
    if (!split.refusal.empty()) {
      std::fprintf(stderr, "ironkit eval: %s\n", split.refusal.c_str());
      return 2;
    }
    tune = split.split;
  }
  if (!thresholds_file.empty()) no_tune = true, tune.clear();  // the file's split, checked below

  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (ec) throw FileError(outdir, "cannot create output folder: " + ec.message());

  std::string command = "ironkit";
  for (int i = 0; i < argc; ++i) command += std::string(" ") + (i == 0 ? "eval" : argv[i]);

  const nlohmann::json build = eval::BuildFingerprint();
  const nlohmann::json tuning_fingerprint = TuningFingerprint(options, tune, sweep_step, build);
  const int threads_per_run = std::max(1, DefaultThreads() / std::max(1, jobs));
  StopSignals stop_signals;

  // Thresholds: from --thresholds FILE, from this run's own thresholds.json (--resume), or
  // chosen now (tuning split, else the registered ones) and written to OUTDIR/thresholds.json.
  Thresholds th;
  bool have_thresholds = false;
  const std::string own_thresholds = (fs::path(outdir) / "thresholds.json").string();
  if (!thresholds_file.empty()) {
    nlohmann::json fp;
    th = ReadThresholdsFile(thresholds_file, &fp);
    const std::string file_split = fp.value("tuning_split", "");
    if (!tune_arg.empty() && fs::absolute(tune_arg).lexically_normal().string() != file_split) {
      std::fprintf(stderr, "ironkit eval: %s was tuned on '%s', not on --tune %s\n", thresholds_file.c_str(),
                   file_split.c_str(), tune_arg.c_str());
      return 2;
    }
    if (!file_split.empty()) {  // thresholds tuned on an evaluated dataset are refused too
      const eval::TuningSplitChoice split = eval::ChooseTuningSplit({datasets, file_split, false});
      if (!split.refusal.empty()) {
        std::fprintf(stderr, "ironkit eval: %s: %s\n", thresholds_file.c_str(), split.refusal.c_str());
        return 2;
      }
    }
    nlohmann::json mine = tuning_fingerprint, theirs = fp;
    mine.erase("tuning_split"), mine.erase("sweep_step"), theirs.erase("tuning_split"), theirs.erase("sweep_step");
    const std::vector<std::string> diff = eval::JsonDifferences(theirs, mine);
    if (!diff.empty()) {
      std::fprintf(stderr,
                   "ironkit eval: %s: its thresholds were chosen with other options or another build "
                   "(file vs this run):%s\n",
                   thresholds_file.c_str(), DiffLines(diff).c_str());
      return 2;
    }
    for (const std::string& d : descriptors) {
      if (!th.choices.count(d)) {
        std::fprintf(stderr, "ironkit eval: %s has no thresholds for descriptor '%s'\n",
                     thresholds_file.c_str(), d.c_str());
        return 2;
      }
    }
    tune = th.tuning_split;
    if (!th.sweep_csv.empty()) {  // the sweep lies beside the thresholds file
      const fs::path sweep = fs::absolute(fs::path(thresholds_file).parent_path() / th.sweep_csv);
      th.sweep_csv = sweep.lexically_normal().lexically_relative(fs::absolute(outdir).lexically_normal()).string();
    }
    have_thresholds = true;
  } else if (resume && shard.whole() && fs::exists(own_thresholds, ec)) {
    nlohmann::json fp;
    Thresholds previous = ReadThresholdsFile(own_thresholds, &fp);
    if (eval::JsonDifferences(fp, tuning_fingerprint).empty()) {
      th = previous;
      have_thresholds = true;
      log::Info("--resume: thresholds from " + own_thresholds + " (not tuned again)");
    } else {
      log::Info("--resume: " + own_thresholds + " was chosen with other options; choosing again");
    }
  }
  if (!have_thresholds) {
    for (const std::string& d : descriptors) {
      const PerceptionOptions& p = options.perception_for.at(d);
      const DetectorInfo* info = FindDetector(eval::DetectorOfRun(d));
      const bool changed = p.region.lower_threshold != info->lower_threshold ||
                           p.region.upper_threshold != info->upper_threshold;
      th.choices[d] = {{p.region.lower_threshold, p.region.upper_threshold},
                       changed ? std::string("--config/--set")
                               : info->thresholds_source + (d == eval::kPaperRun       ? " (paper preset)"
                                                            : d == eval::kWildTunedRun ? " (not tuned: no tuning split)"
                                                                                       : "")};
    }
    th.tuning_split = tune;
  }
  if (tune_only && !shard.whole() && tune.empty()) {
    std::fprintf(stderr, "ironkit eval: --tune-only --shard I/N needs a tuning split (--tune DIR, or a sibling "
                         "folder 'tune'); without one --tune-only alone writes the registered thresholds\n");
    return 2;
  }
  if (!tune.empty() && !have_thresholds) {
    eval::Dataset tune_set = eval::ReadDataset(tune);
    eval::EvalOptions tune_options = options;
    eval::SweepOptions sweep;
    sweep.step = sweep_step;
    tune_options.sweep_grid = eval::SweepGrid(sweep);
    tune_options.should_stop = &StopSignals::Stopped;
    tune_options.on_scan_done = [&](std::size_t done, std::size_t total, const eval::ScanEval& s) {
      log::Progress("[eval] tuning " + Bar(done, total) + " " + s.entry.name + " " + s.status);
    };
    if (!shard.whole()) {
      // A tuning shard: its scans (by the same name hash as evaluation shards), each with its
      // sweep, to OUT/tune-shards/; `--tune-merge OUT` chooses the thresholds from all shards.
      const std::string log_path = eval::TuneShardLogPath(outdir, shard);
      fs::create_directories(fs::path(log_path).parent_path(), ec);
      nlohmann::json fingerprint = tuning_fingerprint;
      fingerprint["registered"] = ChoicesJson(th.choices);
      fingerprint["tuning_manifest"] = tune_set.manifest_json;
      std::vector<eval::DatasetScan> mine;
      for (const eval::DatasetScan& e : tune_set.scans)
        if (eval::ShardOf(e.name, shard.count) == shard.index) mine.push_back(e);
      LogStart start;
      if (!ResumeLog(log_path, fingerprint, shard, mine, outdir, resume, &start)) return 2;
      tune_set.scans.clear();
      for (const eval::DatasetScan& e : mine)
        if (!start.finished.count(e.name)) tune_set.scans.push_back(e);
      eval::ResultsLogWriter writer(
          log_path,
          {{"kind", "header"},
           {"format", 1},
           {"fingerprint", fingerprint},
           {"shard", {{"index", shard.index}, {"count", shard.count}}},
           {"dataset_path", fs::absolute(tune).lexically_normal().string()},
           {"dataset_root", tune},
           {"tuning_split_arg", tune},
           {"descriptors", descriptors},
           {"scans_in_shard", mine.size()},
           {"resumed_scans", start.finished.size()},
           {"command", command},
           {"machine", MachineJson(eval::DetectMachine())},
           {"started_utc", UtcNow()}},
          start.keep_bytes);
      tune_options.on_scan_done = [&](std::size_t done, std::size_t, const eval::ScanEval& s) {
        writer.Append(eval::ScanEvalToJson(s, outdir));
        log::Progress("[eval] tuning " + Bar(start.finished.size() + done, mine.size()) + " " + s.entry.name +
                      " " + s.status);
      };
      log::Info("tuning shard " + shard.Label() + " of " + tune + ": " + std::to_string(tune_set.scans.size()) +
                " of its " + std::to_string(mine.size()) + " scans to do");
      const eval::DatasetEval ran = eval::EvaluateDataset(tune_set, tune_options);
      if (ran.interrupted) {
        std::fprintf(stderr, "ironkit eval: %s during tuning shard %s; every finished scan is in %s; the same "
                             "command with --resume continues\n",
                     StopSignals::Name().c_str(), shard.Label().c_str(), log_path.c_str());
        return StopSignals::ExitCode();
      }
      writer.Append({{"kind", "done"}, {"scans", mine.size()}, {"finished_utc", UtcNow()}});
      if (!quiet)
        std::printf("tuning shard %s: %zu scans (%zu from the log) -> %s; then `ironkit eval --tune-merge %s`\n",
                    shard.Label().c_str(), mine.size(), start.finished.size(), log_path.c_str(), outdir.c_str());
      return 0;
    }
    log::Info("tuning thresholds on " + tune + " (" + std::to_string(tune_set.scans.size()) + " scans)");
    const eval::DatasetEval tuned = eval::EvaluateDataset(tune_set, tune_options);
    if (tuned.interrupted) {
      std::fprintf(stderr, "ironkit eval: %s during tuning (%zu of %zu tuning scans done); no scan "
                           "was evaluated, nothing to report\n",
                   StopSignals::Name().c_str(), tuned.scans.size(), tune_set.scans.size());
      return StopSignals::ExitCode();
    }
    // The tuning split is complete or the run fails too (issue 23 item 3).
    const std::vector<std::string> tune_missing = eval::MissingScores(tuned);
    for (const std::string& m : tune_missing) std::fprintf(stderr, "ironkit eval: tuning split: %s\n", m.c_str());
    if (!tune_missing.empty() && !allow_missing) return 1;
    ChooseFromSweeps(tuned.scans, descriptors, tune_options.sweep_grid, tune, outdir, &th);
  }
  for (const auto& [d, c] : th.choices) options.thresholds[d] = c.thresholds;
  if (thresholds_file.empty() && shard.whole())
    WriteThresholdsFile(own_thresholds, th, tuning_fingerprint, command, quiet || !tune_only);
  if (tune_only) return 0;

  Figures figures;
#ifdef IRONKIT_HAVE_RENDER
  figures.names = figure_list;
  figures.charts = !no_figures;
#endif

  bool all_passed = true, any_incomplete = false;
  for (std::size_t k = 0; k < sets.size(); ++k) {
    const eval::Dataset& set = sets[k];
    const std::string out = out_of(set);
    fs::create_directories(out, ec);
    eval::ReportInputs inputs;
    inputs.command_line = command;
    inputs.thresholds = th.choices;
    inputs.tuning_split = tune;
    inputs.tuning_scans = th.tuning_scans;
    inputs.sweep_csv = th.sweep_csv.empty() ? "" : (sets.size() == 1 ? th.sweep_csv : "../" + th.sweep_csv);
    inputs.machine = eval::DetectMachine();
    inputs.jobs = jobs;
    inputs.threads_per_run = threads_per_run;
    nlohmann::json run_options = nlohmann::json::object();
    for (const std::string& d : descriptors) {
      // Without "threads": results do not depend on it (the machine section tells the threads).
      run_options[d] = OptionsJsonWithoutThreads(eval::OptionsFor(d, set, nullptr, options));
      inputs.options[d] = run_options[d];
    }
    const nlohmann::json fingerprint = {
        {"format", 1},
        {"build", build},
        {"descriptors", descriptors},
        {"options", run_options},
        {"thresholds", ChoicesJson(th.choices)},
        {"labels", {{"field", options.labels.field},
                    {"png_min_height", options.labels.png_min_height},
                    {"png_max_height", options.labels.png_max_height}}},
        {"use_dataset_up", options.use_dataset_up},
        {"use_dataset_label_field", options.use_dataset_label_field},
        {"dataset", fs::absolute(set.root).lexically_normal().string()},
        {"dataset_manifest", set.manifest_json},
        {"figures", figures.names}};

    // This run's scans (a shard's, or all) and those its log already holds (--resume).
    std::vector<eval::DatasetScan> mine;
    for (const eval::DatasetScan& e : set.scans)
      if (shard.whole() || eval::ShardOf(e.name, shard.count) == shard.index) mine.push_back(e);
    const std::string log_path = eval::ResultsLogPath(out, shard);
    LogStart start;
    if (!ResumeLog(log_path, fingerprint, shard, mine, out, resume, &start)) return 2;
    const std::map<std::string, eval::ScanEval>& finished = start.finished;
    eval::Dataset todo = set;
    todo.scans.clear();
    for (const eval::DatasetScan& e : mine)
      if (!finished.count(e.name)) todo.scans.push_back(e);

    const nlohmann::json header = {
        {"kind", "header"},
        {"format", 1},
        {"fingerprint", fingerprint},
        {"shard", {{"index", shard.index}, {"count", shard.count}}},
        {"dataset_path", fs::absolute(set.root).lexically_normal().string()},
        {"dataset_root", set.root},
        {"descriptors", descriptors},
        {"scans_in_shard", mine.size()},
        {"resumed_scans", finished.size()},
        {"report", ReportInputsJson(inputs, gates, reference, figures)},
        {"machine", MachineJson(inputs.machine)},
        {"started_utc", UtcNow()}};
    eval::ResultsLogWriter writer(log_path, header, start.keep_bytes);

    eval::EvalOptions run = options;
    run.pcl_way_only = eval::FirstScanNames(set, pcl_way_scans);  // of the whole dataset, not the shard
    run.should_stop = &StopSignals::Stopped;
    run.on_scan_done = [&](std::size_t done, std::size_t, const eval::ScanEval& s) {
      writer.Append(eval::ScanEvalToJson(s, out));
      std::string line = "[eval] " + Bar(finished.size() + done, mine.size()) + " " + s.entry.name + " " + s.status;
      for (const auto& [d, e] : s.descriptors) line += " " + d + "=" + Pct(e.scores.jsi);
      log::Progress(line);
    };
#ifdef IRONKIT_HAVE_RENDER
    if (!figures.names.empty()) {
      const std::string fig_dir = (fs::path(out) / "figures").string();
      fs::create_directories(fig_dir, ec);
      const std::vector<std::string> figure_names = figures.names;
      run.figures = [fig_dir, figure_names](const eval::DatasetScan& entry, const Scan& scan, const std::string& d,
                                            const PerceptionResult& result, const eval::Labels& labels) {
        render::FigureOptions fo;
        fo.width = 640;
        fo.height = 480;
        fo.title = entry.name + " " + d;
        std::vector<std::string> files;
        try {
          for (const auto& [name, path] :
               render::WriteScanFigures(scan, result, &labels.per_vertex, fig_dir, entry.name + "_" + d + "_", fo, figure_names))
            files.push_back(path);
        } catch (const std::exception& e) {
          log::Warning(entry.name + " / " + d + ": figure failed: " + e.what());
        }
        return files;
      };
    }
#endif
    log::Info("evaluating " + set.root + " (" + std::to_string(todo.scans.size()) + " scans" +
              (shard.whole() ? "" : " of shard " + shard.Label()) +
              (finished.empty() ? "" : ", " + std::to_string(finished.size()) + " already done") + ", " +
              Join(descriptors) + ")");
    const eval::DatasetEval ran = eval::EvaluateDataset(todo, run);
    if (!ran.interrupted) writer.Append({{"kind", "done"}, {"scans", mine.size()}, {"finished_utc", UtcNow()}});

    // Every finished scan of this run, in dataset order.
    eval::DatasetEval result;
    result.dataset = set;
    result.descriptors = descriptors;
    result.interrupted = ran.interrupted;
    std::map<std::string, const eval::ScanEval*> by_name;
    for (const eval::ScanEval& s : ran.scans) by_name[s.entry.name] = &s;
    for (const auto& [name, s] : finished) by_name[name] = &s;
    for (const eval::DatasetScan& e : mine)
      if (by_name.count(e.name)) result.scans.push_back(*by_name.at(e.name));
    result.summary = eval::Summarize(result.scans, descriptors);

    if (!shard.whole()) {
      if (!quiet)
        std::printf("shard %s of %s: %zu of %zu scans done (%zu from the log) -> %s%s\n", shard.Label().c_str(),
                    set.root.c_str(), result.scans.size(), mine.size(), finished.size(), log_path.c_str(),
                    ran.interrupted ? " (interrupted: rerun with --resume)" : "");
    } else {
      if (ran.interrupted)
        inputs.notes.push_back("Interrupted (" + StopSignals::Name() + "): " + std::to_string(result.scans.size()) +
                               " of " + std::to_string(mine.size()) +
                               " scans finished; this report covers those only. The same command with "
                               "--resume evaluates the rest.");
      if (!finished.empty())
        inputs.notes.push_back("Resumed: " + std::to_string(finished.size()) + " scan(s) came from " +
                               log_path + " of an earlier run.");
      bool incomplete = false;
      if (!FinishReport(out, result, inputs, parsed_gates, reference_summary,
                        sets.size() > 1 ? set.name + ": " : std::string(), figures.charts, quiet, floors,
                        &incomplete))
        all_passed = false;
      any_incomplete |= incomplete;
    }
    if (ran.interrupted) {
      std::fprintf(stderr, "ironkit eval: %s: stopped after %zu of %zu scans; every finished scan is in %s; "
                           "the same command with --resume continues\n",
                   StopSignals::Name().c_str(), result.scans.size(), mine.size(), log_path.c_str());
      return StopSignals::ExitCode();
    }
  }
  if (any_incomplete && !allow_missing) {
    std::fprintf(stderr, "ironkit eval: incomplete evaluation: the scans above were not scored (the report "
                         "marks its means partial); fix them, or pass --allow-missing\n");
    return 1;
  }
  return all_passed ? 0 : kExitGateFailed;
}

}  // namespace ironkit::cli
