// The registry of wrinkle detectors. A detector turns the garment (board frame, normals) into
// one raw value per point; the common image stages (projection, normalisation, thresholds)
// then make the wrinkle region, unless the detector provides its own region stage.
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

// For detectors with their own region stage (e.g. height-map based).
struct DetectorImageInput {
  const std::vector<Vec3f>& points_board;
  const std::vector<float>& values;  // the detector's per-point values
  const Projection& projection;      // values, height, mask images on the grid
  const cv::Mat& inner_mask;
  const cv::Mat& relief;  // CV_32F m: relief above the flat cloth (perception/detector_height.h)
  const FoldCrests& folds;  // the fold test's crests (perception/fold.h; empty when not run)
  const PerceptionOptions& options;
};

struct DetectorInfo {
  std::string name;
  // What the detector computes, with the rule's numbers taken from the options of the run
  // (issue 23 item 7: reports and --help never print a default the run did not use).
  std::function<std::string(const PerceptionOptions&)> describe;
  std::function<std::vector<float>(const DetectorInput&)> compute;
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
  // Optional: returns the CV_8U 0/255 wrinkle region (before the minimum-area filter) and
  // optionally the image to show as "normalized". Null = the common threshold stage.
  std::function<cv::Mat(const DetectorImageInput&, cv::Mat* shown)> region;
  // False when the region stage ignores lower/upper_threshold (reports show no band then).
  bool uses_thresholds = true;
  // The stages a detector needs: normals (skipped, and not timed, when false) and the relief
  // image as the input of its own region stage. The detector's timed work is "normals" (when
  // used) + "descriptor" + "detector_region" (its own region stage, when it has one).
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
