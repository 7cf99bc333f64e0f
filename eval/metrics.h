// Scoring a detected wrinkle region against per-vertex ground truth (paper eq. 9, JSI).
// Everything is counted over the INPUT vertices of the scan file: A = vertices whose pixel is
// in the wrinkle region (all blobs), B = labelled vertices. Vertices dropped by the reader
// (non-finite) or not on the garment are never in A; they are in B when labelled.
#pragma once

#include <cstdint>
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

// Per input vertex: 1 when the vertex is a garment point whose pixel is in the wrinkle region
// (PerceptionResult::garment_wrinkle), mapped through Scan::input_index.
// @throws Error when the result does not belong to the scan (index out of range, sizes).
std::vector<std::uint8_t> DetectedInputMask(const Scan& scan, const PerceptionResult& result);

// Per input vertex: 1 for the result's garment points (for segmentation scores).
std::vector<std::uint8_t> GarmentInputMask(const Scan& scan, const PerceptionResult& result);

}  // namespace ironkit::eval
