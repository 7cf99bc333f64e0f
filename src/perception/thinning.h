// Zhang-Suen thinning (T. Y. Zhang, C. Y. Suen, CACM 27(3), 1984), the same pixels as OpenCV's
// cv::ximgproc::thinning(..., THINNING_ZHANGSUEN) (tests/perception_thinning_test.cc compares
// them). Ours so that the perception does not link opencv_ximgproc, whose dependencies
// (GDAL, codecs, ...) cost about 0.2 s of dynamic loading at every start of ironkit.
#pragma once

#include <opencv2/core.hpp>

namespace ironkit {

// binary: CV_8UC1, a pixel is set when >= 128 (as OpenCV's division by 255 rounds).
// Returns CV_8UC1 with 0 / 255. The one-pixel image border is never thinned (as OpenCV).
// @throws Error when the image is not CV_8UC1.
cv::Mat ThinZhangSuen(const cv::Mat& binary);

}  // namespace ironkit
