#include "perception/detector_height.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "perception/robust_stats.h"
#include "perception/detectors.h"
#include "perception/perception_options.h"

namespace ironkit {

void HeightDetectorOptions::Check() const {
  IRONKIT_CHECK_OPTION(base_diameter > 0, "height.base_diameter", base_diameter, "> 0");
  IRONKIT_CHECK_OPTION(base_smoothing >= 0, "height.base_smoothing", base_smoothing, ">= 0");
  IRONKIT_CHECK_OPTION(relief_smoothing >= 0, "height.relief_smoothing", relief_smoothing, ">= 0");
  IRONKIT_CHECK_OPTION(seed_height > 0, "height.seed_height", seed_height, "> 0");
  IRONKIT_CHECK_OPTION(extent_fraction > 0 && extent_fraction < 1, "height.extent_fraction", extent_fraction, "in (0, 1)");
  IRONKIT_CHECK_OPTION(extent_reach > 0, "height.extent_reach", extent_reach, "> 0 m");
}

namespace {

constexpr float kBig = 1e6f;

cv::Mat Disc(double diameter_m, double pixel_size) {
  const int d = std::max(3, static_cast<int>(std::lround(diameter_m / pixel_size)) | 1);
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, {d, d});
}

void Smooth(cv::Mat& img, double sigma_m, double pixel_size) {
  if (sigma_m <= 0) return;
  cv::GaussianBlur(img, img, {0, 0}, sigma_m / pixel_size, 0, cv::BORDER_REPLICATE);
}

}  // namespace

cv::Mat ReliefImage(const cv::Mat& height_in, const cv::Mat& mask, double pixel_size,
                    const HeightDetectorOptions& options) {
  options.Check();
  // Fill empty garment pixels from their neighbours (grey dilation = local max, a few rounds),
  // so holes of the scan do not open pits in the base.
  cv::Mat height = height_in.clone();
  cv::Mat known = (height == height) & (mask > 0);  // NaN != NaN
  for (int round = 0; round < 4 && cv::countNonZero((mask > 0) & ~known) > 0; ++round) {
    cv::Mat tmp = height.clone();
    tmp.setTo(-kBig, ~known);
    cv::Mat grown;
    cv::dilate(tmp, grown, cv::Mat());
    cv::Mat fill = (mask > 0) & ~known & (grown > -kBig / 2);
    grown.copyTo(height, fill);
    known |= fill;
  }
  // Opening = erosion then dilation; outside the garment must not pull the base down.
  cv::Mat work = height.clone();
  work.setTo(kBig, ~known);
  cv::Mat eroded, base;
  cv::erode(work, eroded, Disc(options.base_diameter, pixel_size), {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(kBig));
  eroded.setTo(-kBig, ~known | (eroded > kBig / 2));
  cv::dilate(eroded, base, Disc(options.base_diameter, pixel_size), {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(-kBig));
  // Where the opening is undefined (garment narrower than the disc), fall back to the
  // pixel's own height: relief 0, never a wrinkle.
  cv::Mat undefined = base < -kBig / 2;
  height.copyTo(base, undefined);
  base.setTo(0, ~known);
  Smooth(base, options.base_smoothing, pixel_size);
  cv::Mat relief = height - base;
  relief.setTo(0, ~known);
  Smooth(relief, options.relief_smoothing, pixel_size);
  relief.setTo(std::numeric_limits<float>::quiet_NaN(), ~known);
  return relief;
}

double ReliefNoise(const cv::Mat& relief, const cv::Mat& mask) {
  std::vector<float> v = FiniteValuesInMask(relief, mask);
  if (v.size() < 50) return 0.0;
  const float m = MedianInPlace(v);
  for (float& r : v) r = std::abs(r - m);
  return 1.4826 * MedianInPlace(v);
}

cv::Mat HysteresisRegion(const cv::Mat& relief, const cv::Mat& inner_mask, const HeightDetectorOptions& options) {
  options.Check();
  cv::Mat valid = (relief == relief) & (inner_mask > 0);
  cv::Mat r = relief.clone();
  r.setTo(0, ~valid);
  // Candidate extents: everything above the lowest possible extent threshold.
  const double low = options.extent_fraction * options.seed_height;
  cv::Mat loose = (r >= low) & valid;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(loose, labels, stats, centroids, 8, CV_32S);
  std::vector<float> peak(n, 0.0f);
  for (int y = 0; y < r.rows; ++y)
    for (int x = 0; x < r.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l > 0) peak[l] = std::max(peak[l], r.at<float>(y, x));
    }
  cv::Mat region = cv::Mat::zeros(r.size(), CV_8U);
  for (int y = 0; y < r.rows; ++y)
    for (int x = 0; x < r.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l > 0 && peak[l] >= options.seed_height && r.at<float>(y, x) >= options.extent_fraction * peak[l])
        region.at<std::uint8_t>(y, x) = 255;
    }
  return region;
}

cv::Mat FoldExtentRegion(const cv::Mat& relief, const cv::Mat& inner_mask, const FoldCrests& folds,
                         double pixel_size, const HeightDetectorOptions& options) {
  options.Check();
  cv::Mat region = cv::Mat::zeros(relief.size(), CV_8U);
  if (folds.crests.empty() || cv::countNonZero(folds.crests) == 0) return region;
  // The crest's own peak near every crest pixel: the highest crest relief within extent_reach
  // along the crest (a crest piece is a band a few pixels wide; its edge pixels stand lower
  // than its centre line). Each pixel is judged against the peak at its nearest crest pixel,
  // so a low crease crossing a tall one keeps its own width.
  cv::Mat crest_relief(relief.size(), CV_32F, cv::Scalar(0.0f));
  for (int y = 0; y < relief.rows; ++y)
    for (int x = 0; x < relief.cols; ++x) {
      const float r = relief.at<float>(y, x);
      if (folds.crests.at<std::uint8_t>(y, x) && std::isfinite(r)) crest_relief.at<float>(y, x) = r;
    }
  const int reach = std::max(1, static_cast<int>(std::lround(options.extent_reach / pixel_size)));
  cv::Mat local_peak;
  cv::dilate(crest_relief, local_peak, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * reach + 1, 2 * reach + 1}));
  cv::Mat distance, nearest;
  cv::distanceTransform(~folds.crests, distance, nearest, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<float> peak_of_label(1, 0.0f);
  for (int y = 0; y < relief.rows; ++y)
    for (int x = 0; x < relief.cols; ++x)
      if (folds.crests.at<std::uint8_t>(y, x)) {
        const int l = nearest.at<int>(y, x);
        if (l >= static_cast<int>(peak_of_label.size())) peak_of_label.resize(l + 1, 0.0f);
        peak_of_label[l] = std::max(local_peak.at<float>(y, x), static_cast<float>(folds.threshold));
      }
  const float reach_px = static_cast<float>(options.extent_reach / pixel_size);
  for (int y = 0; y < relief.rows; ++y)
    for (int x = 0; x < relief.cols; ++x) {
      const float r = relief.at<float>(y, x);
      const int l = nearest.at<int>(y, x);
      if (!inner_mask.at<std::uint8_t>(y, x) || !std::isfinite(r) || distance.at<float>(y, x) > reach_px ||
          l >= static_cast<int>(peak_of_label.size()))
        continue;
      if (r >= options.extent_fraction * peak_of_label[l]) region.at<std::uint8_t>(y, x) = 255;
    }
  ApplyFoldGate(region, folds.crests);  // extents connected to their crest only
  return region;
}

DetectorInfo HeightDetector() {
  DetectorInfo d;
  d.name = "height";
  d.describe = [](const PerceptionOptions& o) {
    char buf[384];
    if (o.height.fold_seeds) {
      std::snprintf(buf, sizeof(buf),
                    "relief above the locally flat cloth (opening of the top-view height map, base %g m), "
                    "seeded by fold crests (>= max(%g mm, %g x noise) above both sides at %g cm, peaked, "
                    ">= %g cm long), per crest: extent >= %g x peak (its local crest relief) within %g cm",
                    o.height.base_diameter, 1000.0 * o.fold.min_prominence, o.fold.noise_factor,
                    100.0 * o.fold.far_distance, 100.0 * o.fold.min_crest_length, o.height.extent_fraction,
                    100.0 * o.height.extent_reach);
      return std::string(buf);
    }
    std::snprintf(buf, sizeof(buf),
                  "relief above the locally flat cloth (opening of the top-view height map, base "
                  "%g m), per-wrinkle hysteresis: seed >= %g mm, extent >= %g x peak",
                  o.height.base_diameter, 1000.0 * o.height.seed_height, o.height.extent_fraction);
    return std::string(buf);
  };
  d.thresholds_source = "absolute heights; extent_fraction tuned on datasets/tune";
  d.uses_thresholds = false;  // seed height and extent fraction, not a band on an image
  d.needs_normals = false;  // heights only
  d.uses_relief = true;     // its region stage is the relief's hysteresis
  d.top_view = [](const TopViewInput& in) {
    TopViewOutput out;
    out.shown = in.relief;
    if (in.options.height.fold_seeds) {
      out.region = FoldExtentRegion(in.relief, in.inner_mask, in.folds, in.projection.grid.pixel_size, in.options.height);
    } else {
      // Issue 7's seeds stand above the scan's noise floor as well as seed_height.
      HeightDetectorOptions height = in.options.height;
      height.seed_height = std::max(height.seed_height, in.noise_floor);
      out.region = HysteresisRegion(in.relief, in.inner_mask, height);
    }
    return out;
  };
  return d;
}

}  // namespace ironkit
