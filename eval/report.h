// Writers of an evaluation's outputs: results.json, results.csv, report.md and a
// self-contained report.html (Table I layout of the paper: experiments as columns, JSI and
// time rows per descriptor, a mean column; the options; the machine; the paper's numbers
// beside; figures). Figures come in as PNG paths (from the render module, if built): the
// HTML embeds them as base64, the Markdown links them.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/evaluate.h"
#include "eval/sweep.h"

namespace ironkit::eval {

// The paper's Table I means (Estevez et al. 2017), shown beside the measured ones.
struct PaperNumbers {
  double mean_jsi;                // fraction (0.6443 = 64.43 %)
  double mean_descriptor_time_s;  // s, i7-4790, PCL 1.7
};
// "wild" and "rsd"; nullptr for the others.
const PaperNumbers* PaperNumbersFor(const std::string& descriptor);

struct MachineInfo {
  std::string cpu_model;  // /proc/cpuinfo "model name"
  int cores = 0;          // hardware threads
  std::string os;         // uname -sr
};
MachineInfo DetectMachine();

struct ThresholdChoice {
  ThresholdPair thresholds;
  std::string source;  // e.g. "paper III-B", "tuned on datasets/tune (5 scans, mean JSI 0.41)"
};

struct ReportFigures {
  std::map<std::string, std::vector<std::string>> per_scan;  // scan name -> PNG files
  std::vector<std::string> global;                            // chart PNG files
};

struct ReportInputs {
  std::string command_line;
  nlohmann::json options = nlohmann::json::object();  // descriptor -> ToJson(options)
  std::map<std::string, ThresholdChoice> thresholds;  // descriptor -> what the runs used
  std::string tuning_split;  // "" when no tuning split was used
  int tuning_scans = 0;
  std::string sweep_csv;     // file name beside the report ("" when none)
  MachineInfo machine;
  int jobs = 1;
  int threads_per_run = 1;
  std::vector<std::string> gates;  // gate outcome lines
  // Lines about the run itself, shown under the command (e.g. "interrupted: 4 of 10 scans",
  // "merged from 8 shards").
  std::vector<std::string> notes;
  ReportFigures figures;
};

nlohmann::json ResultsJson(const DatasetEval& eval, const ReportInputs& inputs);
std::string ResultsCsv(const DatasetEval& eval);
// Links/embeds figures relative to out_dir.
std::string ReportMarkdown(const DatasetEval& eval, const ReportInputs& inputs,
                           const std::string& out_dir);
std::string ReportHtml(const DatasetEval& eval, const ReportInputs& inputs);

// Writes results.json, results.csv, report.md and report.html into out_dir (created).
// @throws FileError when a file cannot be written.
void WriteReport(const std::string& out_dir, const DatasetEval& eval, const ReportInputs& inputs);

// Threshold sweep table: one row per (descriptor, lower, upper) with the mean JSI over the
// tuning scans and one JSI column per scan. per_scan[descriptor][scan][pair].
std::string SweepCsv(const std::vector<ThresholdPair>& grid,
                     const std::map<std::string, std::vector<SweepRow>>& rows,
                     const std::vector<std::string>& scan_names,
                     const std::map<std::string, std::vector<std::vector<Scores>>>& per_scan);

// The "summary" object of a results.json (for --reference gates).
// @throws FileError when unreadable or without a summary.
std::map<std::string, DescriptorSummary> ReadSummary(const std::string& results_json);

// Text file helper: @throws FileError.
void WriteTextFile(const std::string& path, const std::string& text);

}  // namespace ironkit::eval
