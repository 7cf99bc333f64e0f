// Surface normals by PCA over the radius ball (the point itself included), oriented toward a
// viewpoint exactly as pcl::NormalEstimation does (flip when n . (vp - p) < 0).
#pragma once

#include <string>
#include <vector>

#include "core/scan.h"
#include "perception/simd_dispatch.h"

namespace ironkit {

struct NormalOptions {
  double radius = 0.02;  // m; paper III-B "normal estimation radius = 0.02"
  // Orientation viewpoint, in the frame of the points. The pipeline passes board-frame
  // points, so (0,0,1000) makes normals point up, as the authors' code does.
  Vec3f viewpoint{0.f, 0.f, 1000.f};
  int threads = 0;  // 0 = all cores (see core/threads.h)
  // Grid cells per radius of the fast path (0 = from the point density). Only speed
  // depends on it, never the neighbourhoods or values.
  int cells_per_radius = 0;
  // Kernel variant (auto = the widest the CPU has). Speed only: the neighbourhoods are
  // the same, values differ only in float rounding (~1e-6).
  SimdLevel simd = SimdLevel::kAuto;
  // @throws Error naming the field when radius is not finite and > 0, the viewpoint is not
  // finite, or threads/cells_per_radius is negative.
  void Check() const;
};

struct NormalsResult {
  std::vector<Vec3f> normals;     // NaN where the ball has < 3 points (as PCL)
  std::vector<float> curvature;   // surface variation l0/(l0+l1+l2), NaN where undefined
  // Points in each ball (the point itself included). Filled by EstimateNormals only: the
  // benchmark uses it to tell well-supported normals from those of a handful of points.
  std::vector<int> neighbors;
};

// Fast exact implementation (the pipeline default): the same ball as a kd-tree radius
// search (perception/neighbors.h), moments summed in double about a local origin, PCA by
// pcl::eigen33 in double. Deterministic for any thread count.
NormalsResult EstimateNormals(const std::vector<Vec3f>& points, const NormalOptions& options);

// The PCL way (pcl::NormalEstimationOMP + pcl::search::KdTree), kept for agreement tests
// and the side-by-side benchmark.
NormalsResult EstimateNormalsPcl(const std::vector<Vec3f>& points, const NormalOptions& options);

}  // namespace ironkit
