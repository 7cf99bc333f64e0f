// The board's outline in its own plane: the connected region its inliers cover, not every
// cell that some inlier touched (the foot of a wall or a box standing on the board's plane is
// a thin strip of inliers that must not widen the board).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/scan.h"

namespace ironkit {

struct OutlineOptions {
  double cell = 0.01;  // m, top-view cell
  // Strips narrower than this (m) are cut off by a morphological opening before the largest
  // connected region is taken: the foot of a wall, a box or a leg in the plane's band.
  double min_strip_width = 0.05;
  void Check() const;
};

struct Outline {
  cv::Mat mask;  // CV_8U, 255 inside the (filled) outline; row = y cell, col = x cell
  double x0 = 0, y0 = 0, cell = 0.01;  // cell (c, r) covers [x0 + c cell, x0 + (c+1) cell) x ...
  double area_m2 = 0;
  double long_side = 0, short_side = 0;  // m, sides of the minimum-area rectangle
  bool Contains(double x, double y) const;
};

// xy: the plane's inlier points in 2D plane coordinates (board frame x, y).
Outline MakeOutline(const std::vector<Eigen::Vector2f>& xy, const OutlineOptions& options);

// Points that may be garment: inside the outline (cloth hanging over the board's edges is
// added later by the segmentation), with board-frame height in [min_height, max_height], and not under
// a tall object or a wall: top-view cells holding any point between max_height and
// `tall_height` above the board are excluded together with their neighbours (an iron or a
// bottle standing on the board, a wall at its back edge). Counts of what was excluded go to
// *excluded_tall. With skirt_height > 0, cells whose highest point is at least skirt_height
// above the board and that connect to an excluded cell are excluded too (the object's body).
std::vector<std::uint32_t> GarmentCandidates(const std::vector<Vec3f>& points_board, const Outline& outline,
                                             double min_height, double max_height, double tall_height,
                                             double skirt_height, std::size_t* excluded_tall);

}  // namespace ironkit
