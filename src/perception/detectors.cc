#include "perception/detectors.h"

#include "core/check.h"
#include "perception/detector_height.h"
#include "perception/detector_shape_index.h"
#include "perception/rsd.h"
#include "perception/wild.h"

namespace ironkit {
namespace {

std::vector<DetectorInfo> MakeRegistry() {
  std::vector<DetectorInfo> all;
  {
    DetectorInfo d;
    d.name = "wild";
    d.description = "WiLD (paper eq. 4): mean n_i . n_j over the WiLD radius; min-max normalised";
    d.compute = [](const DetectorInput& in) {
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
    d.description = "RSD baseline: pcl::RSDEstimation r_min (radius 0.03, plane radius 0.1), "
                    "min-max normalised; wrinkle = low normalised r_min (curved)";
    d.compute = [](const DetectorInput& in) {
      return ComputeRsd(in.points_board, in.normals.normals, in.options.rsd).r_min;
    };
    // Placeholder band until tuned on datasets/tune (see reports/ for the sweep).
    d.lower_threshold = -0.01;
    d.upper_threshold = 0.5;
    d.thresholds_source = "untuned placeholder";
    all.push_back(d);
  }
  {
    DetectorInfo d;
    d.name = "surface_variation";
    d.description = "surface variation l0/(l0+l1+l2) at the normal radius (PCA curvature), min-max normalised";
    d.compute = [](const DetectorInput& in) { return in.normals.curvature; };
    d.lower_threshold = 0.2;
    d.upper_threshold = 1.01;
    d.thresholds_source = "untuned placeholder";
    all.push_back(d);
  }
  all.push_back(HeightDetector());      // perception/detector_height.cc
  all.push_back(ShapeIndexDetector());  // perception/detector_shape_index.cc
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
