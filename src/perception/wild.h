// WiLD (paper eq. 4): WiLD(i) = (1/k) sum_{j in K(i)} n_i . n_j over the k points within
// `radius` of point i (i included), i.e. n_i . m_i with m_i the mean normal of the ball.
#pragma once

#include <vector>

#include "core/scan.h"
#include "perception/simd_dispatch.h"

namespace ironkit {

struct WildOptions {
  double radius = 0.03;  // m; paper III-B "WiLD neighborhood radius = 0.03"
  // Neighbours with a NaN normal are skipped (not counted in k); a point with a NaN normal
  // gets NaN. The authors' code started the sum at -Eigen::Infinity (= -1), giving
  // (1 + sum)/k; kept only as a named option for comparison.
  bool authors_plus_one_bias = false;
  int threads = 0;  // 0 = all cores
  int cells_per_radius = 0;  // fast path grid (0 = from the density); speed only
  // Kernel variant (auto = the widest the CPU has). Speed only: the neighbourhoods are
  // the same, values differ only in float rounding (~1e-6).
  SimdLevel simd = SimdLevel::kAuto;
  // @throws Error naming the field when radius is not finite and > 0 or threads or
  // cells_per_radius is negative.
  void Check() const;
};

// Fast exact implementation (pipeline default): per-cell sums of normals on the grid of
// perception/neighbors.h, the same ball as the kd-tree. `neighbor_counts`, when given,
// receives k per point (neighbours with a finite normal, the point included; 0 where the
// value is NaN). @throws Error when sizes differ or options are invalid.
std::vector<float> ComputeWild(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                               const WildOptions& options,
                               std::vector<int>* neighbor_counts = nullptr);

// The PCL way: kd-tree radiusSearch per point, mean of n_i . n_j (reference for tests/bench).
std::vector<float> ComputeWildPcl(const std::vector<Vec3f>& points,
                                  const std::vector<Vec3f>& normals, const WildOptions& options,
                                  std::vector<int>* neighbor_counts = nullptr);

}  // namespace ironkit
