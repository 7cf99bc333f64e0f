// The top-view image grid in the board frame (x right, y up on the board, z = height above
// the board plane). Pixel (col,row) covers board x in [origin_x + col*ps, origin_x+(col+1)*ps)
// and board y in (origin_y - (row+1)*ps, origin_y - row*ps]: row 0 is the largest y, as the
// authors' code does (row = floor((ymax - y)/ps)).
#pragma once

#include <Eigen/Geometry>

namespace ironkit {

struct ImageGrid {
  Eigen::Isometry3d board_from_scan = Eigen::Isometry3d::Identity();
  double origin_x = 0.0;  // board x of the left edge of column 0
  double origin_y = 0.0;  // board y of the top edge of row 0
  double pixel_size = 0.005;
  int cols = 0;
  int rows = 0;

  bool Contains(int col, int row) const { return col >= 0 && row >= 0 && col < cols && row < rows; }
  // Pixel of a board-frame point (may be outside the grid).
  Eigen::Vector2i PixelOf(double x, double y) const;
  // Board-frame xy of a pixel centre.
  Eigen::Vector2d CenterOf(int col, int row) const;
};

}  // namespace ironkit
