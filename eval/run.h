// The orchestration of `ironkit eval` (issue 24 item 5), as plain functions on plain data: the
// thresholds (a thresholds file, the run's own on --resume, the registered ones, the tuning
// split's sweep in one process or as tuning shards, --tune-merge), the evaluation of each
// dataset (a shard or all of it, its results log, --resume, figure scheduling), the report with
// its accuracy gates and floors, and --merge of the shards' logs. The command line parses,
// prints and calls; nothing here writes to stdout or stderr: errors, progress and finished
// reports go to the caller through RunHooks, and the outcome is a RunStatus the caller maps to
// its exit code. Figures are drawn by functions the caller passes in (eval never links render).
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eval/dataset.h"
#include "eval/evaluate.h"
#include "eval/floors.h"
#include "eval/gates.h"
#include "eval/report.h"
#include "eval/results_log.h"
#include "eval/thresholds.h"

namespace ironkit::eval {

// How a step ended; `ironkit eval` maps it to 0, 3, 1, 1, 2 and 128 + signal.
enum class RunStatus { kOk, kGateFailed, kIncomplete, kError, kUsage, kInterrupted };

// A shard's run that ended (evaluation or tuning shard): what the command prints.
struct ShardDone {
  bool tuning = false;       // a tuning shard (`--tune-only --shard`), else an evaluation shard
  std::string shard;         // "2/3"
  std::string dataset_root;  // as given
  std::size_t done = 0;      // finished scans of the shard (from the log included)
  std::size_t scans = 0;     // the shard's scans
  std::size_t resumed = 0;   // of those, from the log
  std::string log_path;
  bool interrupted = false;
};

// How the orchestration talks to its caller. Every member may be empty.
struct RunHooks {
  // One error line (lines below it indented), without the command's prefix.
  std::function<void(const std::string&)> error;
  // After each finished scan; phase "" (evaluation) or "tuning"; done / total count this run's
  // scans, those from its log included.
  std::function<void(const std::string& phase, std::size_t done, std::size_t total, const ScanEval&)> progress;
  std::function<bool()> should_stop;       // polled before each scan starts (SIGINT/SIGTERM)
  std::function<std::string()> stop_name;  // "SIGINT" / "SIGTERM", for messages and report notes
  // A report was written (OUT holds it): the summary to print.
  std::function<void(const std::string& out, const DatasetEval&, const ReportInputs&)> report;
  std::function<void(const ShardDone&)> shard_done;  // a shard (no report) ended
};

// Figures, drawn by the caller (the render module) while eval schedules them. Both may be empty.
struct FigureWriters {
  // One scan and run, while the scan is in memory: the files written into fig_dir.
  std::function<std::vector<std::string>(const std::string& fig_dir, const DatasetScan&, const Scan&,
                                         const std::string& run, const PerceptionResult&, const Labels&)>
      scan;
  // The Table I charts of a finished evaluation: the files written into fig_dir.
  std::function<std::vector<std::string>(const std::string& fig_dir, const DatasetEval&)> charts;
};

// `datasets` == 1: outdir; else outdir/<dataset name>.
std::string DatasetOutputFolder(const std::string& outdir, const Dataset& set, std::size_t datasets);
// The scans of `scans` in shard `shard` (all of them for a whole run), in order.
std::vector<DatasetScan> ScansOfShard(const std::vector<DatasetScan>& scans, const ShardSpec& shard);

// --- thresholds ---
struct ThresholdsOptions {
  std::string outdir;
  std::string thresholds_file;         // --thresholds FILE, "" = none
  std::string tune_arg;                // --tune as given: with a file it must be the file's split
  std::vector<std::string> evaluated;  // the evaluated datasets (a file tuned on one is refused)
  std::string tune;                    // the tuning split ("" = none; ignored with a file)
  double sweep_step = 0.05;
  ShardSpec shard;                     // with tune_only: a tuning shard
  bool tune_only = false;
  bool resume = false;
  bool allow_missing = false;
  std::string command;                 // the command line, recorded in files
  nlohmann::json build;                // BuildFingerprint()
};

struct ThresholdsRun {
  RunStatus status = RunStatus::kOk;
  Thresholds thresholds;  // what the runs use
  std::string tuning_split;  // the split they were tuned on as the report names it, "" = none
  std::string written;    // the thresholds file this step wrote, "" when none
  bool tuning_shard = false;  // a tuning shard ran (ShardDone went to the hooks); nothing else to do
};

// From the thresholds file (checked against this run's fingerprint and datasets), from
// OUTDIR/thresholds.json on --resume when its fingerprint agrees, else the registered ones,
// then tuned on the tuning split (one process, or the tuning shard `shard` to
// OUTDIR/tune-shards/), and written to OUTDIR/thresholds.json (one process, no file).
// A refusal is an error line through the hooks and kUsage; an interrupted tuning kInterrupted;
// an incomplete tuning split kIncomplete unless allow_missing. @throws Error / FileError.
ThresholdsRun ChooseThresholds(const EvalOptions& options, const ThresholdsOptions& o, const RunHooks& hooks);

// `ironkit eval --tune-merge OUT`: the thresholds of the tuning shards' logs (OUT/tune-shards),
// chosen as one `--tune-only` process chooses them, to OUT/thresholds.json and
// OUT/threshold_sweep.csv. On failure: kError and the message in *error.
struct TuneMergeRun {
  RunStatus status = RunStatus::kOk;
  std::string error;  // one line, without the command's prefix
  Thresholds thresholds;
  std::string written;  // OUT/thresholds.json
};
TuneMergeRun TuneMerge(const std::string& outdir);

// --- evaluation ---
struct RunOptions {
  std::string outdir;  // one dataset: its output folder; several: a subfolder per dataset
  ShardSpec shard;     // not whole: that shard's scans to OUT/shards/, no report (see Merge)
  bool resume = false;
  bool allow_missing = false;  // without: a scan not scored fails the run (kIncomplete)
  int pcl_way_scans = -1;      // the PCL way is timed on the first N scans of each dataset; < 0 all
  nlohmann::json build;        // BuildFingerprint()
  std::string command;
  std::string tuning_split;  // ThresholdsRun::tuning_split, for the report
  int jobs = 1;
  int threads_per_run = 1;
  std::vector<std::string> figure_names;  // per-scan figures (FigureWriters::scan draws them)
  bool charts = false;                     // the Table I charts (FigureWriters::charts)
  FigureWriters figures;
  // Gates (--require) as given and parsed, the --reference results.json and its summary, floors.
  std::vector<std::string> gate_texts;
  std::vector<Gate> gates;
  std::string reference;
  std::map<std::string, DescriptorSummary> reference_summary;
  std::optional<Floors> floors;
};

// Every dataset in turn: its scans (the shard's), each appended to its results log as it
// finishes (--resume keeps those already there), then (whole runs) the report with its gates
// and floors. Statuses: kOk, kGateFailed, kIncomplete, kUsage (--resume refused),
// kInterrupted. @throws Error / FileError.
RunStatus EvaluateRun(const std::vector<Dataset>& sets, const EvalOptions& options, const Thresholds& th,
                      const RunOptions& o, const RunHooks& hooks);

// --- report, gates and floors ---
struct ReportOptions {
  std::vector<Gate> gates;
  std::map<std::string, DescriptorSummary> reference_summary;  // what "ref." terms read
  std::optional<Floors> floors;
  std::string gate_prefix;  // "paper10: " when several datasets share the run, else ""
  bool charts = false;
  FigureWriters figures;
};
struct ReportOutcome {
  bool passed = true;       // every gate and floor held
  bool incomplete = false;  // some scan was not scored by some run (each named by an error line)
};
// Charts, gates and floors (their lines into inputs->gates, failures also as error lines), the
// four report files into `out`, then hooks.report. @throws FileError.
ReportOutcome FinishReport(const std::string& out, const DatasetEval& result, ReportInputs* inputs,
                           const ReportOptions& o, const RunHooks& hooks);

// --- merge ---
struct MergeOptions {
  std::string outdir;              // an output folder with shards/, or a folder of such folders
  std::vector<std::string> gates;  // --require: replaces the shards' gates (and their reference)
  std::string reference;
  std::optional<Floors> floors;
  bool allow_missing = false;
  FigureWriters figures;
};
struct MergeRun {
  RunStatus status = RunStatus::kOk;
  std::string error;  // kError / kUsage: one line, without the command's prefix
};
// `ironkit eval --merge OUT`: one report per output folder from its shards' logs.
// @throws FileError when there is nothing to merge.
MergeRun Merge(const MergeOptions& o, const RunHooks& hooks);

// The "report" object of a results-log header: what a merge needs to write the same report.
nlohmann::json ReportInputsJson(const ReportInputs& in, const std::vector<std::string>& gates,
                                const std::string& reference, bool charts);

}  // namespace ironkit::eval
