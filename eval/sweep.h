// Threshold sweep: JSI over a grid of (lower, upper) thresholds from ONE perception run per
// scan and descriptor. The thresholds act on PerceptionResult::normalized_image inside
// inner_mask through the pipeline's own region stage (perception/region.h ThresholdRegion:
// lower < v < upper, blobs below RegionOptions::min_blob_area_m2 dropped), so descriptors are
// not recomputed. Detectors with their own region stage are swept on the image they show.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/scan.h"
#include "eval/metrics.h"
#include "perception/perception_options.h"
#include "perception/perception_result.h"

namespace ironkit::eval {

struct SweepOptions {
  // Grid of normalised thresholds: lower in [lower_min, lower_max], upper in
  // (lower, upper_max], both on multiples of `step`. Normalised values lie in [0, 1].
  double lower_min = 0.0;
  double lower_max = 0.95;
  double upper_max = 1.0;
  double step = 0.05;  // 20 x 20 / 2 = 210 pairs: fine enough for a band, cheap to score
  void Check() const;
};

struct ThresholdPair {
  double lower = 0.0;
  double upper = 1.0;
};

std::vector<ThresholdPair> SweepGrid(const SweepOptions& options);

// Scores of one scan for every pair of `grid` (same order). labels: per input vertex.
// A scan whose result has no normalised image (no plane/garment) scores as "nothing detected".
std::vector<Scores> SweepScan(const Scan& scan, const PerceptionResult& result,
                              const std::vector<std::uint8_t>& labels,
                              const std::vector<ThresholdPair>& grid,
                              const RegionOptions& region);

// Mean JSI per pair over scans: every pair over every scan (Scores::jsi is defined for every
// scored scan, a correct nothing on a flat scan being 1). @throws Error when a scan lacks a
// pair's JSI (pairs would be scored on different scans).
struct SweepRow {
  ThresholdPair thresholds;
  std::optional<double> mean_jsi;
  int scored_scans = 0;
};
std::vector<SweepRow> AggregateSweep(const std::vector<ThresholdPair>& grid,
                                     const std::vector<std::vector<Scores>>& per_scan);
// The pair with the highest mean JSI (ties: the first in grid order); none when no pair
// scored.
std::optional<SweepRow> BestThresholds(const std::vector<SweepRow>& rows);

}  // namespace ironkit::eval
