#include "eval/run.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>

#include "core/check.h"
#include "core/log.h"
#include "eval/policy.h"

namespace ironkit::eval {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

void ReportError(const RunHooks& hooks, const std::string& line) {
  if (hooks.error) hooks.error(line);
}

std::string StopName(const RunHooks& hooks) { return hooks.stop_name ? hooks.stop_name() : "SIGINT"; }

std::string Absolute(const std::string& path) { return fs::absolute(path).lexically_normal().string(); }

std::string DiffLines(const std::vector<std::string>& diff) {
  std::string s;
  for (const std::string& d : diff) s += "\n  " + d;
  return s;
}

json ShardJson(const ShardSpec& shard) { return {{"index", shard.index}, {"count", shard.count}}; }

// The scans of a shard's (or a whole run's) results log that --resume keeps.
struct LogStart {
  std::map<std::string, ScanEval> finished;
  std::optional<std::size_t> keep_bytes;  // none: the log is started afresh
};

// Returns false (after an error line) when the log was written with another fingerprint or shard.
bool ResumeLog(const std::string& log_path, const json& fingerprint, const ShardSpec& shard,
               const std::vector<DatasetScan>& mine, const std::string& out, bool resume, LogStart* start,
               const RunHooks& hooks) {
  std::error_code ec;
  if (!resume) return true;
  if (!fs::exists(log_path, ec)) {
    log::Info("--resume: no results log " + log_path + " yet; starting from the first scan");
    return true;
  }
  const ResultsLog previous = ReadResultsLog(log_path);
  for (const std::string& w : previous.warnings) log::Warning(w);
  const json& h = previous.header();
  std::vector<std::string> diff = JsonDifferences(h.value("fingerprint", json()), fingerprint);
  if (h.value("shard", json()) != ShardJson(shard))
    diff.insert(diff.begin(), "shard: " + h.value("shard", json()).dump() + " vs " + shard.Label());
  if (!diff.empty()) {
    // One line saying what is wrong (issue 27: `ironkit eval: FILE: problem`), the differences below it.
    ReportError(hooks, log_path + ": --resume refused: the log was written with other options, build or thresholds (" +
                     std::to_string(diff.size()) + " difference" + (diff.size() == 1 ? "" : "s") +
                     ", log vs this run, below); resume with the same command, or run without --resume (or "
                     "with another -o) to start over" + DiffLines(diff));
    return false;
  }
  for (const DatasetScan& e : mine) {
    auto it = previous.scans.find(e.name);
    if (it != previous.scans.end()) start->finished.emplace(e.name, ScanEvalFromLog(previous, e, out));
  }
  start->keep_bytes = previous.good_bytes;
  log::Info("--resume: " + std::to_string(start->finished.size()) + " of " + std::to_string(mine.size()) +
            " scans already in " + log_path);
  return true;
}

// The scans of `mine` that are not in the log yet.
std::vector<DatasetScan> Todo(const std::vector<DatasetScan>& mine, const LogStart& start) {
  std::vector<DatasetScan> todo;
  for (const DatasetScan& e : mine)
    if (!start.finished.count(e.name)) todo.push_back(e);
  return todo;
}

// The header line of a results log (a tuning shard's adds its split and command, a run's its
// report inputs; both the machine).
json LogHeader(const json& fingerprint, const ShardSpec& shard, const std::string& dataset_root,
               const std::vector<std::string>& descriptors, std::size_t scans, std::size_t resumed) {
  return {{"kind", "header"},
          {"format", 1},
          {"fingerprint", fingerprint},
          {"shard", ShardJson(shard)},
          {"dataset_path", Absolute(dataset_root)},
          {"dataset_root", dataset_root},
          {"descriptors", descriptors},
          {"scans_in_shard", scans},
          {"resumed_scans", resumed},
          {"started_utc", UtcNow()}};
}

json DoneLine(std::size_t scans) { return {{"kind", "done"}, {"scans", scans}, {"finished_utc", UtcNow()}}; }

// --- thresholds ---

// --thresholds FILE: its thresholds, checked against this run. false after an error line.
bool ThresholdsFromFile(const EvalOptions& options, const ThresholdsOptions& o, const json& tuning_fingerprint,
                        Thresholds* th, const RunHooks& hooks) {
  json fp;
  *th = ReadThresholdsFile(o.thresholds_file, &fp);
  const std::string file_split = fp.value("tuning_split", "");
  if (!o.tune_arg.empty() && Absolute(o.tune_arg) != file_split) {
    ReportError(hooks, o.thresholds_file + " was tuned on '" + file_split + "', not on --tune " + o.tune_arg);
    return false;
  }
  if (!file_split.empty()) {  // thresholds tuned on an evaluated dataset are refused too
    const TuningSplitChoice split = ChooseTuningSplit({o.evaluated, file_split, false});
    if (!split.refusal.empty()) {
      ReportError(hooks, o.thresholds_file + ": " + split.refusal);
      return false;
    }
  }
  json mine = tuning_fingerprint, theirs = fp;
  for (json* j : {&mine, &theirs}) j->erase("tuning_split"), j->erase("sweep_step");
  const std::vector<std::string> diff = JsonDifferences(theirs, mine);
  if (!diff.empty()) {
    ReportError(hooks, o.thresholds_file + ": its thresholds were chosen with other options or another build "
                                     "(file vs this run):" + DiffLines(diff));
    return false;
  }
  for (const std::string& d : options.descriptors) {
    if (!th->choices.count(d)) {
      ReportError(hooks, o.thresholds_file + " has no thresholds for descriptor '" + d + "'");
      return false;
    }
  }
  if (!th->sweep_csv.empty()) {  // the sweep lies beside the thresholds file
    const fs::path sweep = fs::absolute(fs::path(o.thresholds_file).parent_path() / th->sweep_csv);
    th->sweep_csv = sweep.lexically_normal().lexically_relative(fs::absolute(o.outdir).lexically_normal()).string();
  }
  return true;
}

// A tuning shard (`--tune-only --shard I/N`): its tuning scans (by the same name hash as
// evaluation shards), each with its sweep, to OUT/tune-shards/.
RunStatus RunTuningShard(Dataset tune_set, EvalOptions tune_options, const ThresholdsOptions& o,
                         const json& tuning_fingerprint, const Thresholds& th, const RunHooks& hooks) {
  std::error_code ec;
  const std::string log_path = TuneShardLogPath(o.outdir, o.shard);
  fs::create_directories(fs::path(log_path).parent_path(), ec);
  json fingerprint = tuning_fingerprint;
  fingerprint["registered"] = ChoicesJson(th.choices);
  fingerprint["tuning_manifest"] = tune_set.manifest_json;
  const std::vector<DatasetScan> mine = ScansOfShard(tune_set.scans, o.shard);
  LogStart start;
  if (!ResumeLog(log_path, fingerprint, o.shard, mine, o.outdir, o.resume, &start, hooks)) return RunStatus::kUsage;
  tune_set.scans = Todo(mine, start);
  json header = LogHeader(fingerprint, o.shard, o.tune, tune_options.descriptors, mine.size(), start.finished.size());
  header["tuning_split_arg"] = o.tune;
  header["command"] = o.command;
  header["machine"] = MachineJson(DetectMachine());
  ResultsLogWriter writer(log_path, header, start.keep_bytes);
  tune_options.on_scan_done = [&](std::size_t done, std::size_t, const ScanEval& s) {
    writer.Append(ScanEvalToJson(s, o.outdir));
    if (hooks.progress) hooks.progress("tuning", start.finished.size() + done, mine.size(), s);
  };
  log::Info("tuning shard " + o.shard.Label() + " of " + o.tune + ": " + std::to_string(tune_set.scans.size()) +
            " of its " + std::to_string(mine.size()) + " scans to do");
  const DatasetEval ran = EvaluateDataset(tune_set, tune_options);
  if (ran.interrupted) {
    ReportError(hooks, StopName(hooks) + " during tuning shard " + o.shard.Label() + "; every finished scan is in " +
                     log_path + "; the same command with --resume continues");
    return RunStatus::kInterrupted;
  }
  writer.Append(DoneLine(mine.size()));
  if (hooks.shard_done)
    hooks.shard_done({true, o.shard.Label(), o.tune, mine.size(), mine.size(), start.finished.size(), log_path, false});
  return RunStatus::kOk;
}

// The tuning split's sweep in one process: the thresholds into *th.
RunStatus Tune(const Dataset& tune_set, const EvalOptions& tune_options, const ThresholdsOptions& o, Thresholds* th,
               const RunHooks& hooks) {
  log::Info("tuning thresholds on " + o.tune + " (" + std::to_string(tune_set.scans.size()) + " scans)");
  const DatasetEval tuned = EvaluateDataset(tune_set, tune_options);
  if (tuned.interrupted) {
    ReportError(hooks, StopName(hooks) + " during tuning (" + std::to_string(tuned.scans.size()) + " of " +
                     std::to_string(tune_set.scans.size()) + " tuning scans done); no scan was evaluated, "
                     "nothing to report");
    return RunStatus::kInterrupted;
  }
  // The tuning split is complete or the run fails too (issue 23 item 3).
  const std::vector<std::string> tune_missing = MissingScores(tuned);
  for (const std::string& m : tune_missing) ReportError(hooks, "tuning split: " + m);
  if (!tune_missing.empty() && !o.allow_missing) return RunStatus::kIncomplete;
  ChooseFromSweeps(tuned.scans, tune_options.descriptors, tune_options.sweep_grid, o.tune, o.outdir, th);
  return RunStatus::kOk;
}

}  // namespace

std::string DatasetOutputFolder(const std::string& outdir, const Dataset& set, std::size_t datasets) {
  return datasets == 1 ? outdir : (fs::path(outdir) / set.name).string();
}

std::vector<DatasetScan> ScansOfShard(const std::vector<DatasetScan>& scans, const ShardSpec& shard) {
  std::vector<DatasetScan> mine;
  for (const DatasetScan& e : scans)
    if (shard.whole() || ShardOf(e.name, shard.count) == shard.index) mine.push_back(e);
  return mine;
}

ThresholdsRun ChooseThresholds(const EvalOptions& options, const ThresholdsOptions& o, const RunHooks& hooks) {
  ThresholdsRun run;
  std::error_code ec;
  const std::string tune = o.thresholds_file.empty() ? o.tune : "";  // a file brings its own split
  run.tuning_split = tune;
  const json tuning_fingerprint = TuningFingerprint(options, tune, o.sweep_step, o.build);
  const std::string own_thresholds = (fs::path(o.outdir) / "thresholds.json").string();
  Thresholds& th = run.thresholds;
  bool have_thresholds = false;
  if (!o.thresholds_file.empty()) {
    if (!ThresholdsFromFile(options, o, tuning_fingerprint, &th, hooks)) return {RunStatus::kUsage, {}, "", "", false};
    run.tuning_split = th.tuning_split;
    have_thresholds = true;
  } else if (o.resume && o.shard.whole() && fs::exists(own_thresholds, ec)) {
    json fp;
    Thresholds previous = ReadThresholdsFile(own_thresholds, &fp);
    if (JsonDifferences(fp, tuning_fingerprint).empty()) {
      th = previous;
      have_thresholds = true;
      log::Info("--resume: thresholds from " + own_thresholds + " (not tuned again)");
    } else {
      log::Info("--resume: " + own_thresholds + " was chosen with other options; choosing again");
    }
  }
  if (!have_thresholds) th = RegisteredThresholds(options, tune);
  if (!tune.empty() && !have_thresholds) {
    EvalOptions tune_options = options;
    SweepOptions sweep;
    sweep.step = o.sweep_step;
    tune_options.sweep_grid = SweepGrid(sweep);
    tune_options.should_stop = hooks.should_stop;
    tune_options.on_scan_done = [&](std::size_t done, std::size_t total, const ScanEval& s) {
      if (hooks.progress) hooks.progress("tuning", done, total, s);
    };
    ThresholdsOptions with_tune = o;
    with_tune.tune = tune;
    if (!o.shard.whole()) {
      run.status = RunTuningShard(ReadDataset(tune), tune_options, with_tune, tuning_fingerprint, th, hooks);
      run.tuning_shard = true;
      return run;
    }
    run.status = Tune(ReadDataset(tune), tune_options, with_tune, &th, hooks);
    if (run.status != RunStatus::kOk) return run;
  }
  if (o.thresholds_file.empty() && o.shard.whole()) {
    WriteThresholdsFile(own_thresholds, th, tuning_fingerprint, o.command);
    run.written = own_thresholds;
  }
  return run;
}

namespace {

// A tuning record whose sweep has not one score per threshold pair of the grid.
struct SweepMismatch : ::ironkit::Error {
  using ::ironkit::Error::Error;
};

// The body of TuneMerge once the shards are merged. @throws json::exception (a header without
// its keys), SweepMismatch naming the shard log.
void TuneMergeThresholds(const MergedRun& merged, const std::string& outdir, TuneMergeRun* run) {
  json fingerprint = merged.header.at("fingerprint");
  Thresholds& th = run->thresholds;
  th.choices = ChoicesFromJson(fingerprint.at("registered"));
  const std::string tune = merged.header.at("tuning_split_arg").get<std::string>();
  th.tuning_split = tune;
  SweepOptions sweep;
  sweep.step = fingerprint.at("sweep_step").get<double>();
  fingerprint.erase("registered");  // what remains is a one-process run's fingerprint
  fingerprint.erase("tuning_manifest");
  const std::vector<ThresholdPair> grid = SweepGrid(sweep);
  const int count = merged.header.at("shard").at("count").get<int>();
  for (const ScanEval& scan : merged.eval.scans)
    for (const auto& [name, d] : scan.descriptors)
      if (scan.evaluated && d.sweep_reproduces_run && d.sweep.size() != grid.size())
        throw SweepMismatch((fs::path(outdir) / kTuneShardsFolder /
                             (ShardSpec{ShardOf(scan.entry.name, count), count}.FileStem() + ".jsonl"))
                                .string() +
                            ": the record of scan '" + scan.entry.name + "' has " + std::to_string(d.sweep.size()) +
                            " " + name + " sweep scores for " + std::to_string(grid.size()) + " threshold pairs");
  ChooseFromSweeps(merged.eval.scans, merged.eval.descriptors, grid, tune, outdir, &th);
  run->written = (fs::path(outdir) / "thresholds.json").string();
  WriteThresholdsFile(run->written, th, fingerprint,
                      "ironkit eval --tune-merge " + outdir + " (" + std::to_string(merged.shard_files.size()) +
                          " tuning shards; shard 1: " + merged.header.at("command").get<std::string>() + ")");
}

}  // namespace

TuneMergeRun TuneMerge(const std::string& outdir) {
  TuneMergeRun run;
  MergedRun merged;
  try {
    merged = MergeShardLogs(outdir, kTuneShardsFolder);
  } catch (const ::ironkit::Error& e) {
    return {RunStatus::kError, e.what(), {}, ""};
  }
  const std::string first_log = merged.shard_files.empty() ? outdir : merged.shard_files.front();
  try {
    TuneMergeThresholds(merged, outdir, &run);
    return run;
  } catch (const json::exception& e) {  // a header made by something else
    return {RunStatus::kError, first_log + ": not a tuning shard log's header: " + e.what(), {}, ""};
  } catch (const SweepMismatch& e) {
    return {RunStatus::kError, e.what(), {}, ""};
  }
}

// --- report, gates and floors ---

json ReportInputsJson(const ReportInputs& in, const std::vector<std::string>& gates, const std::string& reference,
                      bool charts) {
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
          {"charts", charts}};
}

namespace {

// The gate and floor lines of a complete evaluation into inputs->gates (failures also as error
// lines). Returns false when one failed.
bool CheckGatesAndFloors(const DatasetEval& result, const ReportOptions& o, ReportInputs* inputs,
                         const RunHooks& hooks) {
  bool passed = true;
  auto line = [&](const std::string& text, bool failed) {
    inputs->gates.push_back(o.gate_prefix + text);
    if (failed) ReportError(hooks, o.gate_prefix + text);
  };
  for (const Gate& g : o.gates) {
    const GateOutcome outcome = EvaluateGate(g, [&](const GateMetric& m) {
      return SummaryValue(m.reference ? o.reference_summary : result.summary, m.descriptor, m.field);
    });
    line(outcome.message, !outcome.passed);
    passed &= outcome.passed;
  }
  if (o.floors) {
    const FloorOutcome outcome = CheckFloors(result, *o.floors);
    for (const std::string& f : outcome.failures) line(f, true);
    line(outcome.message, !outcome.passed);
    passed &= outcome.passed;
  }
  return passed;
}

}  // namespace

ReportOutcome FinishReport(const std::string& out, const DatasetEval& result, ReportInputs* inputs,
                           const ReportOptions& o, const RunHooks& hooks) {
  for (const ScanEval& s : result.scans)
    if (!s.figures.empty()) inputs->figures.per_scan[s.entry.name] = s.figures;
  if (o.charts && o.figures.charts && !result.scans.empty()) {
    std::error_code ec;
    const std::string fig_dir = (fs::path(out) / "figures").string();
    fs::create_directories(fig_dir, ec);
    inputs->figures.global = o.figures.charts(fig_dir, result);
  }
  ReportOutcome outcome;
  // Complete or failed (issue 23 item 3): every scan not scored is named; with --allow-missing
  // the report is written with partial means and every gate fails.
  const std::vector<std::string> missing = MissingScores(result);
  outcome.incomplete = !missing.empty();
  for (const std::string& m : missing) ReportError(hooks, o.gate_prefix + m);
  if (result.interrupted) {
    if (!o.gates.empty()) inputs->gates.push_back("gates not evaluated: the run was interrupted");
  } else if (!missing.empty()) {
    for (const std::string& line : PartialGateFailures(o.gates, o.floors.has_value(), missing.size())) {
      inputs->gates.push_back(o.gate_prefix + line);
      ReportError(hooks, o.gate_prefix + line);
      outcome.passed = false;
    }
  } else {
    outcome.passed = CheckGatesAndFloors(result, o, inputs, hooks);
  }
  WriteReport(out, result, *inputs);
  if (hooks.report) hooks.report(out, result, *inputs);
  return outcome;
}

// --- evaluation ---

namespace {

// The report inputs and the results-log fingerprint of one dataset's run.
ReportInputs RunReportInputs(const Dataset& set, const EvalOptions& options, const Thresholds& th,
                             const RunOptions& o, std::size_t datasets, json* fingerprint) {
  ReportInputs inputs;
  inputs.command_line = o.command;
  inputs.thresholds = th.choices;
  inputs.tuning_split = o.tuning_split;
  inputs.tuning_scans = th.tuning_scans;
  inputs.sweep_csv = th.sweep_csv.empty() ? "" : (datasets == 1 ? th.sweep_csv : "../" + th.sweep_csv);
  inputs.machine = DetectMachine();
  inputs.jobs = o.jobs;
  inputs.threads_per_run = o.threads_per_run;
  json run_options = json::object();
  for (const std::string& d : options.descriptors) {
    // Without "threads": results do not depend on it (the machine section tells the threads).
    run_options[d] = OptionsJsonWithoutThreads(OptionsFor(d, set, nullptr, options));
    inputs.options[d] = run_options[d];
  }
  *fingerprint = {{"format", 1},
                  {"build", o.build},
                  {"descriptors", options.descriptors},
                  {"options", run_options},
                  {"thresholds", ChoicesJson(th.choices)},
                  {"labels", {{"field", options.labels.field},
                              {"png_min_height", options.labels.png_min_height},
                              {"png_max_height", options.labels.png_max_height}}},
                  {"use_dataset_up", options.use_dataset_up},
                  {"use_dataset_label_field", options.use_dataset_label_field},
                  {"dataset", Absolute(set.root)},
                  {"dataset_manifest", set.manifest_json},
                  {"figures", o.figure_names}};
  return inputs;
}

// Per-scan figures into OUT/figures through the caller's writer (a failed figure is a warning).
void ScheduleFigures(const std::string& out, const RunOptions& o, EvalOptions* run) {
  if (o.figure_names.empty() || !o.figures.scan) return;
  std::error_code ec;
  const std::string fig_dir = (fs::path(out) / "figures").string();
  fs::create_directories(fig_dir, ec);
  const auto writer = o.figures.scan;
  run->figures = [fig_dir, writer](const DatasetScan& entry, const Scan& scan, const std::string& d,
                                   const PerceptionResult& result, const Labels& labels) {
    try {
      return writer(fig_dir, entry, scan, d, result, labels);
    } catch (const std::exception& e) {
      log::Warning(entry.name + " / " + d + ": figure failed: " + e.what());
    }
    return std::vector<std::string>{};
  };
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// Every finished scan of this run (those it ran and those from its log), in dataset order.
DatasetEval FinishedInOrder(const Dataset& set, const std::vector<DatasetScan>& mine, const DatasetEval& ran,
                            const std::map<std::string, ScanEval>& finished) {
  DatasetEval result;
  result.dataset = set;
  result.descriptors = ran.descriptors;
  result.interrupted = ran.interrupted;
  std::map<std::string, const ScanEval*> by_name;
  for (const ScanEval& s : ran.scans) by_name[s.entry.name] = &s;
  for (const auto& [name, s] : finished) by_name[name] = &s;
  for (const DatasetScan& e : mine)
    if (by_name.count(e.name)) result.scans.push_back(*by_name.at(e.name));
  result.summary = Summarize(result.scans, result.descriptors);
  return result;
}

struct DatasetOutcome {
  RunStatus status = RunStatus::kOk;  // kOk, kGateFailed, kUsage, kInterrupted
  bool incomplete = false;
};

// One dataset of EvaluateRun.
DatasetOutcome EvaluateRunDataset(const Dataset& set, const EvalOptions& options, const Thresholds& th,
                                  const RunOptions& o, std::size_t datasets, const RunHooks& hooks) {
  const std::string out = DatasetOutputFolder(o.outdir, set, datasets);
  std::error_code ec;
  fs::create_directories(out, ec);
  json fingerprint;
  ReportInputs inputs = RunReportInputs(set, options, th, o, datasets, &fingerprint);
  // This run's scans (a shard's, or all) and those its log already holds (--resume).
  const std::vector<DatasetScan> mine = ScansOfShard(set.scans, o.shard);
  const std::string log_path = ResultsLogPath(out, o.shard);
  LogStart start;
  if (!ResumeLog(log_path, fingerprint, o.shard, mine, out, o.resume, &start, hooks)) return {RunStatus::kUsage};
  const std::map<std::string, ScanEval>& finished = start.finished;
  Dataset todo = set;
  todo.scans = Todo(mine, start);
  json header = LogHeader(fingerprint, o.shard, set.root, options.descriptors, mine.size(), finished.size());
  header["report"] = ReportInputsJson(inputs, o.gate_texts, o.reference, o.charts);
  header["machine"] = MachineJson(inputs.machine);
  ResultsLogWriter writer(log_path, header, start.keep_bytes);
  EvalOptions run = options;
  run.pcl_way_only = FirstScanNames(set, o.pcl_way_scans);  // of the whole dataset, not the shard
  run.should_stop = hooks.should_stop;
  run.on_scan_done = [&](std::size_t done, std::size_t, const ScanEval& s) {
    writer.Append(ScanEvalToJson(s, out));
    if (hooks.progress) hooks.progress("", finished.size() + done, mine.size(), s);
  };
  ScheduleFigures(out, o, &run);
  log::Info("evaluating " + set.root + " (" + std::to_string(todo.scans.size()) + " scans" +
            (o.shard.whole() ? "" : " of shard " + o.shard.Label()) +
            (finished.empty() ? "" : ", " + std::to_string(finished.size()) + " already done") + ", " +
            Join(options.descriptors) + ")");
  const DatasetEval ran = EvaluateDataset(todo, run);
  if (!ran.interrupted) writer.Append(DoneLine(mine.size()));

  const DatasetEval result = FinishedInOrder(set, mine, ran, finished);
  DatasetOutcome outcome;
  if (!o.shard.whole()) {
    if (hooks.shard_done)
      hooks.shard_done({false, o.shard.Label(), set.root, result.scans.size(), mine.size(), finished.size(), log_path,
                        ran.interrupted});
  } else {
    if (ran.interrupted)
      inputs.notes.push_back("Interrupted (" + StopName(hooks) + "): " + std::to_string(result.scans.size()) +
                             " of " + std::to_string(mine.size()) +
                             " scans finished; this report covers those only. The same command with "
                             "--resume evaluates the rest.");
    if (!finished.empty())
      inputs.notes.push_back("Resumed: " + std::to_string(finished.size()) + " scan(s) came from " + log_path +
                             " of an earlier run.");
    const ReportOutcome report = FinishReport(
        out, result, &inputs,
        {o.gates, o.reference_summary, o.floors, datasets > 1 ? set.name + ": " : std::string(), o.charts, o.figures},
        hooks);
    if (!report.passed) outcome.status = RunStatus::kGateFailed;
    outcome.incomplete = report.incomplete;
  }
  if (ran.interrupted) {
    ReportError(hooks, StopName(hooks) + ": stopped after " + std::to_string(result.scans.size()) + " of " +
                     std::to_string(mine.size()) + " scans; every finished scan is in " + log_path +
                     "; the same command with --resume continues");
    outcome.status = RunStatus::kInterrupted;
  }
  return outcome;
}

}  // namespace

RunStatus EvaluateRun(const std::vector<Dataset>& sets, const EvalOptions& options, const Thresholds& th,
                      const RunOptions& o, const RunHooks& hooks) {
  EvalOptions with_thresholds = options;
  for (const auto& [d, c] : th.choices) with_thresholds.thresholds[d] = c.thresholds;
  bool all_passed = true, any_incomplete = false;
  for (const Dataset& set : sets) {
    const DatasetOutcome outcome = EvaluateRunDataset(set, with_thresholds, th, o, sets.size(), hooks);
    if (outcome.status == RunStatus::kUsage || outcome.status == RunStatus::kInterrupted) return outcome.status;
    all_passed &= outcome.status != RunStatus::kGateFailed;
    any_incomplete |= outcome.incomplete;
  }
  if (any_incomplete && !o.allow_missing) {
    ReportError(hooks, "incomplete evaluation: the scans above were not scored (the report marks its means partial); "
                 "fix them, or pass --allow-missing");
    return RunStatus::kIncomplete;
  }
  return all_passed ? RunStatus::kOk : RunStatus::kGateFailed;
}

// --- merge ---

namespace {

// The report inputs a shard log's header recorded (its "report" object).
ReportInputs MergedReportInputs(const MergedRun& merged, const std::string& outdir) {
  const json& r = merged.header.at("report");
  ReportInputs inputs;
  inputs.command_line = r.at("command").get<std::string>();
  inputs.options = r.at("options");
  inputs.thresholds = ChoicesFromJson(r.at("thresholds"));
  inputs.tuning_split = r.at("tuning_split").get<std::string>();
  inputs.tuning_scans = r.at("tuning_scans").get<int>();
  inputs.sweep_csv = r.at("sweep_csv").get<std::string>();
  inputs.jobs = r.at("jobs").get<int>();
  inputs.threads_per_run = r.at("threads_per_run").get<int>();
  inputs.machine = DetectMachine();
  inputs.notes.push_back("Merged by `ironkit eval --merge " + outdir + "` from " +
                         std::to_string(merged.shard_files.size()) +
                         " shard logs (shards/*.jsonl); the command is shard 1's.");
  return inputs;
}

// The output folders to merge: outdir when it has shards/, else its subfolders that have.
std::vector<std::string> MergeFolders(const std::string& outdir) {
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
  return dirs;
}

}  // namespace

MergeRun Merge(const MergeOptions& o, const RunHooks& hooks) {
  const std::vector<std::string> dirs = MergeFolders(o.outdir);
  bool all_passed = true, any_incomplete = false;
  for (const std::string& dir : dirs) {
    MergedRun merged;
    try {
      merged = MergeShardLogs(dir);
    } catch (const ::ironkit::Error& e) {
      return {RunStatus::kError, e.what()};
    }
    const json& r = merged.header.at("report");
    ReportInputs inputs = MergedReportInputs(merged, o.outdir);
    std::vector<std::string> run_gates = o.gates;
    std::string run_reference = o.reference;
    if (run_gates.empty()) {
      run_gates = r.at("gates").get<std::vector<std::string>>();
      if (run_reference.empty()) run_reference = r.at("reference").get<std::string>();
    }
    ReportOptions report;
    if (!run_reference.empty()) report.reference_summary = ReadSummary(run_reference);
    try {
      report.gates = ParseGates(run_gates);
    } catch (const ::ironkit::Error& e) {
      return {RunStatus::kUsage, e.what()};
    }
    report.floors = o.floors;
    report.gate_prefix = dirs.size() > 1 ? merged.eval.dataset.name + ": " : "";
    report.charts = r.at("charts").get<bool>();
    report.figures = o.figures;
    const ReportOutcome outcome = FinishReport(dir, merged.eval, &inputs, report, hooks);
    all_passed &= outcome.passed;
    any_incomplete |= outcome.incomplete;
  }
  if (any_incomplete && !o.allow_missing) return {RunStatus::kIncomplete, ""};
  return {all_passed ? RunStatus::kOk : RunStatus::kGateFailed, ""};
}

}  // namespace ironkit::eval
