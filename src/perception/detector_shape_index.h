// Shape-index curvature scan after Li et al. 2016 (see ../shared/reference-code-notes.md):
// the garment's top-view height map, its Hessian at a Gaussian scale, Koenderink's shape
// index SI = (2/pi) atan((k1 + k2) / (k1 - k2)) with k1 >= k2 the principal curvatures of the
// height map (convex upwards positive: a ridge is SI = 0.5, a cap 1, a rut -0.5, a cup -1),
// and the wrinkle region as a band of SI.
#pragma once

#include <opencv2/core.hpp>

#include "perception/detectors.h"
#include "perception/shape_index_options.h"

namespace ironkit {

// Per pixel of `height` (CV_32F board-frame z, NaN where empty): (SI + 1) / 2 in [0, 1]
// where `mask` is set, the height is defined near the pixel and the curvedness reaches
// options.min_curvedness; NaN elsewhere. pixel_size in m.
cv::Mat ShapeIndexImage(const cv::Mat& height, const cv::Mat& mask, double pixel_size,
                        const ShapeIndexOptions& options);

// The registry entry "shape_index" (per-point value: board height; region: the SI band
// lower < (SI + 1) / 2 < upper of PerceptionOptions::region inside the inner mask; Li et
// al.'s band -0.125 <= SI < 0.625 is the default).
DetectorInfo ShapeIndexDetector();

}  // namespace ironkit
