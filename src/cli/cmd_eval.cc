// ironkit eval: the command line of the evaluation. It parses and checks the options, prints
// progress and summaries, and calls the orchestration in eval/run.h (thresholds, shards, resume,
// merge, gates), which writes results.json/csv, report.md/html and the logs.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/eval_slurm.h"
#include "cli/eval_support.h"
#include "cli/perceive_output.h"
#include "cli/scan_input.h"
#include "core/check.h"
#include "core/log.h"
#include "core/threads.h"
#include "eval/policy.h"
#include "eval/run.h"
#include "perception/detectors.h"
#include "perception/presets.h"
#ifdef IRONKIT_HAVE_RENDER
#include "render/figures.h"  // CheckScanFigureNames: the names, before any work
#endif

namespace ironkit::cli {
namespace {
namespace fs = std::filesystem;

// The PCL way is timed on the first scan only by default (issue 25): on paper10 it cost 95 s of
// the main command's 153 s when timed on all 10 scans, and its speed ratio is per scan (each
// side on the same garment and the same PCL normals). `--pcl-way-scans all` times every scan.
const char* const kDefaultPclWayScans = "1";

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
  return "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] " + std::to_string(done) + "/" +
         std::to_string(total);
}

std::string Pct(const std::optional<double>& v) {
  char buf[32];
  if (!v) return "n/a";
  std::snprintf(buf, sizeof(buf), "%.2f %%", 100.0 * *v);
  return buf;
}

int ExitCode(eval::RunStatus status) {
  switch (status) {
    case eval::RunStatus::kOk: return 0;
    case eval::RunStatus::kGateFailed: return kExitGateFailed;
    case eval::RunStatus::kIncomplete:
    case eval::RunStatus::kError: return 1;
    case eval::RunStatus::kUsage: return 2;
    case eval::RunStatus::kInterrupted: return StopSignals::ExitCode();
  }
  return 1;
}

// Every option of the command line.
struct EvalArgs {
  std::vector<std::string> datasets, gates, settings;
  std::string outdir, descriptors = "wild,rsd", config, label_field = "label", tune, reference, floors_file, up,
                      figures = "labels,wild2d", shard, thresholds_file, merge_dir, watch_dir, tune_merge_dir,
                      pcl_way_scans = kDefaultPclWayScans;
  bool no_tune = false, quiet = false, progress = false, no_figures = false, resume = false, tune_only = false,
       slurm = false, allow_missing = false;
  int jobs = 1, threads = 0;
  double sweep_step = 0.05;
  SlurmOptions slurm_options;
  DepthFrameOptions frame;
};

// The summary of a written report (stdout).
void PrintReport(const std::string& out, const eval::DatasetEval& result, const eval::ReportInputs& inputs) {
  std::printf("%s (role: %s): %zu scans -> %s%s\n", result.dataset.root.c_str(),
              eval::DatasetRoleLine(result.dataset).c_str(), result.scans.size(), out.c_str(),
              result.interrupted ? " (interrupted: report of the finished scans)" : "");
  for (const std::string& d : result.descriptors) {
    const eval::DescriptorSummary& s = result.summary.at(d);
    std::printf("  %-18s mean JSI %-9s (n=%d of %d%s)  F1 %s (n=%d)  precision %s (n=%d)  "
                "recall %s (n=%d)  detector time %s s (n=%d)\n",
                d.c_str(), Pct(s.mean_jsi).c_str(), s.scored_scans, s.expected_scans, s.partial() ? ", PARTIAL" : "",
                Pct(s.mean_f1).c_str(), s.f1_scans, Pct(s.mean_precision).c_str(), s.precision_scans,
                Pct(s.mean_recall).c_str(), s.recall_scans,
                s.mean_descriptor_time_s ? std::to_string(*s.mean_descriptor_time_s).c_str() : "n/a", s.time_scans);
  }
  const eval::GarmentSummary g = eval::SummarizeGarment(result.scans);
  if (g.mean_iou) std::printf("  garment IoU        mean %s  (n=%d of %d)\n", Pct(g.mean_iou).c_str(), g.scans, g.evaluated);
  for (const eval::ScanEval& s : result.scans)
    if (s.status != "ok") std::printf("  %s: %s %s\n", s.entry.name.c_str(), s.status.c_str(), s.message.c_str());
  for (const std::string& line : inputs.gates) std::printf("  %s\n", line.c_str());
}

void PrintThresholds(const std::string& path, const eval::Thresholds& th) {
  std::printf("thresholds -> %s\n", path.c_str());
  for (const auto& [d, c] : th.choices)
    std::printf("  %-18s %.2f .. %.2f  (%s)\n", d.c_str(), c.thresholds.lower, c.thresholds.upper, c.source.c_str());
}

// Errors to stderr with `prefix`, progress bars, and (unless quiet) the summaries on stdout.
eval::RunHooks Hooks(const std::string& prefix, bool quiet, const std::string& outdir) {
  eval::RunHooks hooks;
  hooks.error = [prefix](const std::string& line) { std::fprintf(stderr, "%s%s\n", prefix.c_str(), line.c_str()); };
  hooks.progress = [](const std::string& phase, std::size_t done, std::size_t total, const eval::ScanEval& s) {
    std::string line = "[eval] " + (phase.empty() ? "" : phase + " ") + Bar(done, total) + " " + s.entry.name + " " + s.status;
    if (phase.empty())
      for (const auto& [d, e] : s.descriptors) line += " " + d + "=" + Pct(e.scores.jsi);
    log::Progress(line);
  };
  hooks.should_stop = &StopSignals::Stopped;
  hooks.stop_name = &StopSignals::Name;
  if (quiet) return hooks;
  hooks.report = &PrintReport;
  hooks.shard_done = [outdir](const eval::ShardDone& s) {
    if (s.tuning)
      std::printf("tuning shard %s: %zu scans (%zu from the log) -> %s; then `ironkit eval --tune-merge %s`\n",
                  s.shard.c_str(), s.scans, s.resumed, s.log_path.c_str(), outdir.c_str());
    else
      std::printf("shard %s of %s: %zu of %zu scans done (%zu from the log) -> %s%s\n", s.shard.c_str(),
                  s.dataset_root.c_str(), s.done, s.scans, s.resumed, s.log_path.c_str(),
                  s.interrupted ? " (interrupted: rerun with --resume)" : "");
  };
  return hooks;
}

const char* const kHelp =
    "Evaluate wrinkle detectors on labelled datasets (paper Table I: JSI against hand labels and\n"
    "descriptor time). A dataset is a folder of *.ply/*.pcd scans with per-vertex labels (see\n"
    "datasets/README.md). Writes OUTDIR/results.json, results.csv, report.md, report.html,\n"
    "results.jsonl (one line per finished scan, appended as each finishes: --resume continues\n"
    "from it), thresholds.json and, with a tuning split, threshold_sweep.csv. One tuning\n"
    "protocol: every run with a band (the baselines and wild_tuned) takes the best pair of the\n"
    "tuning split, never of the evaluated scans; wild and paper keep the paper's thresholds\n"
    "(%s). Complete or failed: a scan some detector could not score is named\n"
    "and the exit is 1 (with --allow-missing: partial means, every gate fails). SIGINT/SIGTERM: the scans in flight finish,\n"
    "the report of the finished scans is written, exit 128+signal (a second signal abandons\n"
    "the scans in flight). Shards: --tune-only once (or --tune-only --shard I/N per tuning\n"
    "shard, then --tune-merge OUT), then --shard I/N --thresholds FILE per shard (a scan's\n"
    "shard is a hash of its name), then --merge OUT; --slurm submits all that as Slurm jobs.\n"
    "Exit: 0 ok, 1 error or a scan not scored, 2 usage, 3 a --require gate failed, 130/143 stopped.";

std::string Help() {
  std::string help = kHelp;
  return help.replace(help.find("%s"), 2, eval::PaperBandText());
}

void AddEvalOptions(CLI::App& app, EvalArgs& a) {
  app.add_option("DATASET", a.datasets, "dataset folders (or single scans)");
  AddFrameOptions(app, a.frame);
  app.add_option("-o,--output", a.outdir, "output folder (one subfolder per dataset when several)");
  app.add_option("--descriptors", a.descriptors,
                 "comma-separated detectors, or 'all' (registered: " + Join(RegisteredDetectors()) +
                     "; 'paper' = WiLD with --preset paper, the paper's exact pipeline; --config and --set do not apply to it)")
      ->capture_default_str();
  app.add_option("--config", a.config, "perception options JSON (as `perceive --print-options`; every run but 'paper')");
  app.add_option("--set", a.settings, "override one option, e.g. --set normals.radius=0.03 (repeatable; every run but 'paper')");
  app.add_option("--up", a.up,
                 "scan-frame up axis, e.g. 0,-1,0, or auto (from each scan's largest plane); default: "
                 "dataset.json, else auto");
  app.add_option("--label-field", a.label_field, "vertex property holding the labels (any numeric type)")
      ->capture_default_str();
  app.add_option("--tune", a.tune,
                 "tuning split for the baselines' thresholds (default: a sibling folder 'tune' of "
                 "the first dataset, when it exists; refused, exit 2, when it is an evaluated dataset)");
  app.add_flag("--no-tune", a.no_tune, "no tuning split: baselines use their registered thresholds");
  app.add_option("--sweep-step", a.sweep_step, "threshold grid step of the tuning sweep")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 0.5));
  app.add_option("--require", a.gates,
                 "accuracy gate, e.g. wild.mean_jsi>=0.60, wild.mean_jsi>=1.25*rsd.mean_jsi, "
                 "wild.mean_jsi>=ref.wild.mean_jsi-0.02 (repeatable; exit 3 when one fails)");
  app.add_flag("--allow-missing", a.allow_missing,
               "finish when a scan is not scored by every detector: every mean is marked partial "
               "(n of N), no claim verdict, every --require gate and floor fails (without it: exit 1)");
  app.add_option("--reference", a.reference, "results.json whose summary the 'ref.' gate terms read");
  app.add_option("--floors", a.floors_file,
                 "committed absolute JSI floors per descriptor and per scan (e.g. "
                 "eval/floors/paper10.json); exit 3 when one is crossed or cannot be checked");
  app.add_option("-j,--jobs", a.jobs,
                 "scans evaluated in parallel (memory grows with it; default: 2, 1 with one thread: while "
                 "one scan's figures are drawn or its serial stages run, the other scan keeps the second "
                 "core busy)")
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", a.threads, "total worker threads (default: all cores), split among jobs")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--figures", a.figures,
                 "per-scan figures to render when built with the render module (comma list, e.g. "
                 "labels,wild2d)")
      ->capture_default_str();
  app.add_flag("--no-figures", a.no_figures, "no figures");
  app.add_option("--pcl-way-scans", a.pcl_way_scans,
                 "time the PCL way (PCL normals + PCL-way WiLD and PCL's RSD, for the speed claim) on the "
                 "first N scans of each dataset (its order), or 'all'; 0 = not at all. It costs 5-15 s "
                 "a paper10 scan, more than all the detectors' runs together")
      ->capture_default_str();
  app.add_flag("--resume", a.resume,
               "continue the run in OUTDIR: scans already in its results log are not redone (the "
               "options, build and thresholds must be the same; starts afresh when there is no log)");
  app.add_option("--shard", a.shard,
                 "evaluate only shard I of N (I/N, e.g. 3/8): the scans whose name hashes to I; "
                 "writes OUTDIR/shards/shard-II-of-NN.jsonl and no report (see --merge)");
  app.add_flag("--tune-only", a.tune_only,
               "only choose the thresholds (tuning split, else the registered ones) and write "
               "OUTDIR/thresholds.json with their provenance, for --thresholds. With --shard I/N: "
               "only the tuning scans whose name hashes to I, each with its threshold sweep, to "
               "OUTDIR/tune-shards/shard-II-of-NN.jsonl (see --tune-merge)");
  app.add_option("--thresholds", a.thresholds_file,
                 "use the thresholds of this file (from --tune-only) instead of tuning");
  app.add_option("--tune-merge", a.tune_merge_dir,
                 "choose the thresholds from the tuning shards of this output folder (every tuning "
                 "scan once, same options and build) exactly as one --tune-only process does: "
                 "writes OUT/thresholds.json and OUT/threshold_sweep.csv");
  app.add_option("--merge", a.merge_dir,
                 "merge the shard logs of this output folder into one report (results.json, CSV, "
                 "Markdown, HTML); the shards' gates are used unless --require is given");
  app.add_flag("--slurm", a.slurm,
               "submit the evaluation as Slurm jobs (a tuning array of --tune-array-size shards and "
               "a tune-merge job, an array of --array-size shards, a merge and a watch job that "
               "resubmits failed shards) and exit; see OUTDIR/slurm/");
  app.add_option("--array-size", a.slurm_options.array_size, "--slurm: number of shards (array tasks)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--tune-array-size", a.slurm_options.tune_array_size,
                 "--slurm: tuning shards (array tasks); 0 = --array-size, at most one per tuning "
                 "scan (without a tuning split: one --tune-only job)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  app.add_option("--partition", a.slurm_options.partition, "--slurm: partition of every job");
  app.add_option("--sbatch-arg", a.slurm_options.sbatch_args,
                 "--slurm: extra sbatch argument for every job, e.g. --sbatch-arg=--time=30 (repeatable)");
  app.add_option("--max-resubmits", a.slurm_options.max_resubmits,
                 "--slurm: rounds of resubmitting shards that did not complete")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  app.add_option("--slurm-watch", a.watch_dir, "(used by the --slurm watch job)")->group("");
  app.add_flag("-q,--quiet", a.quiet, "only errors on stderr");
  app.add_flag("--progress", a.progress, "force the progress bar on stderr even when not a terminal");
}

// Returns 2 after a usage line ("ironkit eval: problem").
int Usage(const std::string& problem) {
  std::fprintf(stderr, "ironkit eval: %s\n", problem.c_str());
  return 2;
}

// `--tune-merge OUT` and `--merge OUT`: neither takes a dataset.
int RunMergeModes(const EvalArgs& a) {
  if (!a.tune_merge_dir.empty()) {
    if (!a.datasets.empty() || a.slurm || !a.shard.empty() || a.resume || a.tune_only || !a.merge_dir.empty())
      return Usage("--tune-merge OUT takes no DATASET, --slurm, --shard, --resume, --tune-only or --merge");
    const eval::TuneMergeRun run = eval::TuneMerge(a.tune_merge_dir);
    if (!run.error.empty()) std::fprintf(stderr, "ironkit eval --tune-merge: %s\n", run.error.c_str());
    if (run.status == eval::RunStatus::kOk && !a.quiet) PrintThresholds(run.written, run.thresholds);
    return ExitCode(run.status);
  }
  if (!a.datasets.empty() || a.slurm || !a.shard.empty() || a.resume || a.tune_only)
    return Usage("--merge OUT takes no DATASET, --slurm, --shard, --resume or --tune-only");
  eval::MergeOptions o;
  o.outdir = a.merge_dir;
  o.gates = a.gates;
  o.reference = a.reference;
  if (!a.floors_file.empty()) o.floors = eval::ReadFloors(a.floors_file);
  o.allow_missing = a.allow_missing;
  o.figures = RenderFigures({});
  const eval::MergeRun run = eval::Merge(o, Hooks("ironkit eval: ", a.quiet, a.merge_dir));
  if (!run.error.empty()) std::fprintf(stderr, "ironkit eval --merge: %s\n", run.error.c_str());
  return ExitCode(run.status);
}

// Descriptors, figures, gates (with the reference and floors), read before any work.
int CheckRunArgs(const EvalArgs& a, std::vector<std::string>* descriptors, eval::RunOptions* run) {
  if (a.slurm && (!a.shard.empty() || a.tune_only)) return Usage("--slurm makes the shards itself (no --shard or --tune-only)");
  if (!a.thresholds_file.empty() && a.tune_only) return Usage("--thresholds FILE replaces tuning (no --tune-only)");
  // Figure names are checked before any work (tuning, scans) and without the renderer module.
  run->figure_names = a.no_figures ? std::vector<std::string>{} : SplitList(a.figures);
#ifdef IRONKIT_HAVE_RENDER
  try {
    render::CheckScanFigureNames(run->figure_names);
  } catch (const Error& e) {
    return Usage(std::string("--figures: ") + e.what());
  }
  run->charts = !a.no_figures;
#else
  run->figure_names.clear();
#endif
  *descriptors = a.descriptors == "all" ? eval::AllRuns() : SplitList(a.descriptors);
  if (descriptors->empty()) return Usage("--descriptors is empty");
  for (const std::string& d : *descriptors)
    if (!eval::IsKnownRun(d)) return Usage("unknown descriptor '" + d + "' (registered: " + Join(eval::AllRuns()) + ")");
  // Gates: parsed and checked before any work.
  if (!a.reference.empty()) run->reference_summary = eval::ReadSummary(a.reference);
  if (!a.floors_file.empty()) run->floors = eval::ReadFloors(a.floors_file);
  for (const std::string& g : a.gates) {
    try {
      run->gates.push_back(eval::ParseGate(g));
    } catch (const Error& e) {
      return Usage(e.what());
    }
    const std::string problem = eval::GateUsageProblem(run->gates.back(), *descriptors, !a.reference.empty());
    if (!problem.empty()) return Usage(problem);
  }
  run->gate_texts = a.gates;
  run->reference = a.reference;
  return -1;
}

// The evaluation's options per run: the detector's defaults, then --config, then --set.
int BuildEvalOptions(const EvalArgs& a, const std::vector<std::string>& descriptors, bool label_field_given,
                     eval::EvalOptions* options, int* pcl_way_scans) {
  options->descriptors = descriptors;
  options->labels.field = a.label_field;
  try {  // an option error, before any scan is read
    options->labels.Check();
  } catch (const Error& e) {
    return Usage("--label-field '" + EscapeInvalidUtf8(a.label_field, true) + "': " + e.what());
  }
  options->jobs = a.jobs;
  *pcl_way_scans = -1;
  if (a.pcl_way_scans != "all") {
    try {
      std::size_t used = 0;
      *pcl_way_scans = std::stoi(a.pcl_way_scans, &used);
      if (used != a.pcl_way_scans.size() || *pcl_way_scans < 0) throw std::invalid_argument("");
    } catch (const std::exception&) {
      return Usage("--pcl-way-scans '" + EscapeInvalidUtf8(a.pcl_way_scans, true) + "': not a count >= 0 or 'all'");
    }
  }
  options->pcl_way_times = *pcl_way_scans != 0;
  // Without --up, a config or --set plane.up: the dataset's up where it has one, else auto.
  const std::string up_default = UpComesFromDataset(a.up, a.config, a.settings) ? "auto" : a.up;
  for (const std::string& d : descriptors) {
    if (d == eval::kPaperRun) {
      // The paper's exact pipeline: the preset on ironkit's defaults, never the user's --config or
      // --set (the scan's up axis still comes from --up or dataset.json, the threads from --threads).
      const std::string paper_up = UpComesFromDataset(a.up, "", {}) ? "auto" : a.up;
      options->perception_for[d] =
          LoadPerceptionOptions("wild", "", PresetAssignments("paper"), "", paper_up, a.threads);
    } else {
      options->perception_for[d] =
          LoadPerceptionOptions(eval::DetectorOfRun(d), a.config, a.settings, "", up_default, a.threads);
    }
  }
  options->perception = options->perception_for.at(descriptors.front());
  if (!a.up.empty()) options->use_dataset_up = false;
  if (label_field_given) options->use_dataset_label_field = false;
  return -1;
}

// DATASET... -o OUT: the thresholds, then every dataset (or a shard of each).
int Evaluate(EvalArgs& a, const CLI::App& app, int argc, char** argv) {
  if (a.datasets.empty() || a.outdir.empty()) return Usage("DATASET and -o OUTDIR are required (or --merge OUT)");
  eval::RunOptions run;
  if (!a.shard.empty()) {
    try {
      run.shard = eval::ParseShard(a.shard);
    } catch (const Error& e) {
      return Usage(e.what());
    }
  }
  std::vector<std::string> descriptors;
  if (const int rc = CheckRunArgs(a, &descriptors, &run); rc >= 0) return rc;
  // Tuning split (policy in eval/policy.h: tuning on an evaluated dataset is refused, exit 2).
  const eval::TuningSplitChoice split = eval::ChooseTuningSplit({a.datasets, a.tune, a.no_tune});
  if (!split.refusal.empty()) return Usage(split.refusal);
  std::vector<eval::Dataset> sets;
  for (const std::string& path : a.datasets) {
    sets.push_back(eval::ReadDataset(path));
    for (eval::DatasetScan& s : sets.back().scans) {  // the command line's frame options win
      if (!a.frame.intrinsics.empty()) s.frame.intrinsics = a.frame.intrinsics;
      if (a.frame.depth_scale > 0) s.frame.depth_scale = a.frame.depth_scale;
    }
  }
  if (a.slurm) {
    std::vector<std::string> out_dirs;
    for (const eval::Dataset& set : sets) out_dirs.push_back(eval::DatasetOutputFolder(a.outdir, set, sets.size()));
    const int tune_shards = a.thresholds_file.empty() ? TuningShardCount(split.split, a.slurm_options) : 0;
    return SubmitEvalToSlurm(a.outdir, out_dirs, ArgsWithoutSlurm(argc, argv), !a.thresholds_file.empty(),
                             tune_shards, app.count("--threads") > 0, a.slurm_options);
  }
  eval::EvalOptions options;
  if (const int rc = BuildEvalOptions(a, descriptors, app.count("--label-field") > 0, &options, &run.pcl_way_scans);
      rc >= 0)
    return rc;
  std::error_code ec;
  fs::create_directories(a.outdir, ec);
  if (ec) throw FileError(a.outdir, "cannot create output folder: " + ec.message());
  std::string command = "ironkit";
  for (int i = 0; i < argc; ++i) command += std::string(" ") + (i == 0 ? "eval" : argv[i]);
  StopSignals stop_signals;
  const eval::RunHooks hooks = Hooks("ironkit eval: ", a.quiet, a.outdir);
  if (a.tune_only && !run.shard.whole() && split.split.empty())
    return Usage("--tune-only --shard I/N needs a tuning split (--tune DIR, or a sibling folder 'tune'); without "
                 "one --tune-only alone writes the registered thresholds");

  const eval::ThresholdsOptions to{a.outdir,     a.thresholds_file, a.tune,    a.datasets,      split.split,
                                   a.sweep_step, run.shard,         a.tune_only, a.resume, a.allow_missing,
                                   command,      eval::BuildFingerprint()};
  const eval::ThresholdsRun th = eval::ChooseThresholds(options, to, hooks);
  if (th.status != eval::RunStatus::kOk || th.tuning_shard) return ExitCode(th.status);
  if (a.tune_only && !a.quiet && !th.written.empty()) PrintThresholds(th.written, th.thresholds);
  if (a.tune_only) return 0;

  run.outdir = a.outdir;
  run.resume = a.resume;
  run.allow_missing = a.allow_missing;
  run.build = to.build;
  run.command = command;
  run.tuning_split = th.tuning_split;
  run.jobs = a.jobs;
  run.threads_per_run = std::max(1, DefaultThreads() / std::max(1, a.jobs));
  run.figures = RenderFigures(run.figure_names);
  return ExitCode(eval::EvaluateRun(sets, options, th.thresholds, run, hooks));
}

}  // namespace

int RunEval(int argc, char** argv) {
  CLI::App app{Help(), "ironkit eval"};
  EvalArgs a;
  AddEvalOptions(app, a);
  if (const int rc = ParseCommandLine(app, argc, argv, a.quiet, a.progress, &a.threads); rc >= 0) return rc;
  if (!app.count("--jobs")) a.jobs = std::min(2, DefaultThreads());
  if (!a.watch_dir.empty()) return WatchSlurmEval(a.watch_dir);
  if (!a.tune_merge_dir.empty() || !a.merge_dir.empty()) return RunMergeModes(a);
  return Evaluate(a, app, argc, argv);
}

}  // namespace ironkit::cli
