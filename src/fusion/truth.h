// Grading a fused mesh against a known surface (a simulated sequence's surface.ply): the
// distance of each vertex to the nearest true point, and the truth's per-point labels moved to
// the vertices, so that `ironkit eval` scores perception on the fused mesh as on any scan.
#pragma once

#include <unordered_map>
#include <vector>

#include "core/scan.h"
#include "io/scan_io.h"

namespace ironkit::fusion {

// Nearest true point by a hash grid (cell = max_distance): exact within max_distance.
class TruthIndex {
 public:
  // @throws Error when max_distance <= 0.
  TruthIndex(const Scan& truth, double max_distance);
  // Index into truth.points of the nearest point within max_distance, or -1.
  int Nearest(const Eigen::Vector3f& p) const;

 private:
  std::int64_t Key(const Eigen::Vector3f& p, int dx, int dy, int dz) const;
  const Scan& truth_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
};

// Adds every vertex property of `truth` (e.g. label, garment, surface) to `mesh` from the
// nearest true point within max_distance (0 where none). Types: uchar.
void TransferTruthLabels(const Scan& truth, double max_distance, PlyMesh* mesh);

}  // namespace ironkit::fusion
