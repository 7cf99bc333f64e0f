// Robust statistics of an image's values inside a mask, shared by the relief and the fold
// noise estimates.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>
#include <opencv2/core.hpp>

namespace ironkit {

// The finite values of a CV_32F image where mask (CV_8U) is set.
inline std::vector<float> FiniteValuesInMask(const cv::Mat& image, const cv::Mat& mask) {
  std::vector<float> v;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const float value = image.at<float>(y, x);
      if (mask.at<std::uint8_t>(y, x) && std::isfinite(value)) v.push_back(value);
    }
  return v;
}

// Upper median of a non-empty vector (reorders it).
inline float MedianInPlace(std::vector<float>& v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace ironkit
