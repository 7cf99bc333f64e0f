// Radius-based Surface Descriptor (Marton et al. 2011): the RSD baseline of the paper's
// Table I. Values per point; NaN where undefined. Two implementations of the same values:
// ironkit's own (the default, rsd_fast.cc) and pcl::RSDEstimation (the authors' code, kept
// as the reference for `ironkit bench --rsd` and the agreement tests).
#pragma once

#include <vector>

#include "core/scan.h"
#include "perception/simd_dispatch.h"

namespace ironkit {

struct RsdOptions {
  double radius = 0.03;        // m; authors' code
  double plane_radius = 0.1;   // m; radii above this count as planar (authors' code)
  int subdivisions = 5;        // distance-angle histogram bins (authors' code)
  int threads = 0;
  // kFast: ironkit's grid kernel (the same balls, bins and fit as PCL; r_min agrees to
  // float rounding, see perception_rsd_test). kPcl: pcl::RSDEstimation on a kd-tree,
  // ~20-100x slower (issue 25).
  enum class Implementation { kFast, kPcl };
  Implementation implementation = Implementation::kFast;
  int cells_per_radius = 0;  // fast path grid (0 = from the density); speed only
  SimdLevel simd = SimdLevel::kAuto;  // fast path kernel variant; speed only
  // @throws Error naming the field when a value is out of range.
  void Check() const;
};

struct RsdResult {
  std::vector<float> r_min;  // m, per point
  std::vector<float> r_max;  // m, per point
};

// RSD by options.implementation. Points without a finite normal take no part (neither
// queries nor neighbours) and get NaN, as do points with no neighbour in the ball.
// @throws Error when sizes differ or options are invalid.
RsdResult ComputeRsd(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                     const RsdOptions& options);
// The two implementations directly (ComputeRsd dispatches to one of them).
RsdResult ComputeRsdFast(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                         const RsdOptions& options);
RsdResult ComputeRsdPcl(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                        const RsdOptions& options);

}  // namespace ironkit
