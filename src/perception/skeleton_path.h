// Ironing path from the wrinkle region (paper II-A): Zhang-Suen skeleton, skeleton -> graph
// (8-neighbour pixels), start/end leaves by distance to the garment contour, depth-first search.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "perception/perception_options.h"

namespace ironkit {

struct SkeletonPath {
  cv::Mat skeleton;                        // CV_8U 0/255
  std::vector<Eigen::Vector2i> pixels;     // (col,row), start first
  int leaves = 0;
  bool loop = false;                       // skeleton had no leaf (closed loop)
};

// blob: CV_8U binary region (one blob); inner_mask: garment mask whose boundary is the
// contour the start/end rule measures to.
SkeletonPath ComputeIroningPath(const cv::Mat& blob, const cv::Mat& inner_mask, const PathOptions& options);

}  // namespace ironkit
