#include "perception/region.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "perception/fold.h"

namespace ironkit {

namespace {
constexpr int kMaxMorphologyPx = 255;  // structuring elements past this only cost time
}  // namespace

void RegionOptions::Check() const {
  IRONKIT_CHECK_OPTION(dilation_size_px >= 1 && dilation_size_px <= kMaxMorphologyPx, "region.dilation_size_px",
                       dilation_size_px, "in [1, 255] px");
  IRONKIT_CHECK_OPTION(erosion_size_px >= 1 && erosion_size_px <= kMaxMorphologyPx, "region.erosion_size_px",
                       erosion_size_px, "in [1, 255] px");
  IRONKIT_CHECK_OPTION(lower_threshold < upper_threshold, "region.lower_threshold", lower_threshold,
                       "< region.upper_threshold");
  IRONKIT_CHECK_OPTION(min_normalization_span >= 0, "region.min_normalization_span", min_normalization_span, ">= 0");
  IRONKIT_CHECK_OPTION(min_blob_relief >= 0, "region.min_blob_relief", min_blob_relief, ">= 0");
  IRONKIT_CHECK_OPTION(edge_band_m >= 0 && edge_band_m <= 1, "region.edge_band_m", edge_band_m, "in [0, 1] m");
  IRONKIT_CHECK_OPTION(max_edge_fraction > 0 && max_edge_fraction <= 1, "region.max_edge_fraction",
                       max_edge_fraction, "in (0, 1]");
  IRONKIT_CHECK_OPTION(noise_factor >= 0 && std::isfinite(noise_factor), "region.noise_factor", noise_factor, ">= 0 (0 = fixed thresholds)");
  IRONKIT_CHECK_OPTION(min_blob_area_m2 >= 0, "region.min_blob_area_m2", min_blob_area_m2, ">= 0");
}

cv::Mat InnerMask(const cv::Mat& mask, const RegionOptions& options) {
  const auto disc = [](int size) {
    return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(size, size));
  };
  // Pad so the erosion treats outside the image as background and dilation does not clip.
  const int pad = std::max(options.dilation_size_px, options.erosion_size_px) + 1;
  cv::Mat padded;
  cv::copyMakeBorder(mask, padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat dilated, eroded;
  cv::dilate(padded, dilated, disc(options.dilation_size_px));
  cv::erode(dilated, eroded, disc(options.erosion_size_px), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  return eroded(cv::Rect(pad, pad, mask.cols, mask.rows)).clone();
}

cv::Mat NormalizeOverMask(const cv::Mat& values, const cv::Mat& inner_mask, const RegionOptions& options) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(values.size(), CV_32F, cv::Scalar(nan));
  float lo = std::numeric_limits<float>::max(), hi = -lo;
  for (int r = 0; r < values.rows; ++r)
    for (int c = 0; c < values.cols; ++c) {
      const float v = values.at<float>(r, c);
      if (!std::isfinite(v)) continue;
      // Authors: the maximum over the whole image, the minimum over the mask.
      if (options.authors_min_max) hi = std::max(hi, v);
      if (!inner_mask.at<std::uint8_t>(r, c)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (lo > hi) return out;
  const bool minmax = options.normalization == RegionOptions::Normalization::kMinMax;
  const float span = std::max(hi - lo, static_cast<float>(options.min_normalization_span));
  for (int r = 0; r < values.rows; ++r)
    for (int c = 0; c < values.cols; ++c) {
      const float v = values.at<float>(r, c);
      if (!inner_mask.at<std::uint8_t>(r, c) || !std::isfinite(v)) continue;
      out.at<float>(r, c) = !minmax ? v : (span > 0 ? 1.0f - (hi - v) / span : 1.0f);
    }
  return out;
}

namespace {
// Keeps the 8-connected blobs of raw (CV_8U 0/255) of at least min_blob_pixels pixels.
cv::Mat KeepBlobsOfArea(const cv::Mat& raw, int min_blob_pixels, int* blobs) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(raw, labels, stats, centroids, 8, CV_32S);
  cv::Mat region = cv::Mat::zeros(raw.size(), CV_8U);
  int kept = 0;
  std::vector<char> keep(n, 0);
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= min_blob_pixels) {
      keep[i] = 1;
      ++kept;
    }
  for (int r = 0; r < region.rows; ++r)
    for (int c = 0; c < region.cols; ++c)
      if (keep[labels.at<int>(r, c)]) region.at<std::uint8_t>(r, c) = 255;
  if (blobs) *blobs = kept;
  return region;
}
}  // namespace

cv::Mat ThresholdRegion(const cv::Mat& normalized, const cv::Mat& inner_mask, double lower, double upper,
                        int min_blob_pixels, int* blobs) {
  cv::Mat raw = cv::Mat::zeros(normalized.size(), CV_8U);
  for (int r = 0; r < normalized.rows; ++r)
    for (int c = 0; c < normalized.cols; ++c) {
      const float v = normalized.at<float>(r, c);
      if (inner_mask.at<std::uint8_t>(r, c) && std::isfinite(v) && v > lower && v < upper)
        raw.at<std::uint8_t>(r, c) = 255;
    }
  return KeepBlobsOfArea(raw, min_blob_pixels, blobs);
}

namespace {
// Clears the pixels of the components of `labels` (connectedComponents of region) whose keep
// flag is 0 (label 0, the background, stays 0); returns the components kept.
int KeepComponents(cv::Mat& region, const cv::Mat& labels, const std::vector<char>& keep) {
  for (int r = 0; r < labels.rows; ++r)
    for (int c = 0; c < labels.cols; ++c)
      if (!keep[labels.at<int>(r, c)]) region.at<std::uint8_t>(r, c) = 0;
  return static_cast<int>(std::count(keep.begin() + 1, keep.end(), 1));
}
}  // namespace

int ApplyReliefGate(cv::Mat& region, const cv::Mat& relief, double min_relief) {
  cv::Mat labels;
  const int n = cv::connectedComponents(region, labels, 8, CV_32S);
  std::vector<float> peak(n, 0.0f);
  for (int r = 0; r < labels.rows; ++r)
    for (int c = 0; c < labels.cols; ++c) {
      const int l = labels.at<int>(r, c);
      const float v = relief.at<float>(r, c);
      if (l > 0 && std::isfinite(v)) peak[l] = std::max(peak[l], v);
    }
  std::vector<char> keep(n, 0);
  for (int l = 1; l < n; ++l) keep[l] = peak[l] >= min_relief;
  return KeepComponents(region, labels, keep);
}

int ApplyEdgeBandGate(cv::Mat& region, const cv::Mat& inner_mask, double band_px, double max_fraction) {
  // Distance of each inner-mask pixel to the nearest pixel outside it (the image border counts
  // as outside).
  cv::Mat padded, dist;
  cv::copyMakeBorder(inner_mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::distanceTransform(padded, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::Mat labels;
  const int n = cv::connectedComponents(region, labels, 8, CV_32S);
  std::vector<int> size(n, 0), at_edge(n, 0);
  for (int r = 0; r < labels.rows; ++r)
    for (int c = 0; c < labels.cols; ++c) {
      const int l = labels.at<int>(r, c);
      if (l == 0) continue;
      ++size[l];
      if (dist.at<float>(r + 1, c + 1) <= band_px) ++at_edge[l];
    }
  std::vector<char> keep(n, 0);
  for (int l = 1; l < n; ++l) keep[l] = at_edge[l] < max_fraction * size[l];
  return KeepComponents(region, labels, keep);
}

namespace {
int MinBlobPixels(double pixel_size, const RegionOptions& options) {
  return std::max(1, pixel_size > 0 ? static_cast<int>(std::ceil(options.min_blob_area_m2 / (pixel_size * pixel_size))) : 1);
}

// The gates after the minimum area, in place; returns the blobs kept.
int ApplyBlobGates(cv::Mat& region, int kept, const cv::Mat& inner_mask, const cv::Mat& relief, double pixel_size,
                   const RegionOptions& options, const cv::Mat& fold_crests) {
  if (options.min_blob_relief > 0 && !relief.empty() && kept > 0)
    kept = ApplyReliefGate(region, relief, options.min_blob_relief);
  if (options.edge_band_m > 0 && pixel_size > 0 && kept > 0)
    kept = ApplyEdgeBandGate(region, inner_mask, options.edge_band_m / pixel_size, options.max_edge_fraction);
  if (options.fold_gate && !fold_crests.empty() && kept > 0) kept = ApplyFoldGate(region, fold_crests);
  return kept;
}
}  // namespace

cv::Mat WrinkleRegion(const cv::Mat& values, const cv::Mat& inner_mask, double lower, double upper,
                      const cv::Mat& relief, double pixel_size, const RegionOptions& options, int* blobs,
                      const cv::Mat& fold_crests) {
  int kept = 0;
  cv::Mat region = ThresholdRegion(values, inner_mask, lower, upper, MinBlobPixels(pixel_size, options), &kept);
  kept = ApplyBlobGates(region, kept, inner_mask, relief, pixel_size, options, fold_crests);
  if (blobs) *blobs = kept;
  return region;
}

cv::Mat GateBlobs(const cv::Mat& region_in, const cv::Mat& inner_mask, const cv::Mat& relief, double pixel_size,
                  const RegionOptions& options, int* blobs, const cv::Mat& fold_crests) {
  cv::Mat raw;
  cv::bitwise_and(region_in, inner_mask, raw);
  int kept = 0;
  cv::Mat region = KeepBlobsOfArea(raw, MinBlobPixels(pixel_size, options), &kept);
  kept = ApplyBlobGates(region, kept, inner_mask, relief, pixel_size, options, fold_crests);
  if (blobs) *blobs = kept;
  return region;
}

cv::Mat LargestBlobFilled(const cv::Mat& binary) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::Mat out = cv::Mat::zeros(binary.size(), CV_8U);
  if (contours.empty()) return out;
  std::size_t best = 0;
  double best_area = -1;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    // Area by pixel count of the filled contour (contourArea is 0 for 1-pixel-wide blobs).
    const double a = cv::contourArea(contours[i]) + static_cast<double>(contours[i].size());
    if (a > best_area) {
      best_area = a;
      best = i;
    }
  }
  cv::drawContours(out, contours, static_cast<int>(best), cv::Scalar(255), cv::FILLED);
  return out;
}

Region PrepareRegion(const cv::Mat& values, const cv::Mat& mask, const RegionOptions& options) {
  options.Check();
  Region out;
  out.inner_mask = InnerMask(mask, options);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(out.inner_mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (!contours.empty()) {
    out.contour = *std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
      return cv::contourArea(a) < cv::contourArea(b);
    });
  }
  out.normalized = NormalizeOverMask(values, out.inner_mask, options);
  return out;
}

Region ExtractWrinkleRegion(const cv::Mat& values, const cv::Mat& mask, double pixel_size,
                            const RegionOptions& options) {
  Region out = PrepareRegion(values, mask, options);
  out.region = ThresholdRegion(out.normalized, out.inner_mask, options.lower_threshold, options.upper_threshold,
                               MinBlobPixels(pixel_size, options), &out.blobs);
  out.largest_blob = LargestBlobFilled(out.region);
  return out;
}

}  // namespace ironkit
