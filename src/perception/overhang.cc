#include "perception/overhang.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "perception/euclidean_cluster.h"

namespace ironkit {

void GeometricOverhangOptions::Check() const {
  IRONKIT_CHECK_OPTION(depth > 0 && std::isfinite(depth), "overhang.depth", depth, "> 0 m");
  IRONKIT_CHECK_OPTION(reach > 0 && reach < 1, "overhang.reach", reach, "in (0, 1) m");
  IRONKIT_CHECK_OPTION(edge_band >= 0 && edge_band < 1, "overhang.edge_band", edge_band, "in [0, 1) m");
  IRONKIT_CHECK_OPTION(tall_height > 0 && std::isfinite(tall_height), "overhang.tall_height", tall_height, "> 0 m");
  IRONKIT_CHECK_OPTION(min_drop >= 0 && min_drop < depth, "overhang.min_drop", min_drop, "in [0, depth) m");
  IRONKIT_CHECK_OPTION(tolerance > 0 && std::isfinite(tolerance), "overhang.tolerance", tolerance, "> 0 m");
  IRONKIT_CHECK_OPTION(min_cluster_size >= 1, "overhang.min_cluster_size", min_cluster_size, ">= 1");
}

bool Footprint::CellOf(const Vec3f& p, int* col, int* row) const {
  *col = static_cast<int>(std::floor((p.x() - x0) / cell)), *row = static_cast<int>(std::floor((p.y() - y0) / cell));
  return *col >= 0 && *row >= 0 && *col < mask.cols && *row < mask.rows;
}

bool Footprint::Contains(const Vec3f& p) const {
  int col = 0, row = 0;
  return CellOf(p, &col, &row) && mask.at<std::uint8_t>(row, col) != 0;
}

Footprint MakeFootprint(const std::vector<Vec3f>& points, const std::vector<std::uint32_t>& subset, double cell,
                        double radius, bool square) {
  Footprint f;
  f.cell = cell;
  if (subset.empty()) return f;
  float xmin = 1e30f, ymin = 1e30f, xmax = -1e30f, ymax = -1e30f;
  for (std::uint32_t i : subset) {
    xmin = std::min(xmin, points[i].x()), xmax = std::max(xmax, points[i].x());
    ymin = std::min(ymin, points[i].y()), ymax = std::max(ymax, points[i].y());
  }
  const double pad = radius + 2 * cell;
  f.x0 = xmin - pad, f.y0 = ymin - pad;
  const double cols_d = (xmax - f.x0 + pad) / cell + 1, rows_d = (ymax - f.y0 + pad) / cell + 1;
  if (cols_d * rows_d > 5e7) return f;
  f.mask = cv::Mat::zeros(static_cast<int>(rows_d), static_cast<int>(cols_d), CV_8U);
  int c = 0, r = 0;
  for (std::uint32_t i : subset)
    if (f.CellOf(points[i], &c, &r)) f.mask.at<std::uint8_t>(r, c) = 255;
  const int reach = static_cast<int>(std::ceil(radius / cell - 1e-9));
  cv::dilate(f.mask, f.mask,
             cv::getStructuringElement(square ? cv::MORPH_RECT : cv::MORPH_ELLIPSE, {2 * reach + 1, 2 * reach + 1}));
  return f;
}

std::vector<std::uint32_t> GrowOverhangByGeometry(const std::vector<Vec3f>& points_board, const Outline& outline,
                                                  const std::vector<std::uint32_t>& garment,
                                                  const GeometricOverhangOptions& options) {
  options.Check();
  if (garment.empty() || outline.mask.empty()) return garment;
  // Top-view grid: 5 mm cells over the garment's extent plus the reach.
  const Footprint near_garment = MakeFootprint(points_board, garment, 0.005, options.reach);
  if (near_garment.mask.empty()) return garment;
  cv::Mat tall = cv::Mat::zeros(near_garment.mask.size(), CV_8U);
  int c = 0, r = 0;
  for (const Vec3f& p : points_board)
    if (p.z() > options.tall_height && near_garment.CellOf(p, &c, &r)) tall.at<std::uint8_t>(r, c) = 255;
  cv::dilate(tall, tall, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  // The outline shrunk by the edge band: below it lie the board's underside and its legs.
  cv::Mat inner = outline.mask;
  const int band = static_cast<int>(std::lround(options.edge_band / outline.cell));
  if (band > 0) cv::erode(outline.mask, inner, cv::getStructuringElement(cv::MORPH_RECT, {2 * band + 1, 2 * band + 1}));
  const auto under_board = [&](const Vec3f& p) {
    const int oc = static_cast<int>(std::floor((p.x() - outline.x0) / outline.cell));
    const int orow = static_cast<int>(std::floor((p.y() - outline.y0) / outline.cell));
    return orow >= 0 && oc >= 0 && orow < inner.rows && oc < inner.cols && inner.at<std::uint8_t>(orow, oc) != 0;
  };
  std::vector<char> in_garment(points_board.size(), 0);
  for (std::uint32_t i : garment) in_garment[i] = 1;
  std::vector<std::uint32_t> below;
  for (std::size_t i = 0; i < points_board.size(); ++i) {
    const Vec3f& p = points_board[i];
    if (in_garment[i] || p.z() >= 0.0f || p.z() < -options.depth) continue;
    if (!near_garment.CellOf(p, &c, &r) || !near_garment.mask.at<std::uint8_t>(r, c) || tall.at<std::uint8_t>(r, c))
      continue;
    if (under_board(p)) continue;
    below.push_back(static_cast<std::uint32_t>(i));
  }
  // Whole connected pieces, each kept when it reaches below min_drop: a sheet of cloth (and the
  // strip of board side beside it) is one piece; the side next to a garment that only lies
  // near the edge is a piece of its own, no deeper than the board.
  std::vector<std::uint32_t> grown = garment;
  for (int piece = 0; piece < 32 && !below.empty(); ++piece) {
    const std::vector<std::uint32_t> part = LargestEuclideanCluster(points_board, below, options.tolerance, 20);
    if (part.empty()) break;
    float low = 0.0f;
    for (std::uint32_t i : part) low = std::min(low, points_board[i].z());
    if (low <= -options.min_drop) grown.insert(grown.end(), part.begin(), part.end());
    std::vector<std::uint32_t> rest;
    std::set_difference(below.begin(), below.end(), part.begin(), part.end(), std::back_inserter(rest));
    below.swap(rest);
  }
  if (grown.size() == garment.size()) return garment;
  std::sort(grown.begin(), grown.end());
  std::vector<std::uint32_t> out = LargestEuclideanCluster(points_board, grown, options.tolerance, options.min_cluster_size);
  // The garment itself always stays, whole (it may be in pieces the cleanup would drop).
  std::vector<std::uint32_t> merged;
  std::set_union(out.begin(), out.end(), garment.begin(), garment.end(), std::back_inserter(merged));
  return merged;
}

}  // namespace ironkit
