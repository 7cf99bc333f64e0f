// ironkit eval: detectors on labelled datasets -> results.json/csv, report.md/html, gates.
#include <CLI/CLI.hpp>

#include <algorithm>

#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/perceive_output.h"
#include "core/check.h"
#include "core/log.h"
#include "core/threads.h"
#include "eval/dataset.h"
#include "eval/evaluate.h"
#include "eval/gates.h"
#include "eval/report.h"
#include "eval/sweep.h"
#include "perception/detectors.h"
#include "perception/options_json.h"
#ifdef IRONKIT_HAVE_RENDER
#include "render/figures.h"
#endif

namespace ironkit::cli {
namespace {
namespace fs = std::filesystem;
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

bool SameFolder(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::equivalent(fs::path(a), fs::path(b), ec);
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

}  // namespace

int RunEval(int argc, char** argv) {
  CLI::App app{
      "Evaluate wrinkle detectors on labelled datasets (paper Table I: JSI against hand labels and\n"
      "descriptor time). A dataset is a folder of *.ply/*.pcd scans with per-vertex labels (see\n"
      "datasets/README.md). Writes OUTDIR/results.json, results.csv, report.md, report.html and,\n"
      "with a tuning split, threshold_sweep.csv. The baselines' thresholds (every descriptor but\n"
      "WiLD, which keeps the paper's 0.4/0.95) come from the tuning split, never from the\n"
      "evaluated scans. Exit: 0 ok, 1 error, 2 usage, 3 a --require gate failed.",
      "ironkit eval"};
  std::vector<std::string> datasets, gates, settings;
  std::string outdir, descriptors_arg = "wild,rsd", config, label_field = "label", tune, reference,
                      up, figures_arg = "labels,wild2d";
  bool no_tune = false, quiet = false, progress = false, no_figures = false;
  int jobs = 1, threads = 0;
  double sweep_step = 0.05;
  app.add_option("DATASET", datasets, "dataset folders (or single scans)")->required();
  app.add_option("-o,--output", outdir, "output folder (one subfolder per dataset when several)")
      ->required();
  app.add_option("--descriptors", descriptors_arg,
                 "comma-separated detectors, or 'all' (registered: " + Join(RegisteredDetectors()) +
                     ")")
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
                 "the first dataset, when it exists and differs from every evaluated dataset)");
  app.add_flag("--no-tune", no_tune, "no tuning split: baselines use their registered thresholds");
  app.add_option("--sweep-step", sweep_step, "threshold grid step of the tuning sweep")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 0.5));
  app.add_option("--require", gates,
                 "accuracy gate, e.g. wild.mean_jsi>=0.60, wild.mean_jsi>=1.25*rsd.mean_jsi, "
                 "wild.mean_jsi>=ref.wild.mean_jsi-0.02 (repeatable; exit 3 when one fails)");
  app.add_option("--reference", reference, "results.json whose summary the 'ref.' gate terms read");
  app.add_option("-j,--jobs", jobs, "scans evaluated in parallel (memory grows with it)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "total worker threads (default: all cores), split among jobs")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--figures", figures_arg,
                 "per-scan figures to render when built with the render module (comma list, e.g. "
                 "labels,wild2d)")
      ->capture_default_str();
  app.add_flag("--no-figures", no_figures, "no figures");
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force the progress bar on stderr even when not a terminal");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress, &threads); rc >= 0) return rc;

  // Descriptors.
  std::vector<std::string> descriptors =
      descriptors_arg == "all" ? RegisteredDetectors() : SplitList(descriptors_arg);
  if (descriptors.empty()) {
    std::fprintf(stderr, "ironkit eval: --descriptors is empty\n");
    return 2;
  }
  for (const std::string& d : descriptors) {
    if (!FindDetector(d)) {
      std::fprintf(stderr, "ironkit eval: unknown descriptor '%s' (registered: %s)\n", d.c_str(),
                   Join(RegisteredDetectors()).c_str());
      return 2;
    }
  }

  // Gates: parsed and checked before any work.
  std::vector<eval::Gate> parsed_gates;
  std::map<std::string, eval::DescriptorSummary> reference_summary;
  if (!reference.empty()) reference_summary = eval::ReadSummary(reference);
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

  std::vector<eval::Dataset> sets;
  for (const std::string& path : datasets) sets.push_back(eval::ReadDataset(path));

  // Options per descriptor: the detector's defaults, then --config, then --set.
  eval::EvalOptions options;
  options.descriptors = descriptors;
  options.labels.field = label_field;
  options.jobs = jobs;
  // Without --up, a config or --set plane.up: the dataset's up where it has one, else auto.
  const std::string up_default = UpComesFromDataset(up, config, settings) ? "auto" : up;
  for (const std::string& d : descriptors)
    options.perception_for[d] = LoadPerceptionOptions(d, config, settings, "", up_default, threads);
  options.perception = options.perception_for.at(descriptors.front());
  if (!up.empty()) options.use_dataset_up = false;
  if (app.count("--label-field")) options.use_dataset_label_field = false;

  // Tuning split.
  if (!no_tune && tune.empty()) {
    const fs::path sibling = fs::path(datasets.front()).lexically_normal().parent_path() / "tune";
    std::error_code ec;
    if (fs::is_directory(sibling, ec)) tune = sibling.string();
  }
  if (!tune.empty() && !no_tune) {
    for (const std::string& d : datasets) {
      if (SameFolder(d, tune)) {
        if (tune == datasets.front() || !app.count("--tune")) {
          tune.clear();  // the sibling rule never tunes on an evaluated dataset
          break;
        }
        std::fprintf(stderr, "ironkit eval: the tuning split %s is also an evaluated dataset; "
                             "thresholds must not come from the evaluated scans\n", tune.c_str());
        return 2;
      }
    }
  }
  if (no_tune) tune.clear();

  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (ec) throw FileError(outdir, "cannot create output folder: " + ec.message());

  std::map<std::string, eval::ThresholdChoice> choices;
  for (const std::string& d : descriptors) {
    const PerceptionOptions& p = options.perception_for.at(d);
    const DetectorInfo* info = FindDetector(d);
    const bool changed = p.region.lower_threshold != info->lower_threshold ||
                         p.region.upper_threshold != info->upper_threshold;
    choices[d] = {{p.region.lower_threshold, p.region.upper_threshold},
                  changed ? std::string("--config/--set") : info->thresholds_source};
  }
  std::string sweep_csv;
  int tuning_scans = 0;
  const int threads_per_run = std::max(1, DefaultThreads() / std::max(1, jobs));
  if (!tune.empty()) {
    const eval::Dataset tune_set = eval::ReadDataset(tune);
    eval::EvalOptions tune_options = options;
    eval::SweepOptions sweep;
    sweep.step = sweep_step;
    tune_options.sweep_grid = eval::SweepGrid(sweep);
    tune_options.on_scan_done = [&](std::size_t done, std::size_t total, const eval::ScanEval& s) {
      log::Progress("[eval] tuning " + Bar(done, total) + " " + s.entry.name + " " + s.status);
    };
    log::Info("tuning thresholds on " + tune + " (" + std::to_string(tune_set.scans.size()) + " scans)");
    const eval::DatasetEval tuned = eval::EvaluateDataset(tune_set, tune_options);
    std::map<std::string, std::vector<eval::SweepRow>> rows;
    std::map<std::string, std::vector<std::vector<eval::Scores>>> per_scan;
    std::vector<std::string> names;
    std::set<std::string> not_a_band;
    for (const eval::ScanEval& s : tuned.scans) {
      if (!s.evaluated) continue;
      names.push_back(s.entry.name);
      for (const std::string& d : descriptors) {
        per_scan[d].push_back(s.descriptors.at(d).sweep);
        if (!s.descriptors.at(d).sweep_reproduces_run) not_a_band.insert(d);
      }
    }
    tuning_scans = static_cast<int>(names.size());
    for (const std::string& d : descriptors) {
      if (not_a_band.count(d)) {
        // Its own region stage ignores the band (e.g. absolute heights): nothing to tune.
        per_scan.erase(d);
        choices[d].source += " (own region stage, not a band on its image: not tuned)";
        log::Info("tuning: " + d + " has its own region stage; it keeps its registered thresholds");
        continue;
      }
      rows[d] = eval::AggregateSweep(tune_options.sweep_grid, per_scan[d]);
      const std::optional<eval::SweepRow> best = eval::BestThresholds(rows[d]);
      if (d == "wild") continue;  // the method under test keeps the paper's thresholds
      if (!best) {
        log::Warning("tuning: no scored scan for " + d + "; it keeps its registered thresholds");
        continue;
      }
      char source[256];
      std::snprintf(source, sizeof(source), "tuned on %s (%d scans; best mean JSI there %.4f)",
                    tune.c_str(), tuning_scans, *best->mean_jsi);
      options.thresholds[d] = best->thresholds;
      choices[d] = {best->thresholds, source};
    }
    sweep_csv = "threshold_sweep.csv";
    eval::WriteTextFile((fs::path(outdir) / sweep_csv).string(),
                        eval::SweepCsv(tune_options.sweep_grid, rows, names, per_scan));
  }

  std::string command = "ironkit";
  for (int i = 0; i < argc; ++i) command += std::string(" ") + (i == 0 ? "eval" : argv[i]);

  bool all_passed = true;
  for (std::size_t k = 0; k < sets.size(); ++k) {
    const eval::Dataset& set = sets[k];
    const std::string out = sets.size() == 1 ? outdir : (fs::path(outdir) / set.name).string();
    fs::create_directories(out, ec);
    eval::ReportInputs inputs;
    inputs.command_line = command;
    inputs.thresholds = choices;
    inputs.tuning_split = tune;
    inputs.tuning_scans = tuning_scans;
    inputs.sweep_csv = sweep_csv.empty() ? "" : (sets.size() == 1 ? sweep_csv : "../" + sweep_csv);
    inputs.machine = eval::DetectMachine();
    inputs.jobs = jobs;
    inputs.threads_per_run = threads_per_run;
    for (const std::string& d : descriptors)
      inputs.options[d] = ToJson(eval::OptionsFor(d, set, nullptr, options));

    eval::EvalOptions run = options;
    run.on_scan_done = [&](std::size_t done, std::size_t total, const eval::ScanEval& s) {
      std::string line = "[eval] " + Bar(done, total) + " " + s.entry.name + " " + s.status;
      for (const auto& [d, e] : s.descriptors) line += " " + d + "=" + Pct(e.scores.jsi);
      log::Progress(line);
    };
#ifdef IRONKIT_HAVE_RENDER
    std::vector<std::string> figure_names = no_figures ? std::vector<std::string>{} : SplitList(figures_arg);
    for (const std::string& f : figure_names) {
      if (!render::IsScanFigure(f)) {
        std::fprintf(stderr, "ironkit eval: unknown figure '%s'\n", f.c_str());
        return 2;
      }
    }
    if (!figure_names.empty()) {
      const std::string fig_dir = (fs::path(out) / "figures").string();
      fs::create_directories(fig_dir, ec);
      run.figures = [&, fig_dir](const eval::DatasetScan& entry, const Scan& scan, const std::string& d,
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
#else
    (void)no_figures;
#endif
    log::Info("evaluating " + set.root + " (" + std::to_string(set.scans.size()) + " scans, " +
              Join(descriptors) + ")");
    const eval::DatasetEval result = eval::EvaluateDataset(set, run);
    for (const eval::ScanEval& s : result.scans)
      if (!s.figures.empty()) inputs.figures.per_scan[s.entry.name] = s.figures;
#ifdef IRONKIT_HAVE_RENDER
    if (!no_figures && !result.scans.empty()) {
      // Table I as charts: per-experiment JSI and descriptor time, one bar group per scan.
      const std::string fig_dir = (fs::path(out) / "figures").string();
      fs::create_directories(fig_dir, ec);
      render::BarChart jsi{"Table I: JSI per experiment", "experiment", "JSI (%)", {}, {}};
      render::BarChart time{"Table I: descriptor time per experiment", "experiment", "normals + descriptor (s)", {}, {}};
      for (std::size_t i = 0; i < result.scans.size(); ++i) {
        jsi.categories.push_back("#" + std::to_string(i + 1));
        time.categories.push_back("#" + std::to_string(i + 1));
      }
      for (const std::string& d : descriptors) {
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
        inputs.figures.global = {jsi_png, time_png};
      } catch (const std::exception& e) {
        log::Warning(std::string("charts failed: ") + e.what());
      }
    }
#endif

    // Gates.
    for (const eval::Gate& g : parsed_gates) {
      const eval::GateOutcome o = eval::EvaluateGate(g, [&](const eval::GateMetric& m) {
        return eval::SummaryValue(m.reference ? reference_summary : result.summary, m.descriptor, m.field);
      });
      inputs.gates.push_back((sets.size() > 1 ? set.name + ": " : std::string()) + o.message);
      if (!o.passed) {
        all_passed = false;
        std::fprintf(stderr, "ironkit eval: %s%s\n", sets.size() > 1 ? (set.name + ": ").c_str() : "",
                     o.message.c_str());
      }
    }
    eval::WriteReport(out, result, inputs);

    if (!quiet) {
      std::printf("%s: %zu scans -> %s\n", set.root.c_str(), result.scans.size(), out.c_str());
      for (const std::string& d : descriptors) {
        const eval::DescriptorSummary& s = result.summary.at(d);
        std::printf("  %-18s mean JSI %-9s (%d/%d scored)  mean descriptor time %s s\n", d.c_str(),
                    Pct(s.mean_jsi).c_str(), s.scored_scans, s.scans,
                    s.mean_descriptor_time_s ? std::to_string(*s.mean_descriptor_time_s).c_str() : "n/a");
      }
      for (const eval::ScanEval& s : result.scans)
        if (s.status != "ok") std::printf("  %s: %s %s\n", s.entry.name.c_str(), s.status.c_str(), s.message.c_str());
      for (const std::string& g : inputs.gates) std::printf("  %s\n", g.c_str());
    }
  }
  return all_passed ? 0 : kExitGateFailed;
}

}  // namespace ironkit::cli
