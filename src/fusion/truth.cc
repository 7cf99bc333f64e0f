// Nearest true point and label transfer (truth.h).
#include "fusion/truth.h"

#include <cmath>

#include "core/check.h"

namespace ironkit::fusion {

TruthIndex::TruthIndex(const Scan& truth, double max_distance) : truth_(truth), cell_(max_distance) {
  IRONKIT_CHECK(max_distance > 0, "TruthIndex: max_distance = ", max_distance, " must be > 0 m");
  for (std::size_t i = 0; i < truth.points.size(); ++i) cells_[Key(truth.points[i], 0, 0, 0)].push_back(static_cast<int>(i));
}

std::int64_t TruthIndex::Key(const Eigen::Vector3f& p, int dx, int dy, int dz) const {
  const std::int64_t x = static_cast<std::int64_t>(std::floor(p.x() / cell_)) + dx + (1 << 20);
  const std::int64_t y = static_cast<std::int64_t>(std::floor(p.y() / cell_)) + dy + (1 << 20);
  const std::int64_t z = static_cast<std::int64_t>(std::floor(p.z() / cell_)) + dz + (1 << 20);
  return (x << 42) | (y << 21) | z;
}

int TruthIndex::Nearest(const Eigen::Vector3f& p) const {
  int best = -1;
  double best_d = cell_ * cell_;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = cells_.find(Key(p, dx, dy, dz));
        if (it == cells_.end()) continue;
        for (int i : it->second) {
          const double d = (truth_.points[i] - p).squaredNorm();
          if (d <= best_d) best_d = d, best = i;
        }
      }
  return best;
}

void TransferTruthLabels(const Scan& truth, double max_distance, PlyMesh* mesh) {
  const TruthIndex index(truth, max_distance);
  std::vector<int> nearest(mesh->points.size());
  for (std::size_t i = 0; i < mesh->points.size(); ++i) nearest[i] = index.Nearest(mesh->points[i]);
  for (const auto& [name, values] : truth.vertex_properties) {
    PlyProperty p{name, PlyProperty::Type::kUChar, std::vector<double>(mesh->points.size(), 0.0)};
    for (std::size_t i = 0; i < nearest.size(); ++i)
      if (nearest[i] >= 0) p.values[i] = values[truth.input_index.empty() ? nearest[i] : truth.input_index[nearest[i]]];
    mesh->properties.push_back(std::move(p));
  }
}

}  // namespace ironkit::fusion
