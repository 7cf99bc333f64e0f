#include "eval/thresholds.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>

#include "core/check.h"
#include "core/log.h"
#include "eval/dataset.h"
#include "eval/policy.h"
#include "perception/detectors.h"
#include "perception/options_json.h"

namespace ironkit::eval {
namespace fs = std::filesystem;

nlohmann::json ChoicesJson(const std::map<std::string, ThresholdChoice>& choices) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [d, c] : choices)
    j[d] = {{"lower", c.thresholds.lower}, {"upper", c.thresholds.upper}, {"source", c.source}};
  return j;
}

std::map<std::string, ThresholdChoice> ChoicesFromJson(const nlohmann::json& j) {
  std::map<std::string, ThresholdChoice> out;
  for (auto it = j.begin(); it != j.end(); ++it)
    out[it.key()] = {{it.value().at("lower").get<double>(), it.value().at("upper").get<double>()},
                     it.value().at("source").get<std::string>()};
  return out;
}

nlohmann::json MachineJson(const MachineInfo& m) {
  return {{"cpu", m.cpu_model}, {"cores", m.cores}, {"os", m.os}};
}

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

nlohmann::json TuningFingerprint(const EvalOptions& options, const std::string& tune, double sweep_step,
                                 const nlohmann::json& build) {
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

Thresholds RegisteredThresholds(const EvalOptions& options, const std::string& tune) {
  Thresholds th;
  for (const std::string& d : options.descriptors) {
    const PerceptionOptions& p = options.perception_for.at(d);
    const DetectorInfo* info = FindDetector(DetectorOfRun(d));
    const bool changed =
        p.region.lower_threshold != info->lower_threshold || p.region.upper_threshold != info->upper_threshold;
    th.choices[d] = {{p.region.lower_threshold, p.region.upper_threshold},
                     changed ? std::string("--config/--set")
                             : info->thresholds_source + (d == kPaperRun       ? " (paper preset)"
                                                          : d == kWildTunedRun ? " (not tuned: no tuning split)"
                                                                               : "")};
  }
  th.tuning_split = tune;
  return th;
}

namespace {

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
          {"machine", MachineJson(DetectMachine())},
          {"created_utc", UtcNow()}};
}

// @throws FileError (its own messages: a thresholds file that is not one JSON object).
nlohmann::json ReadJsonObject(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw FileError(path, "is a directory, not a JSON file");
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) throw FileError(path, "not a JSON object");
  return j;
}

}  // namespace

Thresholds ReadThresholdsFile(const std::string& path, nlohmann::json* fingerprint) {
  const nlohmann::json j = ReadJsonObject(path);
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
                                std::to_string(choice.thresholds.lower) + ", upper " +
                                std::to_string(choice.thresholds.upper));
  return t;
}

void WriteThresholdsFile(const std::string& path, const Thresholds& th, const nlohmann::json& fingerprint,
                         const std::string& command) {
  WriteTextFile(path, ThresholdsFileJson(th, fingerprint, command)
                          .dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

void ChooseFromSweeps(const std::vector<ScanEval>& scans, const std::vector<std::string>& descriptors,
                      const std::vector<ThresholdPair>& grid, const std::string& tune, const std::string& outdir,
                      Thresholds* th) {
  std::map<std::string, std::vector<SweepRow>> rows;
  std::map<std::string, std::vector<std::vector<Scores>>> per_scan;
  std::vector<std::string> names;
  std::set<std::string> not_a_band;
  for (const ScanEval& s : scans) {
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
    rows[d] = AggregateSweep(grid, per_scan[d]);
    const std::optional<SweepRow> best = BestThresholds(rows[d]);
    if (KeepsPaperThresholds(d)) continue;  // the method under test: the paper's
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
  WriteTextFile((fs::path(outdir) / th->sweep_csv).string(), SweepCsv(grid, rows, names, per_scan));
}

}  // namespace ironkit::eval
