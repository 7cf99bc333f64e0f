// Radius-based Surface Descriptor (Marton et al. 2011) through pcl::RSDEstimation: the RSD
// baseline of the paper's Table I. Values per point; NaN where undefined.
#pragma once

#include <vector>

#include "core/scan.h"

namespace ironkit {

struct RsdOptions {
  double radius = 0.03;        // m; authors' code
  double plane_radius = 0.1;   // m; radii above this count as planar (authors' code)
  int subdivisions = 5;        // distance-angle histogram bins (authors' code)
  int threads = 0;
  void Check() const;
};

struct RsdResult {
  std::vector<float> r_min;  // m, per point
  std::vector<float> r_max;  // m, per point
};

RsdResult ComputeRsd(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                     const RsdOptions& options);

}  // namespace ironkit
