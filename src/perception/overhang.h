// Cloth hanging over the board's edges, found by geometry alone (scans without colour, and
// garments found by their height): the points below the board that lie along its edge next to
// the garment and connect to it.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/scan.h"
#include "perception/board_outline.h"

namespace ironkit {

// A top-view mask of some points dilated by a radius: where cloth hanging from them may be.
struct Footprint {
  cv::Mat mask;  // CV_8U, 255 = within the radius; row = y cell, col = x cell
  double x0 = 0, y0 = 0, cell = 0.01;
  // The cell of p, false when outside the grid.
  bool CellOf(const Vec3f& p, int* col, int* row) const;
  bool Contains(const Vec3f& p) const;
};

// subset's points on a grid of `cell` m padded by the radius and two cells, each marked cell
// dilated by `radius` m (an ellipse, or a square with square = true). An empty mask when the
// grid would exceed 5e7 cells or subset is empty.
Footprint MakeFootprint(const std::vector<Vec3f>& points, const std::vector<std::uint32_t>& subset, double cell,
                        double radius, bool square = false);

struct GeometricOverhangOptions {
  double depth = 0.4;      // m below the board plane (SegmentationOptions::overhang_depth)
  // m; the hanging cloth lies along the board's edge, within this of the garment's top-view
  // footprint (measured on the household dev scans: 10-15 mm from the nearest on-board
  // garment point at the 99th percentile).
  double reach = 0.02;
  // m; points under the board further inside its outline than this are the board's own
  // underside and legs, not cloth (legs start 5-15 mm inside the edge).
  double edge_band = 0.01;
  // Columns holding a point above this height (m) are walls or objects (their foot is not cloth).
  double tall_height = 0.03;
  // m; a column of hanging cloth reaches lower than this below the board, the board's own side
  // (3 cm thick on the synthetic boards; real ones 2-4 cm) does not: without this, the side
  // next to a garment lying near the edge was taken (dev household scans: 1,100-1,600 board
  // points). Cloth hanging less than this far is missed.
  double min_drop = 0.035;
  double tolerance = 0.005;  // m, Euclidean link to the garment
  int min_cluster_size = 100;
  void Check() const;
};

// garment: indices (ascending) of the garment on the board; returns them with the connected
// hanging cloth added (ascending).
std::vector<std::uint32_t> GrowOverhangByGeometry(const std::vector<Vec3f>& points_board, const Outline& outline,
                                                  const std::vector<std::uint32_t>& garment,
                                                  const GeometricOverhangOptions& options);

}  // namespace ironkit
