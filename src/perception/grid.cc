#include "perception/grid.h"

#include <cmath>

namespace ironkit {

Eigen::Vector2i ImageGrid::PixelOf(double x, double y) const {
  return {static_cast<int>(std::floor((x - origin_x) / pixel_size)),
          static_cast<int>(std::floor((origin_y - y) / pixel_size))};
}

Eigen::Vector2d ImageGrid::CenterOf(int col, int row) const {
  return {origin_x + (col + 0.5) * pixel_size, origin_y - (row + 0.5) * pixel_size};
}

}  // namespace ironkit
