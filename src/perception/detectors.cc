#include "perception/detectors.h"

#include <cstdio>

#include "core/check.h"
#include "perception/detector_height.h"
#include "perception/detector_shape_index.h"
#include "perception/rsd.h"
#include "perception/wild.h"

namespace ironkit {
namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// Provenance of the bands chosen on the tuning split (issue 12 item 6).
void SetTuned(DetectorInfo& d) {
  d.tuned_split = "datasets/tune";
  d.tuned_date = "2026-12-14";
  d.tuned_command =
      "ironkit eval datasets/paper10 --tune datasets/tune --descriptors all -o reports/paper10";
  d.thresholds_source = "tuned on " + d.tuned_split + " (" + d.tuned_date + ", " + d.tuned_command + ")";
}

std::vector<DetectorInfo> MakeRegistry() {
  std::vector<DetectorInfo> all;
  {
    DetectorInfo d;
    d.name = "wild";
    d.describe = [](const PerceptionOptions& o) {
      return "WiLD (paper eq. 4): mean n_i . n_j over the WiLD radius " + Num(o.wild.radius) +
             " m (normals radius " + Num(o.normals.radius) + " m); min-max normalised";
    };
    d.per_point = [](const DetectorInput& in) {
      return ComputeWild(in.points_board, in.normals.normals, in.options.wild);
    };
    d.lower_threshold = 0.4;
    d.upper_threshold = 0.95;
    d.thresholds_source = "paper III-B";
    all.push_back(d);
  }
  {
    DetectorInfo d;
    d.name = "rsd";
    d.describe = [](const PerceptionOptions& o) {
      const bool fast = o.rsd.implementation == RsdOptions::Implementation::kFast;
      return std::string("RSD baseline: r_min as pcl::RSDEstimation (radius ") + Num(o.rsd.radius) +
             " m, plane radius " + Num(o.rsd.plane_radius) + " m, normals radius " + Num(o.normals.radius) +
             " m; " + (fast ? "ironkit's exact kernel" : "PCL's RSDEstimation") +
             "), min-max normalised; wrinkle = low normalised r_min (curved)";
    };
    // The default rsd run uses ironkit's own exact kernel (rsd_fast.cc), so the speed claim's
    // "ironkit" pair compares ironkit's WiLD with ironkit's RSD.
    d.implementation = "ironkit";
    d.per_point = [](const DetectorInput& in) {
      return ComputeRsd(in.points_board, in.normals.normals, in.options.rsd).r_min;
    };
    // The band `ironkit eval` chose on datasets/tune (its best mean JSI there is in
    // reports/paper10/thresholds.json); tests/eval_registered_thresholds_test.cc keeps it
    // equal to the committed report's.
    d.lower_threshold = 0.00;
    d.upper_threshold = 0.20;
    SetTuned(d);
    all.push_back(d);
  }
  {
    DetectorInfo d;
    d.name = "surface_variation";
    d.describe = [](const PerceptionOptions& o) {
      return "surface variation l0/(l0+l1+l2) at the normals radius " + Num(o.normals.radius) +
             " m (PCA curvature), min-max normalised";
    };
    d.per_point = [](const DetectorInput& in) { return in.normals.curvature; };
    d.lower_threshold = 0.10;  // as rsd: chosen on datasets/tune (reports/paper10/thresholds.json)
    d.upper_threshold = 0.85;
    SetTuned(d);
    all.push_back(d);
  }
  all.push_back(HeightDetector());      // perception/detector_height.cc
  {
    DetectorInfo d = ShapeIndexDetector();  // perception/detector_shape_index.cc
    // Li et al.'s band (0.4375 / 0.8125 as (SI+1)/2) is its literature value; the band the
    // evaluation uses is the one chosen on datasets/tune (reports/paper10/thresholds.json).
    d.lower_threshold = 0.60;
    d.upper_threshold = 0.95;
    SetTuned(d);
    all.push_back(d);
  }
  return all;
}

}  // namespace

const std::vector<DetectorInfo>& Detectors() {
  static const std::vector<DetectorInfo> registry = MakeRegistry();
  return registry;
}

const DetectorInfo* FindDetector(const std::string& name) {
  for (const DetectorInfo& d : Detectors())
    if (d.name == name) return &d;
  return nullptr;
}

std::vector<std::string> RegisteredDetectors() {
  std::vector<std::string> names;
  for (const DetectorInfo& d : Detectors()) names.push_back(d.name);
  return names;
}

std::string DescribeDetector(const DetectorInfo& detector, const PerceptionOptions& options) {
  return detector.describe ? detector.describe(options) : detector.name;
}

std::string ThresholdsWarning(const DetectorInfo& detector, const RegionOptions& region) {
  if (!detector.placeholder_thresholds || !detector.uses_thresholds) return "";
  if (region.lower_threshold != detector.lower_threshold || region.upper_threshold != detector.upper_threshold)
    return "";
  return "detector '" + detector.name + "' runs with its untuned placeholder band " +
         std::to_string(detector.lower_threshold) + " / " + std::to_string(detector.upper_threshold) +
         ": no evaluation scored it; tune it with `ironkit eval --tune` or set region.lower_threshold "
         "and region.upper_threshold";
}

PerceptionOptions DefaultOptionsFor(const std::string& detector) {
  const DetectorInfo* d = FindDetector(detector);
  if (!d) {
    std::string known;
    for (const auto& n : RegisteredDetectors()) known += (known.empty() ? "" : ", ") + n;
    throw Error("unknown detector '" + detector + "' (known: " + known + ")");
  }
  PerceptionOptions options;
  options.detector = detector;
  options.region.lower_threshold = d->lower_threshold;
  options.region.upper_threshold = d->upper_threshold;
  options.region.normalization = d->normalization;
  return options;
}

}  // namespace ironkit
