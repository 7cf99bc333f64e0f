#include "perception/board_outline.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/check.h"

namespace ironkit {

void OutlineOptions::Check() const {
  IRONKIT_CHECK_OPTION(cell > 1e-4 && std::isfinite(cell), "outline.cell", cell, "in (1e-4, inf) m");
  IRONKIT_CHECK_OPTION(min_strip_width >= 0 && std::isfinite(min_strip_width), "outline.min_strip_width",
                       min_strip_width, ">= 0 m");
}

bool Outline::Contains(double x, double y) const {
  const int c = static_cast<int>(std::floor((x - x0) / cell)), r = static_cast<int>(std::floor((y - y0) / cell));
  return r >= 0 && c >= 0 && r < mask.rows && c < mask.cols && mask.at<std::uint8_t>(r, c) != 0;
}

Outline MakeOutline(const std::vector<Eigen::Vector2f>& xy, const OutlineOptions& options) {
  options.Check();
  Outline out;
  out.cell = options.cell;
  if (xy.empty()) return out;
  Eigen::Vector2f lo = xy.front(), hi = xy.front();
  for (const auto& p : xy) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double pad = options.cell * 4;
  out.x0 = lo.x() - pad;
  out.y0 = lo.y() - pad;
  const double cols_d = (hi.x() - out.x0 + pad) / options.cell + 1, rows_d = (hi.y() - out.y0 + pad) / options.cell + 1;
  // A plane in a room is at most tens of metres wide; refuse to allocate for absurd extents.
  IRONKIT_CHECK(cols_d * rows_d < 4e7, "plane outline of ", cols_d, " x ", rows_d, " cells of ", options.cell,
                " m is too large (coordinates out of range?)");
  const int cols = static_cast<int>(cols_d), rows = static_cast<int>(rows_d);
  cv::Mat mask = cv::Mat::zeros(rows, cols, CV_8U);
  for (const auto& p : xy) {
    const int c = static_cast<int>((p.x() - out.x0) / options.cell), r = static_cast<int>((p.y() - out.y0) / options.cell);
    mask.at<std::uint8_t>(r, c) = 255;
  }
  // Close the sampling gaps (one empty cell between points), then cut thin strips off.
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  const int strip = static_cast<int>(std::lround(options.min_strip_width / options.cell)) | 1;
  if (strip >= 3) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {strip, strip}));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  out.mask = cv::Mat::zeros(rows, cols, CV_8U);
  if (contours.empty()) return out;
  const auto largest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
  cv::drawContours(out.mask, contours, static_cast<int>(largest - contours.begin()), cv::Scalar(255), cv::FILLED);
  out.area_m2 = cv::countNonZero(out.mask) * options.cell * options.cell;
  const cv::RotatedRect box = cv::minAreaRect(*largest);
  out.long_side = (std::max(box.size.width, box.size.height) + 1) * options.cell;
  out.short_side = (std::min(box.size.width, box.size.height) + 1) * options.cell;
  return out;
}

std::vector<std::uint32_t> GarmentCandidates(const std::vector<Vec3f>& points_board, const Outline& outline,
                                             double min_height, double max_height, double tall_height,
                                             double skirt_height, std::size_t* excluded_tall) {
  std::vector<std::uint32_t> out;
  if (outline.mask.empty()) return out;
  // Cells with something tall above them, grown by one cell (the object's skirt).
  cv::Mat tall = cv::Mat::zeros(outline.mask.size(), CV_8U);
  const auto cell_of = [&](const Vec3f& p, int* c, int* r) {
    *c = static_cast<int>(std::floor((p.x() - outline.x0) / outline.cell));
    *r = static_cast<int>(std::floor((p.y() - outline.y0) / outline.cell));
    return *r >= 0 && *c >= 0 && *r < tall.rows && *c < tall.cols;
  };
  int c = 0, r = 0;
  for (const Vec3f& p : points_board)
    if (p.z() > max_height && p.z() < tall_height && cell_of(p, &c, &r)) tall.at<std::uint8_t>(r, c) = 255;
  cv::dilate(tall, tall, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  if (skirt_height > 0 && cv::countNonZero(tall) > 0) {
    // The body of a compact object (an iron, a bottle): raised cells reached from its tall
    // cells through raised cells, at most kSkirtReach away. Only compact objects seed it: a
    // wall or a person at the table's edge is tall too, and a flood from it took most of a
    // folded blanket (raised 1-3 cm) with it (real uc3m frames: 20k-140k garment points lost).
    constexpr double kSkirtReach = 0.15;    // m; an iron's sole reaches about 12 cm from its handle
    constexpr double kCompactArea = 0.06;   // m^2 of tall cells at most
    constexpr double kCompactExtent = 0.4;  // m, longest side of their bounding box at most
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(tall, labels, stats, centroids, 8, CV_32S);
    cv::Mat seeds = cv::Mat::zeros(tall.size(), CV_8U);
    for (int k = 1; k < n; ++k) {
      const double area = stats.at<int>(k, cv::CC_STAT_AREA) * outline.cell * outline.cell;
      const double extent = std::max(stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT)) * outline.cell;
      if (area <= kCompactArea && extent <= kCompactExtent) seeds.setTo(255, labels == k);
    }
    cv::Mat raised = cv::Mat::zeros(tall.size(), CV_8U);
    for (const Vec3f& p : points_board)
      if (p.z() >= skirt_height && p.z() <= max_height && cell_of(p, &c, &r)) raised.at<std::uint8_t>(r, c) = 255;
    const cv::Mat step = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
    const int rounds = static_cast<int>(std::lround(kSkirtReach / outline.cell));
    cv::Mat grown = seeds.clone();
    for (int k = 0; k < rounds && cv::countNonZero(grown) > 0; ++k) {
      cv::Mat next;
      cv::dilate(grown, next, step);
      next = (next & raised) | seeds;
      if (cv::countNonZero(next != grown) == 0) break;
      grown = next;
    }
    tall |= grown;
  }
  std::size_t excluded = 0;
  for (std::size_t i = 0; i < points_board.size(); ++i) {
    const Vec3f& p = points_board[i];
    if (p.z() < min_height || p.z() > max_height || !cell_of(p, &c, &r) || !outline.mask.at<std::uint8_t>(r, c)) continue;
    if (tall.at<std::uint8_t>(r, c)) {
      ++excluded;
      continue;
    }
    out.push_back(static_cast<std::uint32_t>(i));
  }
  if (excluded_tall) *excluded_tall = excluded;
  return out;
}

}  // namespace ironkit
