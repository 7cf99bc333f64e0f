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

std::vector<std::uint32_t> GrowOverhangByGeometry(const std::vector<Vec3f>& points_board, const Outline& outline,
                                                  const std::vector<std::uint32_t>& garment,
                                                  const GeometricOverhangOptions& options) {
  options.Check();
  if (garment.empty() || outline.mask.empty()) return garment;
  // Top-view grid: 5 mm cells over the garment's extent plus the reach.
  constexpr double kCell = 0.005;
  float xmin = 1e30f, ymin = 1e30f, xmax = -1e30f, ymax = -1e30f;
  for (std::uint32_t i : garment) {
    xmin = std::min(xmin, points_board[i].x()), xmax = std::max(xmax, points_board[i].x());
    ymin = std::min(ymin, points_board[i].y()), ymax = std::max(ymax, points_board[i].y());
  }
  const double pad = options.reach + 2 * kCell;
  const double x0 = xmin - pad, y0 = ymin - pad;
  const double cols_d = (xmax - x0 + pad) / kCell + 1, rows_d = (ymax - y0 + pad) / kCell + 1;
  if (cols_d * rows_d > 5e7) return garment;
  const int cols = static_cast<int>(cols_d), rows = static_cast<int>(rows_d);
  const auto cell_of = [&](const Vec3f& p, int* c, int* r) {
    *c = static_cast<int>(std::floor((p.x() - x0) / kCell)), *r = static_cast<int>(std::floor((p.y() - y0) / kCell));
    return *c >= 0 && *r >= 0 && *c < cols && *r < rows;
  };
  cv::Mat near_garment = cv::Mat::zeros(rows, cols, CV_8U), tall = cv::Mat::zeros(rows, cols, CV_8U);
  int c = 0, r = 0;
  for (std::uint32_t i : garment)
    if (cell_of(points_board[i], &c, &r)) near_garment.at<std::uint8_t>(r, c) = 255;
  const int reach = static_cast<int>(std::ceil(options.reach / kCell));
  cv::dilate(near_garment, near_garment, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * reach + 1, 2 * reach + 1}));
  for (const Vec3f& p : points_board)
    if (p.z() > options.tall_height && cell_of(p, &c, &r)) tall.at<std::uint8_t>(r, c) = 255;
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
    if (!cell_of(p, &c, &r) || !near_garment.at<std::uint8_t>(r, c) || tall.at<std::uint8_t>(r, c)) continue;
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
