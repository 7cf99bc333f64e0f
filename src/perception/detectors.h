// The registry of wrinkle detectors, of two kinds:
//  - per-point detectors (wild, rsd, surface_variation): one raw value per garment point from
//    the points and their normals; the common stages project it (z-buffer), normalise it and
//    keep the band lower < v < upper (paper II-A);
//  - top-view detectors (height, shape_index): from the top-view height map, either an image
//    of values the same band stage keeps (shape_index) or the wrinkle region itself (height,
//    whose rule is metric heights, not a band).
// Every detector's region then passes the same blob gates (region.h WrinkleRegion /
// GateBlobs: minimum area, relief, edge band, fold test).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "perception/normals.h"
#include "perception/perception_options.h"
#include "perception/projection.h"

namespace ironkit {

struct DetectorInput {
  const std::vector<Vec3f>& points_board;  // garment points, board frame
  const NormalsResult& normals;            // per garment point (board frame)
  const PerceptionOptions& options;
};

// Input of a top-view detector.
struct TopViewInput {
  const Projection& projection;  // the height map (projection.height) and mask on the grid
  const cv::Mat& inner_mask;
  const cv::Mat& relief;  // CV_32F m: relief above the flat cloth (perception/detector_height.h)
  const FoldCrests& folds;  // the fold test's crests (perception/fold.h; empty when not run)
  // m: the scan's noise floor for a wrinkle's height, region.noise_factor x the relief's
  // robust noise (0 when not measured); a detector's own heights are raised to it.
  double noise_floor;
  const PerceptionOptions& options;
};

// Output of a top-view detector: exactly one of values and region is set.
struct TopViewOutput {
  cv::Mat values;  // CV_32F: an image for the band stage (lower < v < upper), NaN where none
  cv::Mat region;  // CV_8U 0/255: the detector's own wrinkle region (no band)
  cv::Mat shown;   // CV_32F: the image the detector decided on (result.normalized_image)
};

struct DetectorInfo {
  std::string name;
  // What the detector computes, with the rule's numbers taken from the options of the run
  // (issue 23 item 7: reports and --help never print a default the run did not use).
  std::function<std::string(const PerceptionOptions&)> describe;
  // Exactly one of per_point and top_view is set: the detector's kind.
  std::function<std::vector<float>(const DetectorInput&)> per_point;
  std::function<TopViewOutput(const TopViewInput&)> top_view;
  bool IsTopView() const { return static_cast<bool>(top_view); }
  // Default thresholds on the normalised image and where they come from.
  double lower_threshold = 0.4;
  double upper_threshold = 0.95;
  RegionOptions::Normalization normalization = RegionOptions::Normalization::kMinMax;
  std::string thresholds_source;
  // Provenance of a band chosen on a tuning split by `ironkit eval` (issue 12 item 6): the
  // split, the date and the command whose threshold sweep chose it (its report records the
  // sweep). Empty for bands from the paper or the literature.
  std::string tuned_split, tuned_date, tuned_command;
  // An untuned guess: a warning is printed whenever a run uses it (ThresholdsWarning).
  bool placeholder_thresholds = false;
  // Whose implementation `compute` is: "ironkit" (ironkit's own kernels) or the library it
  // calls, e.g. "pcl::RSDEstimation". The speed claim compares like with like
  // (eval/paper_claims.h): ironkit's fast WiLD only against an "ironkit" RSD.
  std::string implementation = "ironkit";
  // False when the region stage ignores lower/upper_threshold (reports show no band then).
  bool uses_thresholds = true;
  // Per-point detectors: whether they read the normals (skipped, and not timed, when false).
  // The detector's timed work is "normals" (when used) + "descriptor" (per-point) or
  // "detector_region" (top-view, with the relief it reads when uses_relief).
  bool needs_normals = true;
  bool uses_relief = false;
};

// The detector the command line uses when none is named (perceive, iron, render). Not the
// paper's WiLD: "height" scored a higher mean JSI than WiLD on every split measured (tune,
// paper10, two mixed and two hard synthetic sets, see README) and is the one whose path lets
// the mock closed loop converge. PerceptionOptions keeps "wild" as the library default, the
// paper's method, and `--detector wild` selects it.
inline constexpr const char* kCommandLineDefaultDetector = "height";

const std::vector<DetectorInfo>& Detectors();
const DetectorInfo* FindDetector(const std::string& name);  // nullptr if unknown
std::vector<std::string> RegisteredDetectors();

// The detector's rule text for the options a run used (DetectorInfo::describe).
std::string DescribeDetector(const DetectorInfo& detector, const PerceptionOptions& options);

// A warning when `region` uses the detector's untuned placeholder band; "" otherwise.
std::string ThresholdsWarning(const DetectorInfo& detector, const RegionOptions& region);

// Options with the defaults of `detector`: the paper's for "wild"; the registered thresholds
// (from the tuning split) for the others. @throws Error for an unknown detector.
PerceptionOptions DefaultOptionsFor(const std::string& detector);

}  // namespace ironkit
