// Projection of per-point values onto the top-view grid of the board frame (paper II-A).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/scan.h"
#include "perception/grid.h"
#include "perception/perception_options.h"

namespace ironkit {

struct Projection {
  ImageGrid grid;         // board_from_scan is left for the caller to fill
  cv::Mat values;         // CV_32F, NaN where no point (or only NaN values)
  cv::Mat height;         // CV_32F, highest board-frame z per pixel, NaN where empty
  cv::Mat mask;           // CV_8U 0/255
  std::vector<std::int32_t> pixel_of;  // per point: row*cols+col
};

// Grid over the xy bounding box of points_board (one pixel margin).
ImageGrid MakeGrid(const std::vector<Vec3f>& points_board, double pixel_size);

// values: one per point (NaN allowed: ignored). kZBuffer keeps the value of the highest point
// of each pixel; kMean averages the finite values.
Projection ProjectToImage(const std::vector<Vec3f>& points_board, const std::vector<float>& values,
                          const ImageGrid& grid, const ProjectionOptions& options);

}  // namespace ironkit
