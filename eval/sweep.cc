#include "eval/sweep.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "perception/region.h"

namespace ironkit::eval {

void SweepOptions::Check() const {
  IRONKIT_CHECK_OPTION(step > 0 && step <= 0.5, "SweepOptions.step", step, "in (0, 0.5]");
  IRONKIT_CHECK_OPTION(lower_max >= lower_min, "SweepOptions.lower_max", lower_max,
                       ">= lower_min");
  IRONKIT_CHECK_OPTION(upper_max > lower_min, "SweepOptions.upper_max", upper_max,
                       "> lower_min");
}

std::vector<ThresholdPair> SweepGrid(const SweepOptions& options) {
  options.Check();
  std::vector<ThresholdPair> grid;
  // Integer steps so that 0.05 * k prints and compares exactly as typed.
  const long lo0 = std::lround(options.lower_min / options.step);
  const long lo1 = std::lround(options.lower_max / options.step);
  const long hi1 = std::lround(options.upper_max / options.step);
  for (long lo = lo0; lo <= lo1; ++lo)
    for (long hi = lo + 1; hi <= hi1; ++hi)
      grid.push_back({lo * options.step, hi * options.step});
  return grid;
}

std::vector<Scores> SweepScan(const Scan& scan, const PerceptionResult& result,
                              const std::vector<std::uint8_t>& labels,
                              const std::vector<ThresholdPair>& grid,
                              const RegionOptions& region) {
  std::vector<Scores> out;
  out.reserve(grid.size());
  const bool has_image = !result.normalized_image.empty() && !result.inner_mask.empty() &&
                         result.garment_pixel.size() == result.garment.size();
  const std::vector<std::uint8_t> nothing(labels.size(), 0);
  if (!has_image) {
    const Scores s = ScoreMasks(nothing, labels);
    out.assign(grid.size(), s);
    return out;
  }
  // Per pair only the garment's vertices can change (issue 25: scoring whole-scan masks per pair
  // was a tenth of the main command): each garment point's input vertex, checked once by
  // GarmentInputMask, then per pair the flagged vertices counted once each (stamp = pair).
  const std::vector<std::uint8_t> garment_mask = GarmentInputMask(scan, result);
  IRONKIT_CHECK(garment_mask.size() == labels.size(), "SweepScan: the scan has ", garment_mask.size(),
                " input vertices but the labels have ", labels.size());
  std::vector<std::uint32_t> vertex_of(result.garment.size());
  for (std::size_t g = 0; g < result.garment.size(); ++g) vertex_of[g] = scan.input_index[result.garment[g]];
  std::size_t labelled = 0;
  for (std::uint8_t l : labels) labelled += l != 0;
  std::vector<std::uint32_t> counted_in_pair(labels.size(), 0);
  std::uint32_t pair = 0;
  // The relief gate at the run's own noise-adapted level (RegionOptions::noise_factor).
  RegionOptions run_region = region;
  if (region.min_blob_relief > 0 && result.effective_min_blob_relief > 0)
    run_region.min_blob_relief = result.effective_min_blob_relief;
  for (const ThresholdPair& t : grid) {
    // The pipeline's own region stage (perception/region.h WrinkleRegion), relief gate included.
    const cv::Mat rgn = WrinkleRegion(result.normalized_image, result.inner_mask, t.lower, t.upper,
                                      result.relief_image, result.grid.pixel_size, run_region, nullptr,
                                      result.fold_crests);
    const std::uint8_t* px = rgn.ptr<std::uint8_t>(0);  // continuous (freshly allocated)
    ++pair;
    std::size_t detected = 0, intersection = 0;
    for (std::size_t g = 0; g < result.garment.size(); ++g) {
      const std::int32_t p = result.garment_pixel[g];
      if (p < 0 || p >= static_cast<std::int32_t>(rgn.total()) || !px[p]) continue;
      const std::uint32_t v = vertex_of[g];
      if (counted_in_pair[v] == pair) continue;
      counted_in_pair[v] = pair;
      ++detected;
      intersection += labels[v] != 0;
    }
    out.push_back(ScoresFromCounts(detected, labelled, intersection));
  }
  return out;
}

std::vector<SweepRow> AggregateSweep(const std::vector<ThresholdPair>& grid,
                                     const std::vector<std::vector<Scores>>& per_scan) {
  std::vector<SweepRow> rows(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    rows[k].thresholds = grid[k];
    double sum = 0.0;
    for (const std::vector<Scores>& scan : per_scan) {
      IRONKIT_CHECK(scan.size() == grid.size(), "AggregateSweep: a scan has ", scan.size(),
                    " scores for ", grid.size(), " threshold pairs");
      IRONKIT_CHECK(scan[k].jsi.has_value(), "AggregateSweep: a scan has no JSI for pair ", k,
                    ": every pair must be scored on the same scans");
      sum += *scan[k].jsi;
      ++rows[k].scored_scans;
    }
    if (rows[k].scored_scans > 0) rows[k].mean_jsi = sum / rows[k].scored_scans;
  }
  return rows;
}

std::optional<SweepRow> BestThresholds(const std::vector<SweepRow>& rows) {
  std::optional<SweepRow> best;
  for (const SweepRow& row : rows)
    if (row.mean_jsi && (!best || *row.mean_jsi > *best->mean_jsi)) best = row;
  return best;
}

}  // namespace ironkit::eval
