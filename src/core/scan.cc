#include "core/scan.h"

#include <numeric>

namespace ironkit {

Scan MakeScan(std::vector<Vec3f> points, std::vector<Rgb> colors) {
  Scan scan;
  scan.input_vertex_count = points.size();
  scan.input_index.resize(points.size());
  std::iota(scan.input_index.begin(), scan.input_index.end(), 0u);
  scan.points = std::move(points);
  scan.colors = std::move(colors);
  return scan;
}

}  // namespace ironkit
