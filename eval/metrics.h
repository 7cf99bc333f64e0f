// Scoring a detected wrinkle region against per-vertex ground truth (paper eq. 9, JSI).
// Everything is counted over the INPUT vertices of the scan file: A = vertices whose pixel is
// in the wrinkle region (all blobs), B = labelled vertices. Vertices dropped by the reader
// (non-finite) or not on the garment are never in A; they are in B when labelled.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/scan.h"
#include "perception/perception_result.h"

namespace ironkit::eval {

struct Scores {
  std::size_t detected = 0;      // |A|
  std::size_t labelled = 0;      // |B|
  std::size_t intersection = 0;  // |A n B|
  std::size_t union_size = 0;    // |A u B|
  // The scan's score (issue 23 item 4: ONE definition, used by the sweep, the summaries, the
  // floors and the reports): |A n B| / |A u B|, and 1 when A and B are both empty: nothing
  // detected on a scan labelled flat is a correct answer, a success, not an absence. So every
  // scored scan has a JSI and every threshold pair of a sweep is scored on the same scans.
  std::optional<double> jsi;
  bool correct_nothing = false;  // A and B both empty (the JSI of 1 above)
  // |A n B| / |A|; none when A is empty (nothing detected: no detection to be precise about).
  // Policy: the mean precision averages the scans with a detection only, and every report
  // prints that count beside it (DescriptorSummary::precision_scans).
  std::optional<double> precision;
  std::optional<double> recall;     // |A n B| / |B|; none when B is empty
  // 2|A n B| / (|A| + |B|) (= 2PR/(P+R) where both exist); a labelled scan with nothing
  // detected scores F1 = 0 and stays in the mean; 1 for a correct nothing, as the JSI.
  std::optional<double> f1;
};

// Scores two per-input-vertex masks of equal length (nonzero = in the set).
// @throws Error when the lengths differ.
Scores ScoreMasks(const std::vector<std::uint8_t>& detected,
                  const std::vector<std::uint8_t>& labelled);

// The scores of sets with these sizes (|A|, |B|, |A n B|): what ScoreMasks returns for them.
Scores ScoresFromCounts(std::size_t detected, std::size_t labelled, std::size_t intersection);

// Per input vertex: 1 when the vertex is a garment point whose pixel is in the wrinkle region
// (PerceptionResult::garment_wrinkle), mapped through Scan::input_index.
// @throws Error when the result does not belong to the scan (index out of range, sizes).
std::vector<std::uint8_t> DetectedInputMask(const Scan& scan, const PerceptionResult& result);

// Per input vertex: 1 for the result's garment points (for segmentation scores).
std::vector<std::uint8_t> GarmentInputMask(const Scan& scan, const PerceptionResult& result);

// Scores that suit hand labels (traced creases, issue 22): per labelled REGION rather than per
// vertex, with distances in the board plane, so a detection beside a hand-drawn line still
// counts and a label drawn a little wide costs nothing. Computed on the top-view grid.
struct RegionScoreOptions {
  double found_distance = 0.01;   // m: a labelled pixel is covered when a detection is this near
  double found_fraction = 0.5;    // a region is found when >= this share of its pixels is covered
  double false_distance = 0.02;   // m: detected pixels farther than this from every label are false
  void Check() const;
};

struct RegionScores {
  bool scored = false;   // false when the run had no grid (no plane): nothing could be projected
  int regions = 0;       // labelled regions
  int found = 0;         // of those, found (RegionScoreOptions)
  std::optional<double> region_recall;  // found / regions; none when there is no region
  double false_area_cm2 = 0.0;     // detected area farther than false_distance from every label
  double detected_area_cm2 = 0.0;  // all detected area
  double labelled_area_cm2 = 0.0;  // all labelled area
};

// label_ids: CV_32S, 0 = not labelled, k > 0 = region k (pixels of one id form one region even
// when they are not connected: one traced crease). With `components`, ids are ignored and the
// regions are the 8-connected components of the labelled pixels. detected: CV_8U, nonzero =
// detected. Distances are between pixel centres (pixel_size m), exact Euclidean.
// @throws Error on sizes/types that differ or invalid options.
RegionScores ScoreRegions(const cv::Mat& label_ids, const cv::Mat& detected, double pixel_size,
                          bool components, const RegionScoreOptions& options = {});

// The labels on a result's top-view grid (CV_32S): each labelled input vertex whose board-frame
// height is in [min_height, max_height] marks its pixel with its region id (region_ids, per
// input vertex) or 1 when region_ids is empty.
cv::Mat LabelIdImage(const Scan& scan, const ImageGrid& grid, const std::vector<std::uint8_t>& labels,
                     const std::vector<std::uint16_t>& region_ids, double min_height, double max_height);

// The region scores of one perception result (its wrinkle_region on its grid) against
// per-vertex labels: regions from region_ids when given (every id counts, also one whose
// vertices all fall outside the grid: not found), else connected components on the grid.
RegionScores ScoreResultRegions(const Scan& scan, const PerceptionResult& result,
                                const std::vector<std::uint8_t>& labels,
                                const std::vector<std::uint16_t>& region_ids, double min_height,
                                double max_height, const RegionScoreOptions& options = {});

}  // namespace ironkit::eval
