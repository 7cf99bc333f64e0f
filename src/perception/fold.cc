#include "perception/fold.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "perception/robust_stats.h"

namespace ironkit {

void FoldOptions::Check() const {
  IRONKIT_CHECK_OPTION(near_distance > 0, "fold.near_distance", near_distance, "> 0 m");
  IRONKIT_CHECK_OPTION(far_distance > near_distance, "fold.far_distance", far_distance, "> fold.near_distance");
  IRONKIT_CHECK_OPTION(directions >= 2 && directions <= 64, "fold.directions", directions, "in [2, 64]");
  IRONKIT_CHECK_OPTION(smoothing >= 0, "fold.smoothing", smoothing, ">= 0 m");
  IRONKIT_CHECK_OPTION(min_prominence > 0, "fold.min_prominence", min_prominence, "> 0 m");
  IRONKIT_CHECK_OPTION(noise_factor >= 0 && std::isfinite(noise_factor), "fold.noise_factor", noise_factor, ">= 0");
  IRONKIT_CHECK_OPTION(max_side_step_ratio >= 0 && std::isfinite(max_side_step_ratio), "fold.max_side_step_ratio",
                       max_side_step_ratio, ">= 0 (0 = no side test)");
  IRONKIT_CHECK_OPTION(min_peak_ratio >= 0 && min_peak_ratio <= 1, "fold.min_peak_ratio", min_peak_ratio, "in [0, 1]");
  IRONKIT_CHECK_OPTION(min_crest_peak_ratio >= 0 && min_crest_peak_ratio <= 1, "fold.min_crest_peak_ratio",
                       min_crest_peak_ratio, "in [0, 1] (0 = off)");
  IRONKIT_CHECK_OPTION(min_crest_length >= 0, "fold.min_crest_length", min_crest_length, ">= 0 m");
  IRONKIT_CHECK_OPTION(outline_reach >= 0, "fold.outline_reach", outline_reach, ">= 0 m");
  IRONKIT_CHECK_OPTION(max_outline_fraction > 0 && max_outline_fraction <= 1, "fold.max_outline_fraction",
                       max_outline_fraction, "in (0, 1]");
}

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Gaussian smoothing that ignores empty pixels (normalised by the smoothed weight), so the
// garment's outline does not pull its height towards 0.
cv::Mat SmoothKnown(const cv::Mat& height, const cv::Mat& known, double sigma_px) {
  cv::Mat value = height.clone();
  value.setTo(0, ~known);
  if (sigma_px <= 0) {
    value.setTo(kNaN, ~known);
    return value;
  }
  cv::Mat weight;
  known.convertTo(weight, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(value, value, {0, 0}, sigma_px, 0, cv::BORDER_CONSTANT);
  cv::GaussianBlur(weight, weight, {0, 0}, sigma_px, 0, cv::BORDER_CONSTANT);
  cv::Mat out = value / cv::max(weight, 1e-6);
  out.setTo(kNaN, ~known);
  return out;
}

}  // namespace

namespace {

// The height map smoothed once (SmoothKnown) and where it is known (garment, not NaN).
struct SmoothedHeight {
  cv::Mat h, known;
};

SmoothedHeight Smooth(const cv::Mat& height, const cv::Mat& mask, double pixel_size, const FoldOptions& options) {
  options.Check();
  IRONKIT_CHECK(pixel_size > 0, "FoldProminence: pixel size must be > 0");
  SmoothedHeight s;
  s.known = (height == height) & (mask > 0);  // NaN != NaN
  s.h = SmoothKnown(height, s.known, options.smoothing / pixel_size);
  return s;
}

// Prominence at one distance, best over the directions (NaN where no direction has both sides
// on the garment), with the two sides' difference and the index of that best direction.
struct ProminenceMaps {
  cv::Mat best, side_step, direction;
};

ProminenceMaps Prominence(const SmoothedHeight& s, double pixel_size, double distance, const FoldOptions& options) {
  const cv::Mat& h = s.h;
  ProminenceMaps m;
  m.best = cv::Mat(h.size(), CV_32F, cv::Scalar(-std::numeric_limits<float>::infinity()));
  m.side_step = cv::Mat(h.size(), CV_32F, cv::Scalar(0.0f));  // |a - b| in the best direction
  m.direction = cv::Mat(h.size(), CV_8U, cv::Scalar(0));
  const double steps = distance / pixel_size;
  for (int k = 0; k < options.directions; ++k) {
    const double angle = M_PI * k / options.directions;
    const int dx = static_cast<int>(std::lround(steps * std::cos(angle)));
    const int dy = static_cast<int>(std::lround(steps * std::sin(angle)));
    if (dx == 0 && dy == 0) continue;
    for (int y = 0; y < h.rows; ++y) {
      const int ya = y - dy, yb = y + dy;
      if (ya < 0 || yb < 0 || ya >= h.rows || yb >= h.rows) continue;
      const float* row = h.ptr<float>(y);
      const float* ra = h.ptr<float>(ya);
      const float* rb = h.ptr<float>(yb);
      float* out = m.best.ptr<float>(y);
      float* step = m.side_step.ptr<float>(y);
      std::uint8_t* dir = m.direction.ptr<std::uint8_t>(y);
      for (int x = 0; x < h.cols; ++x) {
        const int xa = x - dx, xb = x + dx;
        if (xa < 0 || xb < 0 || xa >= h.cols || xb >= h.cols) continue;
        const float c = row[x], a = ra[xa], b = rb[xb];
        if (!(c == c) || !(a == a) || !(b == b)) continue;  // both sides on the garment
        const float p = c - std::max(a, b);
        if (p > out[x]) {
          out[x] = p;
          step[x] = std::abs(a - b);
          dir[x] = static_cast<std::uint8_t>(k);
        }
      }
    }
  }
  m.best.setTo(kNaN, (m.best == -std::numeric_limits<float>::infinity()) | ~s.known);
  return m;
}

// The side test in the fold's own across direction (the best one): a narrow bulge seen along a
// layer's edge is a ridge, seen across it a step. Where the sides differ by more than
// side_step_ratio x the prominence, the prominence is at most 0 (<= 0: no side test).
cv::Mat WithSideTest(const ProminenceMaps& m, double side_step_ratio) {
  cv::Mat p = m.best.clone();
  if (side_step_ratio > 0)
    for (int y = 0; y < p.rows; ++y)
      for (int x = 0; x < p.cols; ++x) {
        float& v = p.at<float>(y, x);
        if (std::isfinite(v) && m.side_step.at<float>(y, x) > side_step_ratio * std::max(v, 0.0f)) v = std::min(v, 0.0f);
      }
  return p;
}

// Prominence at distance along each pixel's given direction (NaN where a side is off the garment).
cv::Mat AlongDirection(const SmoothedHeight& s, double pixel_size, double distance, const FoldOptions& options,
                       const cv::Mat& direction) {
  const cv::Mat& h = s.h;
  cv::Mat out(h.size(), CV_32F, cv::Scalar(kNaN));
  const double steps = distance / pixel_size;
  for (int y = 0; y < h.rows; ++y)
    for (int x = 0; x < h.cols; ++x) {
      const double angle = M_PI * direction.at<std::uint8_t>(y, x) / options.directions;
      const int dx = static_cast<int>(std::lround(steps * std::cos(angle)));
      const int dy = static_cast<int>(std::lround(steps * std::sin(angle)));
      const int xa = x - dx, xb = x + dx, ya = y - dy, yb = y + dy;
      if (xa < 0 || xb < 0 || ya < 0 || yb < 0 || xa >= h.cols || xb >= h.cols || ya >= h.rows || yb >= h.rows) continue;
      const float c = h.at<float>(y, x), a = h.at<float>(ya, xa), b = h.at<float>(yb, xb);
      if (c == c && a == a && b == b) out.at<float>(y, x) = c - std::max(a, b);
    }
  return out;
}

}  // namespace

cv::Mat FoldProminence(const cv::Mat& height, const cv::Mat& mask, double pixel_size, double distance,
                       const FoldOptions& options, double side_step_ratio) {
  const SmoothedHeight s = Smooth(height, mask, pixel_size, options);
  return WithSideTest(Prominence(s, pixel_size, distance, options), side_step_ratio);
}

double FoldNoise(const cv::Mat& prominence, const cv::Mat& mask) {
  std::vector<float> v = FiniteValuesInMask(prominence, mask);
  if (v.size() < 50) return 0.0;
  const float median = MedianInPlace(v);
  // Below the median only: crests (a minority, but on a crumpled shirt a large one) sit above.
  std::vector<float> below;
  for (float p : v)
    if (p <= median) below.push_back(median - p);
  if (below.empty()) return 0.0;
  return 1.4826 * MedianInPlace(below);
}

FoldCrests FindFoldCrests(const cv::Mat& height, const cv::Mat& mask, const cv::Mat& inner_mask,
                          double pixel_size, const FoldOptions& options, double other_noise) {
  FoldCrests out;
  // The height map is smoothed once; the far prominence is measured once, its noise from every
  // direction (skipping lopsided ones would bias noise upwards), the crests after the side test.
  const SmoothedHeight smoothed = Smooth(height, mask, pixel_size, options);
  const ProminenceMaps far = Prominence(smoothed, pixel_size, options.far_distance, options);
  out.noise = FoldNoise(far.best, inner_mask);
  if (other_noise > 0) out.noise = std::min(out.noise, other_noise);
  out.prominence = WithSideTest(far, options.max_side_step_ratio);
  const cv::Mat along = options.min_crest_peak_ratio > 0
                            ? AlongDirection(smoothed, pixel_size, options.near_distance, options, far.direction)
                            : cv::Mat();
  const cv::Mat near = options.min_peak_ratio > 0
                           ? Prominence(smoothed, pixel_size, options.near_distance, options).best
                           : cv::Mat();
  out.threshold = std::max(options.min_prominence, options.noise_factor * out.noise);
  cv::Mat candidate = cv::Mat::zeros(height.size(), CV_8U);
  for (int y = 0; y < height.rows; ++y)
    for (int x = 0; x < height.cols; ++x) {
      const float p = out.prominence.at<float>(y, x);
      if (inner_mask.at<std::uint8_t>(y, x) && p >= out.threshold &&
          (options.min_peak_ratio <= 0 || near.at<float>(y, x) >= options.min_peak_ratio * p))
        candidate.at<std::uint8_t>(y, x) = 255;
    }
  // Distance to the garment's outline (the image border counts as outside).
  cv::Mat padded, outline_distance;
  cv::copyMakeBorder(mask > 0, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::distanceTransform(padded, outline_distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const float reach_px = static_cast<float>(options.outline_reach / pixel_size);
  // Elongation: the longer side of each crest piece's minimum-area rectangle.
  // Pieces are grouped across one-pixel gaps (a 3x3 dilation): a single depth frame's sparse
  // top view leaves holes along a crease (measured: the simulated walkthrough frames' crests
  // all broke into pieces under 3 cm).
  cv::Mat grouped, labels;
  cv::dilate(candidate, grouped, cv::Mat());
  const int n = cv::connectedComponents(grouped, labels, 8, CV_32S);
  std::vector<std::vector<cv::Point2f>> pieces(n);
  std::vector<std::vector<float>> peak_ratios(n);  // near (along the fold's across direction) / far
  std::vector<int> near_outline(n, 0);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (const int l = candidate.at<std::uint8_t>(y, x) ? labels.at<int>(y, x) : 0) {
        pieces[l].emplace_back(x, y);
        if (outline_distance.at<float>(y + 1, x + 1) <= reach_px) ++near_outline[l];
        if (!along.empty()) {
          const float p = out.prominence.at<float>(y, x), a = along.at<float>(y, x);
          peak_ratios[l].push_back(a == a && p > 0 ? a / p : 0.0f);
        }
      }
  std::vector<char> keep(n, 0);
  for (int l = 1; l < n; ++l) {
    const cv::RotatedRect box = cv::minAreaRect(pieces[l]);
    const double length = (std::max(box.size.width, box.size.height) + 1.0) * pixel_size;
    const bool along_outline = options.outline_reach > 0 &&
                               near_outline[l] > options.max_outline_fraction * static_cast<double>(pieces[l].size());
    bool peaked = true;
    if (options.min_crest_peak_ratio > 0 && !peak_ratios[l].empty()) {
      std::vector<float>& r = peak_ratios[l];
      const std::size_t k = static_cast<std::size_t>(0.9 * static_cast<double>(r.size() - 1));
      std::nth_element(r.begin(), r.begin() + k, r.end());
      peaked = r[k] >= options.min_crest_peak_ratio;
    }
    keep[l] = length >= options.min_crest_length && !along_outline && peaked;
  }
  out.crests = cv::Mat::zeros(height.size(), CV_8U);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (candidate.at<std::uint8_t>(y, x) && keep[labels.at<int>(y, x)]) out.crests.at<std::uint8_t>(y, x) = 255;
  return out;
}

int ApplyFoldGate(cv::Mat& region, const cv::Mat& crests) {
  cv::Mat labels;
  const int n = cv::connectedComponents(region, labels, 8, CV_32S);
  std::vector<char> keep(n, 0);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (crests.at<std::uint8_t>(y, x)) keep[labels.at<int>(y, x)] = 1;
  keep[0] = 0;
  int kept = 0;
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (!keep[labels.at<int>(y, x)]) region.at<std::uint8_t>(y, x) = 0;
  for (int l = 1; l < n; ++l) kept += keep[l];
  return kept;
}

}  // namespace ironkit
