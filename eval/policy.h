// Evaluation policy, decided in the library (not in the command line) so it is tested once:
// which tuning split the thresholds come from, and the refusal to tune on evaluated scans.
#pragma once

#include <string>
#include <vector>

namespace ironkit::eval {

struct TuningSplitRequest {
  std::vector<std::string> evaluated;  // the dataset folders (or scans) to evaluate
  std::string tune;                    // --tune DIR; "" = the default rule
  bool no_tune = false;                // --no-tune: no tuning split, registered thresholds
};

struct TuningSplitChoice {
  std::string split;    // the tuning split to sweep on; "" = none
  std::string refusal;  // non-empty: the evaluation must not run (usage error, exit 2)
};

// The default rule: `--tune DIR` when given, else a sibling folder `tune` of the first
// evaluated dataset when it exists; none with --no-tune. Refused (never silently dropped)
// whenever the chosen split is one of the evaluated datasets, whether named with --tune or
// found by the sibling rule: thresholds must never come from the evaluated scans.
TuningSplitChoice ChooseTuningSplit(const TuningSplitRequest& request);

// Evaluation runs ("descriptors" in reports): every registered detector by its name with
// ironkit's defaults, plus "paper": WiLD with the paper preset (perception/presets.h), the
// paper's exact pipeline, reported beside ironkit's WiLD.
// "wild_tuned" (issue 23 item 1): ironkit's WiLD with its thresholds tuned on the tuning split
// by the same protocol as every baseline, beside "wild" with the paper's thresholds.
inline constexpr const char* kPaperRun = "paper";
inline constexpr const char* kWildTunedRun = "wild_tuned";
// RegisteredDetectors() with "wild_tuned" after "wild", then "paper".
std::vector<std::string> AllRuns();
bool IsKnownRun(const std::string& run);
// "wild" for "paper" and "wild_tuned"; @throws Error if unknown.
std::string DetectorOfRun(const std::string& run);
// Runs that keep the paper's thresholds 0.4 / 0.95 and are never tuned: "wild" and "paper"
// (the paper's method as published). Every other run with a band, "wild_tuned" included, is
// tuned by the one protocol (the best mean JSI on the tuning split).
bool KeepsPaperThresholds(const std::string& run);
// The run's name in reports: "WiLD (paper thresholds)", "WiLD (tuned like the baselines)",
// "WiLD, paper preset", "RSD", else the detector's name.
std::string RunDisplayName(const std::string& run);
// The paper's band as registered for "wild", e.g. "0.4 / 0.95" (for help and report texts).
std::string PaperBandText();

}  // namespace ironkit::eval
