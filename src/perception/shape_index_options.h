// Options of the shape-index detector (perception/detector_shape_index.h), part of
// PerceptionOptions so that --print-options, --config and --set reach them.
#pragma once

namespace ironkit {

struct ShapeIndexOptions {
  // Gaussian scale of the height-map Hessian. Li et al. used 15 px on their own height maps;
  // here it is metric: 1 cm matches the half width of the wrinkles of a shirt (2-6 cm wide).
  double sigma = 0.01;  // m
  // Pixels flatter than this curvedness sqrt((k1^2 + k2^2) / 2) have no meaningful shape
  // index (noise on flat cloth takes every SI value); they are never wrinkle. 5 /m = a
  // curvature radius of 20 cm. Stands in for Li et al.'s normalised-volume filter.
  double min_curvedness = 5.0;  // 1/m
  void Check() const;
};

}  // namespace ironkit
