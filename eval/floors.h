// Committed absolute accuracy floors (issue 12 item 3): per descriptor, a floor on the mean
// JSI and one per scan, in a JSON file that no set-up command writes (eval/floors/*.json),
// changed only by a deliberate commit that says why. Unlike `--reference` gates, the code's
// own output can never move them: a regression that lands with a regenerated report still
// fails here.
//
// File format:
//   {"why": "...", "date": "2026-12-21", "dataset": "datasets/paper10", "margin_per_scan": 0.05, ...,
//    "descriptors": {"wild": {"mean_jsi": 0.33, "scans": {"paper10_00": 0.30, ...}}, ...}}
// Every value is a JSI fraction in [0, 1]. Keys other than "descriptors" are documentation.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "eval/evaluate.h"

namespace ironkit::eval {

struct DescriptorFloors {
  std::optional<double> mean_jsi;
  std::map<std::string, double> scans;  // scan name -> floor on its JSI
};

struct Floors {
  std::string source;  // the file
  std::string why;     // its "why" field
  std::string date;    // its "date" field: when the floors were set (pre-registered), "" if none
  std::map<std::string, DescriptorFloors> descriptors;
};

// @throws FileError when missing, malformed, without a "why", or with a floor outside [0, 1].
Floors ReadFloors(const std::string& path);

struct FloorOutcome {
  bool passed = true;
  int checked = 0;                    // floors compared
  std::vector<std::string> failures;  // one line per crossed or uncheckable floor
  std::string message;                // one summary line
};

// Compares an evaluation with the floors. A floor fails when the measured JSI is below it,
// and also when it cannot be checked: the descriptor was not evaluated, the scan is missing
// from the evaluation, or its JSI is undefined (a dropped scan must not pass silently).
FloorOutcome CheckFloors(const DatasetEval& eval, const Floors& floors);

}  // namespace ironkit::eval
