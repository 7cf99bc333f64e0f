// The region thresholds an evaluation runs with, and where they come from (issue 24 item 5: the
// orchestration of `ironkit eval` lives here, the command parses and calls). One tuning
// protocol: every run with a band takes the best pair of the tuning split's sweep (never of the
// evaluated scans); "wild" and "paper" keep the paper's. The thresholds file
// (OUT/thresholds.json, `eval --tune-only`) records them with the fingerprint of what they
// depend on, so `--thresholds FILE`, `--resume` and the shards use them only with the same.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/evaluate.h"
#include "eval/report.h"
#include "eval/sweep.h"

namespace ironkit::eval {

struct Thresholds {
  std::map<std::string, ThresholdChoice> choices;  // run -> its pair and where it came from
  std::string tuning_split;                         // "" = none
  int tuning_scans = 0;
  std::string sweep_csv;  // file name beside the thresholds file, "" when none
};

// {"wild": {"lower": .., "upper": .., "source": ".."}, ...} and back.
nlohmann::json ChoicesJson(const std::map<std::string, ThresholdChoice>& choices);
std::map<std::string, ThresholdChoice> ChoicesFromJson(const nlohmann::json& j);
// {"cpu": .., "cores": .., "os": ..}
nlohmann::json MachineJson(const MachineInfo& m);
// "2026-12-25T11:43:19Z"
std::string UtcNow();
// ToJson(p) without "threads": results do not depend on the thread count.
nlohmann::json OptionsJsonWithoutThreads(const PerceptionOptions& p);

// What the thresholds depend on (options per run, labels, build, the tuning split and sweep
// step): a thresholds file is only used by runs with the same. tune: the split, "" = none.
nlohmann::json TuningFingerprint(const EvalOptions& options, const std::string& tune, double sweep_step,
                                 const nlohmann::json& build);

// The thresholds each run's options carry (its detector's registered pair, or --config/--set's),
// with their source; tuning_split = tune.
Thresholds RegisteredThresholds(const EvalOptions& options, const std::string& tune);

// @throws FileError when it is not a thresholds file (or its pairs are not finite lower < upper).
Thresholds ReadThresholdsFile(const std::string& path, nlohmann::json* fingerprint);
// @throws FileError.
void WriteThresholdsFile(const std::string& path, const Thresholds& th, const nlohmann::json& fingerprint,
                         const std::string& command);

// The thresholds chosen from the tuning scans' sweeps (scans in tuning-split order, each with
// its sweep over `grid`): the best mean JSI per tuned run, starting from `th`'s registered
// choices; runs whose own region stage is not a band keep theirs. tune: the split as given
// (it names the source). Writes OUTDIR/threshold_sweep.csv. @throws FileError.
void ChooseFromSweeps(const std::vector<ScanEval>& scans, const std::vector<std::string>& descriptors,
                      const std::vector<ThresholdPair>& grid, const std::string& tune, const std::string& outdir,
                      Thresholds* th);

}  // namespace ironkit::eval
