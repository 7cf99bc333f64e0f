#include "perception/segmentation.h"

#include <opencv2/imgproc.hpp>


#include <algorithm>
#include <limits>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "core/check.h"
#include "core/log.h"
#include "core/timer.h"
#include "perception/color.h"
#include "perception/euclidean_cluster.h"
#include "perception/kmeans.h"
#include "perception/overhang.h"

namespace ironkit {

void SegmentationOptions::Check() const {
  IRONKIT_CHECK_OPTION(clusters >= 2 && clusters <= 100, "segmentation.clusters", clusters, "in [2, 100]");
  IRONKIT_CHECK_OPTION(spatial_weight >= 0, "segmentation.spatial_weight", spatial_weight, ">= 0");
  IRONKIT_CHECK_OPTION(colour_weight >= 0, "segmentation.colour_weight", colour_weight, ">= 0");
  // Upper bounds keep the work finite (k-means costs attempts x iterations passes).
  IRONKIT_CHECK_OPTION(attempts >= 1 && attempts <= 1000, "segmentation.attempts", attempts, "in [1, 1000]");
  IRONKIT_CHECK_OPTION(max_iterations >= 1 && max_iterations <= 100000, "segmentation.max_iterations", max_iterations,
                       "in [1, 100000]");
  IRONKIT_CHECK_OPTION(cluster_tolerance > 0, "segmentation.cluster_tolerance", cluster_tolerance, "> 0");
  IRONKIT_CHECK_OPTION(min_colour_separation >= 0, "segmentation.min_colour_separation", min_colour_separation, ">= 0");
  IRONKIT_CHECK_OPTION(min_colour_separation_unproud >= 0 && std::isfinite(min_colour_separation_unproud), "segmentation.min_colour_separation_unproud", min_colour_separation_unproud, ">= 0");
  IRONKIT_CHECK_OPTION(height_scale > 0, "segmentation.height_scale", height_scale, "> 0");
  IRONKIT_CHECK_OPTION(height_cap > 0, "segmentation.height_cap", height_cap, "> 0");
  IRONKIT_CHECK_OPTION(cluster_tolerance_spacing_factor >= 0 && std::isfinite(cluster_tolerance_spacing_factor),
                       "segmentation.cluster_tolerance_spacing_factor", cluster_tolerance_spacing_factor,
                       ">= 0 (0 = the paper's fixed tolerance)");
  IRONKIT_CHECK_OPTION(min_cluster_size >= 1, "segmentation.min_cluster_size", min_cluster_size, ">= 1");
  IRONKIT_CHECK_OPTION(depth_only_min_lift >= 0 && std::isfinite(depth_only_min_lift), "segmentation.depth_only_min_lift", depth_only_min_lift, ">= 0 m");
  IRONKIT_CHECK_OPTION(min_garment_thickness >= 0 && std::isfinite(min_garment_thickness), "segmentation.min_garment_thickness", min_garment_thickness, ">= 0 m");
  IRONKIT_CHECK_OPTION(raised_join_height >= 0 && std::isfinite(raised_join_height), "segmentation.raised_join_height", raised_join_height, ">= 0 m (0 = off)");
  IRONKIT_CHECK_OPTION(split_max_lift >= 0 && std::isfinite(split_max_lift), "segmentation.split_max_lift", split_max_lift, ">= 0 m");
  IRONKIT_CHECK_OPTION(min_cluster_share >= 0 && min_cluster_share < 1, "segmentation.min_cluster_share", min_cluster_share, "in [0, 1)");
}

namespace {

using GarmentRule = SegmentationOptions::GarmentRule;

// Mean spacing of points on a roughly horizontal surface: sqrt(covered area / count), the
// area counted as the occupied 1 cm top-view cells (border cells count whole, so this errs
// on the large side by a few per cent on garment-sized areas).
double TopViewSpacing(const std::vector<Vec3f>& points_board, const std::vector<std::uint32_t>& subset) {
  if (subset.empty()) return 0.0;
  constexpr double kCell = 0.01;
  std::vector<std::uint64_t> cells;
  cells.reserve(subset.size());
  for (std::uint32_t i : subset) {
    const auto cx = static_cast<std::int64_t>(std::floor(points_board[i].x() / kCell));
    const auto cy = static_cast<std::int64_t>(std::floor(points_board[i].y() / kCell));
    cells.push_back((static_cast<std::uint64_t>(cx + (1 << 30)) << 32) ^ static_cast<std::uint64_t>(cy + (1 << 30)));
  }
  std::sort(cells.begin(), cells.end());
  const auto occupied = static_cast<double>(std::unique(cells.begin(), cells.end()) - cells.begin());
  return std::sqrt(occupied * kCell * kCell / static_cast<double>(subset.size()));
}

// Adds the candidates that fall into holes of the garment's top-view mask (5 mm cells):
// specks of the cloth that k-means gave to the board (shading, print, sensor colour noise).
std::vector<std::uint32_t> FillMaskHoles(const std::vector<Vec3f>& points_board,
                                         const std::vector<std::uint32_t>& candidates,
                                         const std::vector<std::uint32_t>& garment) {
  constexpr double kCell = 0.005;
  float xmin = 1e30f, ymin = 1e30f, xmax = -1e30f, ymax = -1e30f;
  for (std::uint32_t i : garment) {
    xmin = std::min(xmin, points_board[i].x());
    xmax = std::max(xmax, points_board[i].x());
    ymin = std::min(ymin, points_board[i].y());
    ymax = std::max(ymax, points_board[i].y());
  }
  const int cols = static_cast<int>((xmax - xmin) / kCell) + 3, rows = static_cast<int>((ymax - ymin) / kCell) + 3;
  if (static_cast<long long>(cols) * rows > 50000000LL) return garment;
  const auto cell = [&](const Vec3f& p) {
    return cv::Point(static_cast<int>((p.x() - xmin) / kCell) + 1, static_cast<int>((p.y() - ymin) / kCell) + 1);
  };
  cv::Mat mask = cv::Mat::zeros(rows, cols, CV_8U);
  for (std::uint32_t i : garment) mask.at<std::uint8_t>(cell(points_board[i])) = 255;
  // Close one-cell gaps of the sampling first, then fill everything inside the outer contours.
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::Mat filled = cv::Mat::zeros(rows, cols, CV_8U);
  cv::drawContours(filled, contours, -1, cv::Scalar(255), cv::FILLED);
  std::vector<char> in_garment(points_board.size(), 0);
  for (std::uint32_t i : garment) in_garment[i] = 1;
  std::vector<std::uint32_t> out = garment;
  for (std::uint32_t i : candidates) {
    if (in_garment[i]) continue;
    const cv::Point c = cell(points_board[i]);
    if (c.x < 0 || c.y < 0 || c.x >= cols || c.y >= rows) continue;
    // Only holes: a cell inside the filled outline that the garment itself did not cover.
    if (filled.at<std::uint8_t>(c) && !mask.at<std::uint8_t>(c)) out.push_back(i);
  }
  std::sort(out.begin(), out.end());
  return out;
}



// Median of `v` (not empty) and its robust spread, 1.4826 x the median absolute deviation (the
// standard deviation for normal data).
std::pair<double, double> MedianAndRobustSpread(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  const double median = v[v.size() / 2];
  for (double& x : v) x = std::abs(x - median);
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return {median, 1.4826 * v[v.size() / 2]};
}

// The lowest level of a set of cell heights that holds a real share of them, and its spread:
// the lowest local maximum of a smoothed 0.1 mm histogram (within +-1 mm) that reaches a tenth
// of the highest, with the robust spread of the heights below it (mirrored, so the level
// above cannot widen it; at least 0.05 mm). A garment covering most of the board is a higher
// and taller peak than the cover's.
std::pair<double, double> LowestLevel(const std::vector<double>& heights) {
  std::vector<double> sorted = heights;
  std::sort(sorted.begin(), sorted.end());
  const double lo = sorted[sorted.size() / 100], hi = sorted[sorted.size() - 1 - sorted.size() / 100];
  constexpr double kBin = 0.0001;
  const int bins = std::clamp(static_cast<int>((hi - lo) / kBin) + 1, 1, 20000);
  std::vector<double> hist(bins, 0.0), smooth(bins, 0.0);
  for (double h : heights)
    if (h >= lo && h <= hi) hist[std::min(bins - 1, static_cast<int>((h - lo) / kBin))] += 1;
  constexpr int kSigma = 3, kReach = 10;  // bins: 0.3 mm smoothing, peaks within +-1 mm
  for (int b = 0; b < bins; ++b)
    for (int o = -3 * kSigma; o <= 3 * kSigma; ++o)
      if (b + o >= 0 && b + o < bins) smooth[b] += hist[b + o] * std::exp(-0.5 * o * o / (kSigma * kSigma));
  const double top = *std::max_element(smooth.begin(), smooth.end());
  int peak = static_cast<int>(std::max_element(smooth.begin(), smooth.end()) - smooth.begin());
  for (int b = 0; b < bins; ++b) {
    if (smooth[b] < 0.1 * top) continue;
    bool local_max = true;
    for (int o = -kReach; o <= kReach && local_max; ++o)
      if (o != 0 && b + o >= 0 && b + o < bins && smooth[b + o] > smooth[b]) local_max = false;
    if (local_max) {
      peak = b;
      break;
    }
  }
  const double level = lo + (peak + 0.5) * kBin;
  // The spread from the heights below the level, within a window that shrinks to 3 x the
  // spread: the rim and hanging cloth, many low cells where a garment covers most of the board,
  // widened a 1 cm window's estimate (dev household 777_01: 0.55 mm, lift 1.9 mm, shirt lost).
  double spread = 0.00005, window = 0.01;
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<double> below;
    for (double h : heights)
      if (h <= level && h >= level - window) below.push_back(level - h);
    if (below.size() < 5) break;
    std::nth_element(below.begin(), below.begin() + below.size() / 2, below.end());
    spread = std::max(0.00005, 1.4826 * below[below.size() / 2]);
    window = std::min(0.01, 3 * spread);
  }
  return {level, spread};
}

// 1 for candidates whose 1 cm cell stands at least min_lift above the board's lower surface
// (from a 20 % quantile plane of the cell heights, a plane or quadratic fitted four times on
// the cells of the lowest level, LowestLevel, so the garment does not pull it up), else 0.
std::vector<int> ProudCellLabels(const std::vector<Vec3f>& points_board, const std::vector<std::uint32_t>& candidates,
                                 double min_lift, double* lift_used = nullptr) {
  constexpr double kCell = 0.01;
  std::vector<int> labels(candidates.size(), 0);
  std::unordered_map<std::int64_t, std::pair<double, int>> cells;
  const auto key = [&](const Vec3f& p) {
    return (static_cast<std::int64_t>(std::floor(p.x() / kCell)) << 32) ^
           (static_cast<std::int64_t>(std::floor(p.y() / kCell)) & 0xffffffffLL);
  };
  for (std::uint32_t i : candidates) {
    auto& c = cells[key(points_board[i])];
    c.first += points_board[i].z(), c.second += 1;
  }
  std::vector<Eigen::Vector3d> xyh;  // cell centre x, y and mean height
  std::unordered_map<std::int64_t, std::size_t> index;
  for (const auto& [k, c] : cells) {
    const double x = (static_cast<double>(k >> 32) + 0.5) * kCell;
    const double y = (static_cast<double>(static_cast<std::int32_t>(k & 0xffffffffLL)) + 0.5) * kCell;
    index[k] = xyh.size();
    xyh.emplace_back(x, y, c.first / c.second);
  }
  if (xyh.size() < 10) return labels;
  // A low quantile plane first (the 20 % quantile of the cell heights, by iteratively
  // reweighted least squares from the board plane itself), not a least-squares fit of all
  // cells, which the garment's footprint and the low rim tilt (4711_09: the cover level then
  // hopped between rounds): the cover covers a fifth of the board or more, and the garment
  // on it cannot tilt this plane as it tilts a fit of all cells or a refit aligned with a
  // garment larger than the uncovered board (dev 909_01: the cover ramped 2.6 mm along the
  // board frame, more than the tshirt's thickness, and the level picked was half cover, half
  // garment).
  Eigen::Vector3d plane(0, 0, 0);  // h = a x + b y + c
  std::vector<char> use(xyh.size(), 1);
  std::vector<double> residual(xyh.size());
  for (std::size_t c = 0; c < xyh.size(); ++c) residual[c] = xyh[c].z();
  constexpr double kQuantile = 0.2;
  for (int iteration = 0; iteration < 30; ++iteration) {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    for (std::size_t c = 0; c < xyh.size(); ++c) {
      const double r = residual[c];
      const double w = (r >= 0 ? kQuantile : 1 - kQuantile) / std::max(std::abs(r), 1e-5);
      const Eigen::Vector3d a(xyh[c].x(), xyh[c].y(), 1.0);
      ata += w * a * a.transpose(), atb += w * a * xyh[c].z();
    }
    plane = ata.ldlt().solve(atb);
    for (std::size_t c = 0; c < xyh.size(); ++c)
      residual[c] = xyh[c].z() - plane.dot(Eigen::Vector3d(xyh[c].x(), xyh[c].y(), 1.0));
  }
  for (int round = 0; round < 4; ++round) {
    // The cover is the lowest level that a real share of the cells lies on: the lowest
    // substantial peak of the residuals. (The lower half of the cells was used before: a towel
    // covering two thirds of the board put garment cells in that half, the fit went between
    // both and the lift threshold rose to 3.3 mm: held-out depth-only 4711_09 found 1,443 of
    // 28,043 garment points.)
    const auto [cover_level, cover_spread] = LowestLevel(residual);
    log::Debug("[perceive]   depth-only round " + std::to_string(round) + ": cover level " + std::to_string(cover_level) +
               " m, spread " + std::to_string(cover_spread) + " m");
    // Cells far below it (the board's rounded rim, cloth hanging over the edge: 5-17 mm low)
    // pulled the fit down along the front edge, so a flat strip of cover there stood 1 mm
    // "proud" (held-out depth-only household_09 of 2026: 4,500 cover points taken for garment).
    const double floor = cover_level - 4 * cover_spread, ceiling = cover_level + 2 * cover_spread;
    std::size_t used = 0;
    for (std::size_t c = 0; c < xyh.size(); ++c) used += use[c] = residual[c] <= ceiling && residual[c] >= floor;
    if (used < 10) break;
    // A plane, or a quadratic surface when that fits the cover clearly better: a sagging or
    // bowed board (dev household 777_01: the cover bent 2 mm against the garment's 1.2 mm
    // thickness, the plane's residual spread raised the lift to 1.9 mm and lost the shirt).
    double cx = 0, cy = 0;
    for (std::size_t c = 0; c < xyh.size(); ++c)
      if (use[c]) cx += xyh[c].x(), cy += xyh[c].y();
    cx /= static_cast<double>(used), cy /= static_cast<double>(used);
    const auto terms = [&](std::size_t c, int n) {
      const double x = xyh[c].x() - cx, y = xyh[c].y() - cy;
      Eigen::Matrix<double, 6, 1> t;
      t << 1.0, x, y, x * x, y * y, x * y;
      return Eigen::VectorXd(t.head(n));
    };
    const auto fit = [&](int n, std::vector<double>* out) {
      Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(n, n);
      Eigen::VectorXd atb = Eigen::VectorXd::Zero(n);
      for (std::size_t c = 0; c < xyh.size(); ++c) {
        if (!use[c]) continue;
        const Eigen::VectorXd a = terms(c, n);
        ata += a * a.transpose(), atb += a * xyh[c].z();
      }
      const Eigen::VectorXd coeff = ata.ldlt().solve(atb);
      out->resize(xyh.size());
      std::vector<double> on_cover;
      for (std::size_t c = 0; c < xyh.size(); ++c) {
        (*out)[c] = xyh[c].z() - coeff.dot(terms(c, n));
        if (use[c]) on_cover.push_back((*out)[c]);
      }
      return coeff.allFinite() ? MedianAndRobustSpread(std::move(on_cover)).second
                               : std::numeric_limits<double>::infinity();
    };
    std::vector<double> planar, curved;
    const double planar_spread = fit(3, &planar), curved_spread = fit(6, &curved);
    residual = curved_spread < 0.8 * planar_spread ? curved : planar;
  }
  // Real depth frames are noisier than fused meshes (per-cell spread 0.05-0.1 mm fused, about
  // 1 mm on a raw Kinect frame): the lift must also clear the cover cells' own spread.
  std::vector<double> cover;
  for (std::size_t c = 0; c < xyh.size(); ++c)
    if (use[c]) cover.push_back(residual[c]);
  double lift = min_lift;
  if (cover.size() >= 10) lift = std::max(min_lift, 3 * MedianAndRobustSpread(std::move(cover)).second);
  log::Debug("[perceive]   depth-only lift threshold " + std::to_string(lift) + " m");
  if (lift_used) *lift_used = lift;
  for (std::size_t r = 0; r < candidates.size(); ++r)
    labels[r] = residual[index[key(points_board[candidates[r]])]] >= lift ? 1 : 0;
  return labels;
}

constexpr int kNoLevel = -(1 << 29);

// Height level of each k-means cluster relative to its neighbours on the board: along every
// boundary between two clusters (1 cm top-view cells of either majority) the median height
// step says whether one lies on the other (a step of at least min_garment_thickness) or both
// are one surface (a lit and a shaded part of the cover, two colours of a print). Levels
// spread from the largest cluster over the boundaries, most supported first. A local step is
// immune to the slow height drift of a real sensor (depth distortion, a sagging board) that
// fools a comparison of whole-cluster heights. kNoLevel: a cluster touching no other.
std::vector<int> ClusterLevels(const std::vector<Vec3f>& points_board, const std::vector<std::uint32_t>& candidates,
                               const std::vector<int>& labels, const SegmentationOptions& options) {
  const int k = options.clusters;
  std::vector<int> level(k, kNoLevel);
  constexpr double kCell = 0.01;
  float xmin = 1e30f, ymin = 1e30f, xmax = -1e30f, ymax = -1e30f;
  for (std::uint32_t i : candidates) {
    xmin = std::min(xmin, points_board[i].x()), xmax = std::max(xmax, points_board[i].x());
    ymin = std::min(ymin, points_board[i].y()), ymax = std::max(ymax, points_board[i].y());
  }
  const double cols_d = (xmax - xmin) / kCell + 1, rows_d = (ymax - ymin) / kCell + 1;
  if (candidates.empty() || cols_d * rows_d > 2e7) return level;
  const int cols = static_cast<int>(cols_d), rows = static_cast<int>(rows_d);
  // Per cell and cluster: count and height sum.
  std::vector<std::uint32_t> n(static_cast<std::size_t>(cols) * rows * k, 0);
  std::vector<float> sum(n.size(), 0.0f), sum_sq(n.size(), 0.0f);
  for (std::size_t r = 0; r < candidates.size(); ++r) {
    const Vec3f& p = points_board[candidates[r]];
    const int cx = static_cast<int>((p.x() - xmin) / kCell), cy = static_cast<int>((p.y() - ymin) / kCell);
    const std::size_t at = (static_cast<std::size_t>(cy) * cols + cx) * k + labels[r];
    ++n[at];
    const float z = std::clamp(p.z(), -0.02f, 0.2f);  // a few wild points must not dominate a cell
    sum[at] += z;
    sum_sq[at] += z * z;
  }
  std::vector<int> major(static_cast<std::size_t>(cols) * rows, -1);
  std::vector<float> height(major.size(), 0.0f), spread;
  for (std::size_t cell = 0; cell < major.size(); ++cell) {
    std::uint32_t best = 0;
    for (int c = 0; c < k; ++c)
      if (n[cell * k + c] > best) best = n[cell * k + c], major[cell] = c;
    if (best == 0) continue;
    // The cell's height is the mean of ALL its points: a mean over the majority cluster's
    // points alone is biased by the clustering itself (k-means slicing a flat, uniform board
    // by height makes "steps" of 1-2 mm between its slices).
    float all_sum = 0, all_sq = 0, all_n = 0;
    for (int c = 0; c < k; ++c) all_sum += sum[cell * k + c], all_sq += sum_sq[cell * k + c], all_n += n[cell * k + c];
    height[cell] = all_sum / all_n;
    if (all_n >= 4) spread.push_back(std::sqrt(std::max(0.0f, all_sq / all_n - height[cell] * height[cell])));
  }
  // The step that counts: the cloth's thickness, or the sensor's per-point height noise
  // (median spread within a cell) when larger: a real single frame has 1-2 mm of spread (uc3m
  // frames), a KinectFusion mesh well under 0.5 mm, so its threshold stays at the cloth's 1 mm.
  // Measured on uc3m towel01_1: lit and shaded parts of the table differ by 2.1 mm across the
  // shading edge (a reflectance-dependent depth offset), the towel stands 3.6-4.7 mm proud;
  // twice the noise (2.5 mm) separated those, but lost two low-contrast blanket frames, so the
  // factor stays 1 and that towel frame keeps a shaded strip of table.
  double point_noise = 0;
  if (!spread.empty()) {
    std::nth_element(spread.begin(), spread.begin() + spread.size() / 2, spread.end());
    point_noise = spread[spread.size() / 2];
  }
  const double min_step = std::max(options.min_garment_thickness, point_noise);
  // Height steps across boundaries, per ordered pair of majority clusters (a < b): h(b) - h(a).
  std::vector<std::vector<float>> steps(static_cast<std::size_t>(k) * k);
  const auto visit = [&](std::size_t a, std::size_t b) {
    const int ca = major[a], cb = major[b];
    if (ca < 0 || cb < 0 || ca == cb) return;
    if (ca < cb) steps[ca * k + cb].push_back(height[b] - height[a]);
    else steps[cb * k + ca].push_back(height[a] - height[b]);
  };
  // Cells two apart, so that the mixed cell on a boundary (half garment, half cover) lies
  // between them and each side is measured pure.
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      const std::size_t cell = static_cast<std::size_t>(y) * cols + x;
      if (x + 2 < cols) visit(cell, cell + 2);
      if (y + 2 < rows) visit(cell, cell + 2 * static_cast<std::size_t>(cols));
    }
  struct Edge {
    int a, b, step;  // step of b over a: -1, 0, +1
    std::size_t support;
    double median;
  };
  // Clusters under min_cluster_share (the board's rounded edge, a crest, specks) take no level:
  // a sliver below the board's plane must not become "the cover" under everything else.
  std::vector<std::size_t> size(k, 0);
  for (int label : labels) ++size[label];
  const auto substantial = [&](int c) {
    return static_cast<double>(size[c]) >= options.min_cluster_share * static_cast<double>(labels.size());
  };
  std::vector<Edge> edges;
  for (int a = 0; a < k; ++a)
    for (int b = a + 1; b < k; ++b) {
      if (!substantial(a) || !substantial(b)) continue;
      auto& v = steps[a * k + b];
      if (v.size() < 10) continue;  // too short a boundary to measure a step on
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      const double median = v[v.size() / 2];
      const int step = median >= min_step ? 1 : median <= -min_step ? -1 : 0;
      edges.push_back({a, b, step, v.size(), median});
    }
  // Levels in {0, 1, 2} (cover, garment, garment on garment) that violate the least boundary
  // support; k <= 6 clusters make at most 729 assignments. Ties: fewer clusters above level 0.
  std::vector<char> touched(k, 0);
  for (const Edge& e : edges) touched[e.a] = touched[e.b] = 1;
  const int free_clusters = static_cast<int>(std::count(touched.begin(), touched.end(), 1));
  if (free_clusters == 0 || k > 6) return level;
  std::vector<int> assign(k, 0), best_assign;
  std::pair<double, int> best_cost{1e300, 0};
  int combos = 1;
  for (int c = 0; c < k; ++c) combos *= 3;
  for (int code = 0; code < combos; ++code) {
    int rest = code, raised = 0;
    for (int c = 0; c < k; ++c) assign[c] = rest % 3, rest /= 3, raised += assign[c] > 0 && touched[c];
    double cost = 0;
    for (const Edge& e : edges)
      if (assign[e.b] - assign[e.a] != e.step) cost += static_cast<double>(e.support);
    const std::pair<double, int> key{cost, raised};
    if (key < best_cost) best_cost = key, best_assign = assign;
  }
  for (int c = 0; c < k; ++c)
    if (touched[c]) level[c] = best_assign[c];
  log::Debug("[perceive]   cluster step threshold " + std::to_string(min_step) + " m (point noise " +
             std::to_string(point_noise) + " m)");
  for (const Edge& e : edges)
    log::Debug("[perceive]   clusters " + std::to_string(e.a) + "-" + std::to_string(e.b) + ": step " +
               std::to_string(e.median) + " m over " + std::to_string(e.support) + " boundary cells");
  for (int c = 0; c < k; ++c) log::Debug("[perceive]   cluster " + std::to_string(c) + " level " + std::to_string(level[c]));
  return level;
}

}  // namespace

// Cost (measured with `perceive --progress`, 2 threads): 0.04-0.09 s on 88k-538k-vertex
// KinectFusion scans; 1.0 s of 2.2 s on the 1M-point dense scene, where 750k points are
// candidates: the feature rows and k-means (0.15 s), the Euclidean cleanup (0.3 s, run again
// after the overhang growth) and the hole filling scale with the candidates, and every
// candidate must be looked at once. Normals + WiLD take the other half there.
namespace {

// The k-means feature rows of the candidates (see SegmentationOptions::features).
Eigen::MatrixXd KMeansFeatures(const std::vector<Vec3f>& points_board, const std::vector<Rgb>& colors,
                               const std::vector<std::uint32_t>& candidates, const SegmentationOptions& options) {
  const bool paper = options.features == SegmentationOptions::Features::kPaper;
  const int hue_cols = (options.hue_as_circle || !paper) ? 2 : 1;
  const int spatial_cols = paper ? 3 : 1;
  Eigen::MatrixXd f(static_cast<Eigen::Index>(candidates.size()), spatial_cols + hue_cols + 2);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = Eigen::Vector3d::Constant(-1e30);
  for (std::uint32_t i : candidates) {
    lo = lo.cwiseMin(points_board[i].cast<double>());
    hi = hi.cwiseMax(points_board[i].cast<double>());
  }
  const Eigen::Vector3d span = (hi - lo).cwiseMax(1e-9);
  for (std::size_t r = 0; r < candidates.size(); ++r) {
    const std::uint32_t i = candidates[r];
    const auto hsv = RgbToHsv(colors[i]);
    const auto row = static_cast<Eigen::Index>(r);
    int c = 0;
    if (paper) {
      // x, y, z min-max normalised over the candidates (authors), then h, s, v.
      const Eigen::Vector3d p = (points_board[i].cast<double>() - lo).cwiseQuotient(span);
      f.block<1, 3>(row, 0) = options.spatial_weight * p.transpose();
      c = 3;
    } else {
      const double z = std::clamp<double>(points_board[i].z(), 0.0, options.height_cap);
      f(row, c++) = options.spatial_weight * z / options.height_scale;
    }
    if (hue_cols == 2) {
      f(row, c++) = options.colour_weight * hsv[1] * std::cos(2 * M_PI * hsv[0]);
      f(row, c++) = options.colour_weight * hsv[1] * std::sin(2 * M_PI * hsv[0]);
    } else {
      f(row, c++) = options.colour_weight * hsv[0];
    }
    if (paper) f(row, c++) = options.colour_weight * hsv[1];
    else f(row, c++) = 0.0;  // saturation is already the cone radius
    f(row, c++) = options.colour_weight * hsv[2];
  }
  return f;
}

// Per-cluster centroids and sizes (metric board coordinates).
struct ClusterStats {
  std::vector<Eigen::Vector3d> centroid;
  std::vector<std::size_t> count;
  Eigen::Vector3d all;  // centroid of all candidates
};

// Per-cluster centroids and sizes in metric board coordinates, and the candidates' centroid.
ClusterStats MeasureClusters(const std::vector<Vec3f>& points_board, const std::vector<std::uint32_t>& candidates,
                             const std::vector<int>& labels, int clusters) {
  ClusterStats stats{std::vector<Eigen::Vector3d>(clusters, Eigen::Vector3d::Zero()),
                     std::vector<std::size_t>(clusters, 0), Eigen::Vector3d::Zero()};
  for (std::size_t r = 0; r < candidates.size(); ++r) {
    const Eigen::Vector3d p = points_board[candidates[r]].cast<double>();
    stats.centroid[labels[r]] += p;
    ++stats.count[labels[r]];
    stats.all += p;
  }
  stats.all /= static_cast<double>(candidates.size());
  for (int c = 0; c < clusters; ++c)
    if (stats.count[c] > 0) stats.centroid[c] /= static_cast<double>(stats.count[c]);
  return stats;
}

// The garment cluster by the paper's rules (kProudOfCover: the largest, refined by
// ProudOfCoverClusters).
int GarmentClusterByRule(const ClusterStats& stats, SegmentationOptions::GarmentRule rule) {
  using GarmentRule = SegmentationOptions::GarmentRule;
  int garment = -1;
  double best = 0;
  for (std::size_t c = 0; c < stats.count.size(); ++c) {
    if (stats.count[c] == 0) continue;
    double score = 0;
    switch (rule) {
      case GarmentRule::kHighestCentroid: score = stats.centroid[c].z(); break;
      case GarmentRule::kCentralCentroid: score = -(stats.centroid[c] - stats.all).head<2>().norm(); break;
      case GarmentRule::kSmallest: score = -static_cast<double>(stats.count[c]); break;
      case GarmentRule::kProudOfCover: score = static_cast<double>(stats.count[c]); break;
    }
    if (garment < 0 || score > best) {
      garment = static_cast<int>(c);
      best = score;
    }
  }
  return garment;
}

// Cloth standing well above the board is garment whatever its colour: the shaded flank of a
// tall wrinkle clusters with a pale cover (dev household white towel on pale grey: 600 of its
// 1,033 wrinkle points were cover, height JSI 0.51). Only what connects to the garment stays
// (the Euclidean cleanup after it).
void AddRaisedPoints(const std::vector<Vec3f>& points_board, const std::vector<std::uint32_t>& candidates,
                     double min_height, std::vector<std::uint32_t>& members) {
  std::vector<char> member(points_board.size(), 0);
  for (std::uint32_t i : members) member[i] = 1;
  for (std::uint32_t i : candidates)
    if (!member[i] && points_board[i].z() >= min_height) members.push_back(i);
  std::sort(members.begin(), members.end());
}

// The proud-of-cover rule: the clusters whose boundary levels (ClusterLevels) stand above the
// cover's are garment; the largest of them is garment_cluster. Sets garment_clusters,
// garment_lift, nothing_proud (then the highest cluster, with a warning).
void ProudOfCoverClusters(const std::vector<Vec3f>& points_board, const std::vector<std::uint32_t>& candidates,
                          const std::vector<int>& labels, const ClusterStats& stats, bool depth_only_split,
                          const SegmentationOptions& options, SegmentationResult& result, int& garment) {
  const std::vector<Eigen::Vector3d>& centroid = stats.centroid;
  const std::vector<std::size_t>& count = stats.count;
  std::vector<int> level = ClusterLevels(points_board, candidates, labels, options);
  // Depth only: the split is already the geometric evidence (cells standing proud of the
  // board's lower plane). A thin garment's rim is smoothed by the fusion, so the step along
  // the boundary can stay under min_garment_thickness (0.54 mm measured on a 1.8 mm trouser
  // leg of the household set) while the two sides' mean heights differ by the full
  // thickness: then the mean lift decides, for a substantial proud side only.
  if (depth_only_split && level[0] == level[1] && level[0] != kNoLevel &&
      static_cast<double>(count[1]) >= options.min_cluster_share * static_cast<double>(candidates.size()) &&
      centroid[1].z() - centroid[0].z() >= std::max(options.min_garment_thickness, options.depth_only_min_lift))
    level[1] = level[0] + 1;
  int lowest = 1 << 30;
  for (int c = 0; c < options.clusters; ++c)
    if (count[c] > 0 && level[c] != kNoLevel) lowest = std::min(lowest, level[c]);
  std::size_t largest = 0;
  double garment_sum = 0, cover_sum = 0, garment_n = 0, cover_n = 0;
  for (int c = 0; c < options.clusters; ++c)
    if (count[c] > 0 && level[c] == lowest) cover_sum += centroid[c].z() * count[c], cover_n += count[c];
  const bool cover_known = cover_n > 0;
  const double cover_height = cover_known ? cover_sum / cover_n : 0.0;
  cover_sum = cover_n = 0;
  for (int c = 0; c < options.clusters; ++c) {
    if (count[c] == 0) continue;
    const double h = centroid[c].z() * static_cast<double>(count[c]);
    // A cluster without a measurable boundary (a sliver, an island) is judged by its mean
    // height against the cover's.
    const bool raised = level[c] != kNoLevel ? level[c] > lowest
                                              : cover_known &&
                                                    centroid[c].z() - cover_height >= options.min_garment_thickness;
    if (raised) {
      result.garment_clusters[c] = 1;
      garment_sum += h, garment_n += static_cast<double>(count[c]);
      if (count[c] > largest) largest = count[c], garment = c;
    } else {
      cover_sum += h, cover_n += static_cast<double>(count[c]);
    }
  }
  if (garment_n > 0 && cover_n > 0) {
    result.garment_lift = garment_sum / garment_n - cover_sum / cover_n;
  } else {
    // Nothing stands proud (a garment thinner than the threshold, or no garment): the
    // highest centroid, as the paper's rule would, and say so.
    garment = -1;
    for (int c = 0; c < options.clusters; ++c)
      if (count[c] > 0 && (garment < 0 || centroid[c].z() > centroid[garment].z())) garment = c;
    result.garment_clusters.assign(options.clusters, 0);
    result.garment_clusters[garment] = 1;
    result.nothing_proud = true;
    result.warnings.push_back("segmentation unsure: no colour cluster stands " +
                              std::to_string(options.min_garment_thickness * 1000) +
                              " mm proud of its neighbours; the highest cluster was taken as the garment");
  }
}

// Colour clusters that mix garment and cover, split by height (SegmentationOptions::
// split_mixed_clusters): per candidate 1 = garment, 0 = not; empty when no split was made.
std::vector<int> SplitMixedClusters(const std::vector<Vec3f>& points_board, const std::vector<std::uint32_t>& candidates,
                                    const std::vector<int>& labels, const std::vector<std::size_t>& count,
                                    const SegmentationOptions& options, SegmentationResult& result) {
  double lift = 0;
  const std::vector<int> proud = ProudCellLabels(points_board, candidates, options.depth_only_min_lift, &lift);
  if (lift > options.split_max_lift) return {};
  std::vector<double> proud_share(options.clusters, 0.0);
  for (std::size_t r = 0; r < candidates.size(); ++r) proud_share[labels[r]] += proud[r];
  bool split = false;
  std::vector<int> decided(options.clusters, -1);  // -1 = per point
  std::vector<char> substantial(options.clusters, 0);
  // A thin garment is not proud everywhere: its clusters' shares are relative to the most
  // proud one (dev household: whole garment clusters 0.69-0.96, each scan's own within
  // 10 %; mixed ones 0.43-0.67, cover 0.00-0.03).
  double most_proud = 0;
  for (int c = 0; c < options.clusters; ++c) {
    if (count[c] == 0) continue;
    proud_share[c] /= static_cast<double>(count[c]);
    substantial[c] = static_cast<double>(count[c]) >= options.min_cluster_share * static_cast<double>(candidates.size());
    if (substantial[c]) most_proud = std::max(most_proud, proud_share[c]);
  }
  const double whole = 0.8 * std::max(most_proud, 0.8);
  for (int c = 0; c < options.clusters; ++c) {
    if (!substantial[c]) continue;
    if (proud_share[c] >= whole) decided[c] = 1;
    else if (proud_share[c] <= 0.25) decided[c] = 0;
    // A mixed cluster, or a whole cluster whose levels say the opposite of its heights.
    if (decided[c] < 0 || decided[c] != (result.garment_clusters[c] ? 1 : 0)) split = true;
    log::Debug("[perceive]   cluster " + std::to_string(c) + " proud share " + std::to_string(proud_share[c]));
  }
  // Only when the heights show a garment: a whole proud cluster or a mixed one (a bare
  // board's clusters are all "cover" by height; that is no reason to relabel them).
  bool proud_evidence = false;
  for (int c = 0; c < options.clusters; ++c) proud_evidence |= substantial[c] && decided[c] != 0;
  if (!split || !proud_evidence) return {};
  std::vector<int> point_garment(candidates.size());
  for (std::size_t r = 0; r < candidates.size(); ++r) {
    const int d = decided[labels[r]];
    point_garment[r] = d >= 0 ? d : proud[r];
  }
  result.nothing_proud = false;
  result.by_height = true;  // the colour clusters no longer describe the garment
  result.warnings.clear();
  result.warnings.push_back("segmentation: colour clusters mix garment and cover; split by height "
                            "(segmentation.split_mixed_clusters)");
  return point_garment;
}

// Colour separation of the garment clusters from the rest (HSV cone, pooled std) into result.
void MeasureColourSeparation(const std::vector<Rgb>& colors, const std::vector<std::uint32_t>& candidates,
                             const std::vector<int>& labels, SegmentationResult& result) {
  Eigen::Vector3d sum[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d sq[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double cnt[2] = {0, 0};
  for (std::size_t r = 0; r < candidates.size(); ++r) {
    const Eigen::Vector3d c = HsvCone(colors[candidates[r]]);
    const int g = result.garment_clusters[labels[r]] ? 0 : 1;
    sum[g] += c;
    sq[g] += c.cwiseProduct(c);
    cnt[g] += 1;
  }
  if (cnt[0] > 0 && cnt[1] > 0) {
    const Eigen::Vector3d m0 = sum[0] / cnt[0], m1 = sum[1] / cnt[1];
    const double var0 = (sq[0] / cnt[0] - m0.cwiseProduct(m0)).sum();
    const double var1 = (sq[1] / cnt[1] - m1.cwiseProduct(m1)).sum();
    result.colour_distance = (m0 - m1).norm();
    result.colour_separation = result.colour_distance / std::sqrt(std::max(1e-12, 0.5 * (var0 + var1)));
  }
}

// The cloth hanging over the board's edges, by colour (SegmentationOptions::include_overhang):
// points below the board near the garment, nearer a garment cluster's colour than any cover's,
// connected to the garment.
void GrowOverhangByColour(const std::vector<Vec3f>& points_board, const std::vector<Rgb>& colors,
                          const std::vector<std::uint32_t>& candidates, const std::vector<int>& labels,
                          const SegmentationOptions& options, SegmentationResult& result) {
  // Colour centres (HSV cone) per cluster, then the colour-matching points below the board.
  const auto cone = [&](std::uint32_t i) { return HsvCone(colors[i]); };
  std::vector<Eigen::Vector3d> centre(options.clusters, Eigen::Vector3d::Zero());
  std::vector<double> n(options.clusters, 0.0);
  for (std::size_t r = 0; r < candidates.size(); ++r) {
    centre[labels[r]] += cone(candidates[r]);
    n[labels[r]] += 1;
  }
  for (int c = 0; c < options.clusters; ++c)
    if (n[c] > 0) centre[c] /= n[c];
  // Colour references are the clusters large enough to take a level: a sliver of the hanging
  // cloth itself (just below the board, judged cover by its height) must not vote.
  std::vector<char> reference(options.clusters, 0);
  bool any_reference = false;
  for (int c = 0; c < options.clusters; ++c)
    any_reference |= (reference[c] = n[c] > 0 && n[c] >= options.min_cluster_share * double(candidates.size()));
  if (!any_reference)
    for (int c = 0; c < options.clusters; ++c) reference[c] = n[c] > 0;
  std::vector<char> in_garment(points_board.size(), 0);
  for (std::uint32_t i : result.garment) in_garment[i] = 1;
  // Hanging cloth lies along the garment's edge: within 3 cm (top view) of the garment.
  // Anything else below the board that matches a garment colour (a real table's side and
  // what stands under it) is not: uc3m blanket01_3d grew from 43k to 247k of 273k points.
  const Footprint near_garment = MakeFootprint(points_board, result.garment, 0.01, 0.03, /*square=*/true);
  std::vector<std::uint32_t> grown = result.garment;
  for (std::size_t i = 0; i < points_board.size(); ++i) {
    // Below the board plane (the band just under it included, so the cloth turning down over
    // the edge stays connected to the top), down to overhang_depth.
    const float z = points_board[i].z();
    if (in_garment[i] || z >= 0.0f || z < -options.overhang_depth) continue;
    if (!near_garment.mask.empty() && !near_garment.Contains(points_board[i])) continue;
    const Eigen::Vector3d c = cone(static_cast<std::uint32_t>(i));
    // Strictly nearer a garment colour than any cover colour (a tie is no evidence).
    double to_garment = std::numeric_limits<double>::infinity(), to_cover = to_garment;
    for (int k = 0; k < options.clusters; ++k) {
      if (!reference[k]) continue;
      double& d = result.garment_clusters[k] ? to_garment : to_cover;
      d = std::min(d, (c - centre[k]).squaredNorm());
    }
    // The margin: two clusters of one colour (a depth-only scan's grey) have centres that
    // differ by the rounding of their sums, which must not decide (a synthetic grey board
    // tilted 1 mm/m lost the whole low half of its cover to the garment).
    if (to_garment + 1e-6 < to_cover) grown.push_back(static_cast<std::uint32_t>(i));
  }
  if (grown.size() > result.garment.size()) {
    std::sort(grown.begin(), grown.end());
    std::vector<std::uint32_t> with_overhang =
        LargestEuclideanCluster(points_board, grown, result.cluster_tolerance, options.min_cluster_size);
    // The overhang hangs from the garment: a larger piece elsewhere (a cream wall touching
    // the board's nose, below its top, matched a beige garment: dev household 31337_10 and
    // _11 took 22k-24k wall points for the garment) is not it.
    std::size_t kept = 0;
    for (std::uint32_t i : with_overhang) kept += in_garment[i];
    if (2 * kept >= result.garment.size()) result.garment = std::move(with_overhang);
  }
}

}  // namespace

SegmentationResult SegmentGarment(const std::vector<Vec3f>& points_board, const std::vector<Rgb>& colors,
                                  const std::vector<std::uint32_t>& candidates,
                                  const SegmentationOptions& options) {
  options.Check();
  IRONKIT_CHECK(colors.size() == points_board.size(), "segmentation needs one colour per point (got ",
                colors.size(), " colours for ", points_board.size(), " points)");
  SegmentationResult result;
  result.candidates = candidates.size();
  if (candidates.size() < static_cast<std::size_t>(std::max(options.clusters, options.min_cluster_size)))
    return result;

  const bool paper = options.features == SegmentationOptions::Features::kPaper;
  const Eigen::MatrixXd f = KMeansFeatures(points_board, colors, candidates, options);
  KMeansOptions km;
  km.k = options.clusters;
  km.attempts = options.attempts;
  km.max_iterations = options.max_iterations;
  km.random_seed = options.random_seed;
  Timer timer;
  // Without colour (every candidate the same colour: a depth-only scan) k-means can only slice
  // heights, and a board's slight tilt or sag decides the slices. The two "clusters" are then
  // the cells standing proud of the board's lower plane and the rest.
  const bool one_colour = std::all_of(candidates.begin(), candidates.end(),
                                      [&](std::uint32_t i) { return colors[i] == colors[candidates.front()]; });
  const bool depth_only_split = !paper && one_colour && options.clusters == 2;
  const KMeansResult clusters = depth_only_split
                                    ? KMeansResult{ProudCellLabels(points_board, candidates, options.depth_only_min_lift), {}, 0.0}
                                    : KMeans(f, km);
  result.cluster_of = clusters.labels;
  log::Progress("[perceive]   k-means " + std::to_string(timer.Seconds()) + " s (" +
                std::to_string(candidates.size()) + " candidates)");
  timer.Reset();

  const GarmentRule rule = options.rule == GarmentRule::kProudOfCover && paper ? GarmentRule::kHighestCentroid
                                                                               : options.rule;
  const ClusterStats stats = MeasureClusters(points_board, candidates, clusters.labels, options.clusters);
  const std::vector<Eigen::Vector3d>& centroid = stats.centroid;
  const std::vector<std::size_t>& count = stats.count;
  int garment = GarmentClusterByRule(stats, rule);
  result.garment_clusters.assign(options.clusters, 0);
  for (int c = 0; c < options.clusters; ++c)
    log::Debug("[perceive]   cluster " + std::to_string(c) + ": " + std::to_string(count[c]) + " points, mean height " +
               std::to_string(count[c] ? centroid[c].z() : 0.0) + " m");
  if (rule == GarmentRule::kProudOfCover) {
    ProudOfCoverClusters(points_board, candidates, clusters.labels, stats, depth_only_split, options, result, garment);
  } else {
    result.garment_clusters[garment] = 1;
  }
  result.garment_cluster = garment;
  // Colour clusters that mix garment and cover (a cream towel on a cream-and-white checked
  // cover, a checked shirt on a striped cover: the same colours on both) are split by height:
  // each substantial cluster lying mostly proud of the board's lower plane (ProudCellLabels) or
  // mostly on it keeps one label; a mixed one, and every small one, takes each point's height
  // label. Only where the scan's height noise leaves the lift threshold under the cloth's
  // thickness (fused meshes; a raw depth frame's 3-4 mm threshold would cut a towel in two).
  const std::vector<int> point_garment =
      rule == GarmentRule::kProudOfCover && !paper && !depth_only_split && options.split_mixed_clusters
          ? SplitMixedClusters(points_board, candidates, clusters.labels, count, options, result)
          : std::vector<int>();
  MeasureColourSeparation(colors, candidates, clusters.labels, result);
  if (result.colour_separation < options.min_colour_separation) return result;
  if (result.nothing_proud && result.colour_separation < options.min_colour_separation_unproud) {
    // Neither a height step nor a clear colour difference: a bare table or board split in two
    // by k-means, not a garment (PCL's table clouds: separation 0.5 and 2.3).
    result.garment.clear();
    result.no_garment_reason = "no colour cluster stands " + std::to_string(options.min_garment_thickness * 1000) +
                               " mm proud of the board and the colours separate by only " +
                               std::to_string(result.colour_separation) + " < " +
                               std::to_string(options.min_colour_separation_unproud) + " pooled std";
    result.warnings.clear();
    return result;
  }
  std::vector<std::uint32_t> members;
  for (std::size_t r = 0; r < candidates.size(); ++r)
    if (point_garment.empty() ? result.garment_clusters[clusters.labels[r]] != 0 : point_garment[r] != 0)
      members.push_back(candidates[r]);
  if (!paper && options.raised_join_height > 0 && !members.empty())
    AddRaisedPoints(points_board, candidates, options.raised_join_height, members);
  result.point_spacing = TopViewSpacing(points_board, candidates);
  result.cluster_tolerance = std::max(
      options.cluster_tolerance, options.cluster_tolerance_spacing_factor * result.point_spacing);
  result.garment = LargestEuclideanCluster(points_board, members, result.cluster_tolerance,
                                           options.min_cluster_size);
  if (!paper && !result.garment.empty()) result.garment = FillMaskHoles(points_board, candidates, result.garment);
  log::Progress("[perceive]   Euclidean cleanup " + std::to_string(timer.Seconds()) + " s (tolerance " +
                std::to_string(result.cluster_tolerance) + " m, point spacing " +
                std::to_string(result.point_spacing) + " m)");
  timer.Reset();
  if (!paper && options.include_overhang && point_garment.empty() && !result.garment.empty())
    GrowOverhangByColour(points_board, colors, candidates, clusters.labels, options, result);
  return result;
}

}  // namespace ironkit
