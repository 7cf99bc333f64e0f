// WiLD (paper eq. 4): WiLD(i) = (1/k) sum_{j in K(i)} n_i . n_j over the k points within
// `radius` of point i (i included), i.e. n_i . m_i with m_i the mean normal of the ball.
#pragma once

#include <vector>

#include "core/scan.h"

namespace ironkit {

struct WildOptions {
  double radius = 0.03;  // m; paper III-B "WiLD neighborhood radius = 0.03"
  // Neighbours with a NaN normal are skipped (not counted in k); a point with a NaN normal
  // gets NaN. The authors' code started the sum at -Eigen::Infinity (= -1), giving
  // (1 + sum)/k; kept only as a named option for comparison.
  bool authors_plus_one_bias = false;
  int threads = 0;
  void Check() const;
};

// Fast exact implementation (pipeline default).
std::vector<float> ComputeWild(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                               const WildOptions& options);

// The PCL way: kd-tree radiusSearch per point, mean of n_i . n_j (reference for tests/bench).
std::vector<float> ComputeWildPcl(const std::vector<Vec3f>& points,
                                  const std::vector<Vec3f>& normals, const WildOptions& options);

}  // namespace ironkit
