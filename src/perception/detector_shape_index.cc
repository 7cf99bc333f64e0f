#include "perception/detector_shape_index.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/check.h"

namespace ironkit {

void ShapeIndexOptions::Check() const {
  IRONKIT_CHECK_OPTION(sigma > 0, "ShapeIndexOptions.sigma", sigma, "> 0 (m)");
  IRONKIT_CHECK_OPTION(min_curvedness >= 0, "ShapeIndexOptions.min_curvedness", min_curvedness,
                       ">= 0 (1/m)");
}

cv::Mat ShapeIndexImage(const cv::Mat& height, const cv::Mat& mask, double pixel_size,
                        const ShapeIndexOptions& options) {
  options.Check();
  IRONKIT_CHECK(height.type() == CV_32FC1, "ShapeIndexImage: height must be CV_32F");
  IRONKIT_CHECK(mask.type() == CV_8UC1 && mask.size() == height.size(),
                "ShapeIndexImage: mask must be CV_8U of the height image's size");
  IRONKIT_CHECK_OPTION(pixel_size > 0, "ShapeIndexImage pixel_size", pixel_size, "> 0");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(height.size(), CV_32F, cv::Scalar(nan));
  if (height.empty()) return out;
  // Normalised convolution: Gaussian of the defined heights over the Gaussian of the weights,
  // so empty pixels (holes, the outside) neither pull the surface down nor make false edges.
  cv::Mat weight(height.size(), CV_32F, cv::Scalar(0)), filled(height.size(), CV_32F, cv::Scalar(0));
  for (int r = 0; r < height.rows; ++r)
    for (int c = 0; c < height.cols; ++c) {
      const float h = height.at<float>(r, c);
      if (std::isfinite(h)) {
        weight.at<float>(r, c) = 1.f;
        filled.at<float>(r, c) = h;
      }
    }
  const double sigma_px = options.sigma / pixel_size;
  cv::Mat num, den;
  cv::GaussianBlur(filled, num, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_CONSTANT);
  cv::GaussianBlur(weight, den, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_CONSTANT);
  constexpr float kMinWeight = 1e-3f;
  cv::Mat smooth(height.size(), CV_32F, cv::Scalar(0));
  for (int r = 0; r < height.rows; ++r)
    for (int c = 0; c < height.cols; ++c) {
      const float w = den.at<float>(r, c);
      smooth.at<float>(r, c) = w > kMinWeight ? num.at<float>(r, c) / w : 0.f;
    }
  // Second derivatives in m^-1 (3x3 Sobel second-derivative kernels weigh 4x the plain
  // central difference). Rows run along -y: h_yy is unchanged, h_xy flips sign, which
  // leaves the eigenvalues unchanged.
  const double scale = 1.0 / (4.0 * pixel_size * pixel_size);
  cv::Mat hxx, hyy, hxy;
  cv::Sobel(smooth, hxx, CV_32F, 2, 0, 3, scale, 0, cv::BORDER_REPLICATE);
  cv::Sobel(smooth, hyy, CV_32F, 0, 2, 3, scale, 0, cv::BORDER_REPLICATE);
  cv::Sobel(smooth, hxy, CV_32F, 1, 1, 3, scale, 0, cv::BORDER_REPLICATE);
  for (int r = 0; r < height.rows; ++r)
    for (int c = 0; c < height.cols; ++c) {
      if (!mask.at<std::uint8_t>(r, c) || den.at<float>(r, c) <= kMinWeight) continue;
      // Principal curvatures of the surface "convex upwards positive": eigenvalues of -H
      // (small-slope approximation of the height map's curvatures).
      const double a = -hxx.at<float>(r, c), b = -hyy.at<float>(r, c), d = -hxy.at<float>(r, c);
      const double mean = 0.5 * (a + b);
      const double half_diff = std::sqrt(0.25 * (a - b) * (a - b) + d * d);
      const double k1 = mean + half_diff, k2 = mean - half_diff;
      const double curvedness = std::sqrt(0.5 * (k1 * k1 + k2 * k2));
      if (curvedness < options.min_curvedness) continue;
      const double si = (2.0 / M_PI) * std::atan2(k1 + k2, k1 - k2);  // k1 - k2 >= 0
      out.at<float>(r, c) = static_cast<float>(0.5 * (si + 1.0));
    }
  return out;
}

DetectorInfo ShapeIndexDetector() {
  DetectorInfo d;
  d.name = "shape_index";
  d.describe = [](const PerceptionOptions& o) {
    char buf[320];
    std::snprintf(buf, sizeof(buf),
                  "Li et al. 2016 curvature scan: Hessian of the top-view height map at sigma %g cm, "
                  "shape index SI of its principal curvatures (ridge 0.5), pixels with curvedness "
                  ">= %g /m; wrinkle = lower < (SI+1)/2 < upper (Li's band -0.125 <= SI < 0.625 "
                  "is the literature value)",
                  100.0 * o.shape_index.sigma, o.shape_index.min_curvedness);
    return std::string(buf);
  };
  d.lower_threshold = 0.5 * (-0.125 + 1.0);  // SI >= -0.125
  d.upper_threshold = 0.5 * (0.625 + 1.0);   // SI < 0.625
  d.normalization = RegionOptions::Normalization::kNone;
  d.thresholds_source = "Li et al. 2016 band";
  d.needs_normals = false;  // the height map's Hessian, no normals
  // The shape index image goes through the common band stage (its band: lower < SI' < upper).
  d.top_view = [](const TopViewInput& in) {
    TopViewOutput out;
    out.values = ShapeIndexImage(in.projection.height, in.inner_mask, in.projection.grid.pixel_size,
                                 in.options.shape_index);
    out.shown = out.values;
    return out;
  };
  return d;
}

}  // namespace ironkit
