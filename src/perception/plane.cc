#include "perception/plane.h"

#include <pcl/filters/extract_indices.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/check.h"
#include "core/log.h"
#include "perception/board_outline.h"
#include "perception/pcl_bridge.h"
#include "perception/up_axis.h"

namespace ironkit {

void PlaneOptions::Check() const {
  IRONKIT_CHECK_OPTION(distance_threshold > 0, "plane.distance_threshold", distance_threshold, "> 0");
  // A finite length too: [1e308, 1e308, 0] would normalize to 0 0 0 (issue 27).
  IRONKIT_CHECK_OPTION(up.norm() > 1e-9 && up.allFinite() && std::isfinite(up.norm()), "plane.up", up.transpose(),
                       "a finite nonzero vector of finite length");
  IRONKIT_CHECK_OPTION(min_up_alignment >= 0 && min_up_alignment <= 1, "plane.min_up_alignment", min_up_alignment, "in [0, 1]");
  IRONKIT_CHECK_OPTION(stop_remaining_fraction >= 0 && stop_remaining_fraction < 1, "plane.stop_remaining_fraction", stop_remaining_fraction, "in [0, 1)");
  IRONKIT_CHECK_OPTION(max_planes >= 1 && max_planes <= 100, "plane.max_planes", max_planes, "in [1, 100]");
  IRONKIT_CHECK_OPTION(min_inliers >= 3, "plane.min_inliers", min_inliers, ">= 3");
  IRONKIT_CHECK_OPTION(min_inlier_fraction >= 0 && min_inlier_fraction < 1, "plane.min_inlier_fraction", min_inlier_fraction, "in [0, 1)");
  IRONKIT_CHECK_OPTION(same_surface_distance >= 0, "plane.same_surface_distance", same_surface_distance, ">= 0");
  IRONKIT_CHECK_OPTION(min_board_area >= 0 && std::isfinite(min_board_area), "plane.min_board_area", min_board_area, ">= 0 m^2");
  IRONKIT_CHECK_OPTION(min_board_width >= 0 && std::isfinite(min_board_width), "plane.min_board_width", min_board_width, ">= 0 m");
  IRONKIT_CHECK_OPTION(max_iterations >= 1 && max_iterations <= 10000000, "plane.max_iterations", max_iterations,
                       "in [1, 1e7]");
  IRONKIT_CHECK_OPTION(refine_distance >= 0 && refine_distance <= distance_threshold, "plane.refine_distance",
                       refine_distance, "in [0, plane.distance_threshold] (0 = no refit)");
  IRONKIT_CHECK_OPTION(voxel_size >= 0, "plane.voxel_size", voxel_size, ">= 0 (0 = no downsampling)");
}

namespace {

// RANSAC runs on this voxel-downsampled copy (options.voxel_size; 0 = the points as they are).
pcl::PointCloud<pcl::PointXYZ>::Ptr RansacCloud(const std::vector<Vec3f>& points, const PlaneOptions& options) {
  auto cloud = ToPclXyz(points);
  if (options.voxel_size <= 0) return cloud;
  pcl::PointCloud<pcl::PointXYZ>::Ptr work(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(options.voxel_size, options.voxel_size, options.voxel_size);
  grid.filter(*work);
  return work;
}

// The inlier floor on the downsampled cloud (the voxel grid shrinks the cloud).
int MinInliersOn(const pcl::PointCloud<pcl::PointXYZ>& work, std::size_t full_size, const PlaneOptions& options) {
  const double shrink = static_cast<double>(work.size()) / std::max<std::size_t>(1, full_size);
  return std::max({3, static_cast<int>(options.min_inliers * shrink),
                   static_cast<int>(options.min_inlier_fraction * static_cast<double>(work.size()))});
}

void ConfigureRansac(pcl::SacModel model, const PlaneOptions& options,
                     pcl::SACSegmentation<pcl::PointXYZ>* seg) {
  seg->setOptimizeCoefficients(true);
  seg->setModelType(model);
  seg->setMethodType(pcl::SAC_RANSAC);
  seg->setDistanceThreshold(options.distance_threshold);
  seg->setMaxIterations(options.max_iterations);
}


// One RANSAC extraction on `remaining`: the unit plane, or nothing when fewer than
// min_inliers support it (or the fit is degenerate).
std::optional<Eigen::Vector4d> SegmentNextPlane(pcl::SACSegmentation<pcl::PointXYZ>& seg,
                                                const pcl::PointCloud<pcl::PointXYZ>::Ptr& remaining, int min_inliers,
                                                pcl::PointIndices* inliers) {
  pcl::ModelCoefficients coeffs;
  seg.setInputCloud(remaining);
  seg.segment(*inliers, coeffs);
  if (inliers->indices.size() < static_cast<std::size_t>(min_inliers) || coeffs.values.size() != 4) return std::nullopt;
  Eigen::Vector4d plane(coeffs.values[0], coeffs.values[1], coeffs.values[2], coeffs.values[3]);
  const double norm = plane.head<3>().norm();
  if (!(norm > 1e-9)) return std::nullopt;
  return Eigen::Vector4d(plane / norm);
}

// The cloud without the given indices (the next extraction's input).
pcl::PointCloud<pcl::PointXYZ>::Ptr Without(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud,
                                            const pcl::PointIndices& indices) {
  pcl::ExtractIndices<pcl::PointXYZ> extract;
  extract.setInputCloud(cloud);
  extract.setIndices(pcl::make_shared<pcl::PointIndices>(indices));
  extract.setNegative(true);
  pcl::PointCloud<pcl::PointXYZ>::Ptr rest(new pcl::PointCloud<pcl::PointXYZ>);
  extract.filter(*rest);
  return rest;
}

// Refit of the chosen plane (options.refine_distance). RANSAC's own least-squares fit uses
// every point within 2 cm, so a shelf beside the board, cloth hanging over its edge or the feet
// of objects tilt it (1-5 degrees measured on household scans). A thin-band RANSAC or a
// trimmed least-squares refit is not enough: a plane tilted to graze both the board and a
// level shelf 1.5 cm higher gets support from a strip of each (measured: 1.7 degrees left).
// Level surfaces (board cover, garment top, shelf) all share the true normal, so:
//   1. orientation: the normal near the candidate's (within about 4 degrees) that makes the
//      heights of the candidate's band points most concentrated (sharpest histogram),
//      coarse then fine;
//   2. height: among the windows holding a level surface, the one whose points cover the
//      largest connected region (the board and the garment on it, not a shelf beside it);
//   3. PCL's least-squares plane on that window's points.
// Returns `plane` unchanged when the band holds too few points.
Eigen::Vector4d RefinePlane(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, const Eigen::Vector4d& plane,
                            int min_inliers, const PlaneOptions& options) {
  if (options.refine_distance <= 0) return plane;
  const Eigen::Vector3d n0 = plane.head<3>().normalized();
  const double d0 = plane[3];
  pcl::PointCloud<pcl::PointXYZ>::Ptr band(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : *cloud)
    if (std::abs(n0.dot(p.getVector3fMap().cast<double>()) + d0) <= options.distance_threshold) band->push_back(p);
  if (band->size() < static_cast<std::size_t>(std::max(3, min_inliers))) return plane;
  const Eigen::Vector3d u = n0.unitOrthogonal(), v = n0.cross(u);
  const double bin = options.refine_distance / 5;
  const int window = 5;
  // Heights of the band points along a normal.
  const auto heights_along = [&](const Eigen::Vector3d& n, std::vector<double>* h) {
    h->resize(band->size());
    for (std::size_t i = 0; i < band->size(); ++i) (*h)[i] = n.dot((*band)[i].getVector3fMap().cast<double>());
  };
  std::vector<double> h;
  // Sharpness of the height distribution: the sum of squares of a 1 mm histogram with linear
  // (two-bin) votes. Several level surfaces (board, garment, a shelf) each make a sharp peak
  // at the true normal; the most-points-in-one-window score was beaten by a plane grazing a
  // strip of each (household scan with a large shelf 1.5 cm above the board: 1.6 degrees).
  std::vector<double> soft;
  const auto concentration = [&](const Eigen::Vector3d& n) {
    heights_along(n, &h);
    const auto [mn, mx] = std::minmax_element(h.begin(), h.end());
    const int bins = static_cast<int>((*mx - *mn) / bin) + 2;
    if (bins > 100000) return 0.0;  // degenerate spread; never chosen
    soft.assign(bins, 0.0);
    for (double x : h) {
      const double t = (x - *mn) / bin;
      const int k = static_cast<int>(t);
      soft[k] += 1.0 - (t - k), soft[k + 1] += t - k;
    }
    double sum = 0;
    for (double c : soft) sum += c * c;
    return sum;
  };
  // Candidate normals n(a, b) = normalise(n0 + a u + b v).
  const auto normal_at = [&](double a, double b) { return Eigen::Vector3d(n0 + a * u + b * v).normalized(); };
  double best_a = 0, best_b = 0;
  double best_score = concentration(n0);
  for (const double step : {0.005, 0.0005}) {
    const double ca = best_a, cb = best_b;
    const int reach = step > 0.001 ? 14 : 10;  // +-0.07 (4 deg) coarse, +-0.005 fine
    for (int i = -reach; i <= reach; ++i)
      for (int j = -reach; j <= reach; ++j) {
        const double score = concentration(normal_at(ca + i * step, cb + j * step));
        if (score > best_score) best_score = score, best_a = ca + i * step, best_b = cb + j * step;
      }
  }
  const Eigen::Vector3d n = normal_at(best_a, best_b);
  // Level surfaces: windows of the height histogram holding at least min_inliers points, each
  // a local maximum; the one whose points cover the largest connected region wins.
  heights_along(n, &h);
  const auto [mn_it, mx_it] = std::minmax_element(h.begin(), h.end());
  const double mn = *mn_it;
  const int bins = static_cast<int>((*mx_it - mn) / bin) + 1;
  std::vector<int> hist(bins, 0);
  for (double x : h) ++hist[static_cast<int>((x - mn) / bin)];
  std::vector<int> sums(bins, 0);  // sums[k] = points in bins [k, k + window)
  for (int k = 0; k < bins; ++k)
    for (int w = 0; w < window && k + w < bins; ++w) sums[k] += hist[k + w];
  double best_area = -1, best_lo = mn;
  for (int k = 0; k < bins; ++k) {
    if (sums[k] < std::max(3, min_inliers)) continue;
    bool peak = true;
    for (int o = -window; o <= window && peak; ++o)
      if (o != 0 && k + o >= 0 && k + o < bins && (sums[k + o] > sums[k] || (sums[k + o] == sums[k] && o < 0))) peak = false;
    if (!peak) continue;
    const double lo = mn + k * bin, hi = lo + window * bin;
    std::vector<Eigen::Vector2f> xy;
    for (std::size_t i = 0; i < band->size(); ++i)
      if (h[i] >= lo && h[i] < hi) {
        const Eigen::Vector3d p = (*band)[i].getVector3fMap().cast<double>();
        xy.emplace_back(static_cast<float>(u.dot(p)), static_cast<float>(v.dot(p)));
      }
    OutlineOptions outline_options;
    outline_options.cell = std::max(0.01, options.voxel_size);
    const double area = MakeOutline(xy, outline_options).area_m2;
    log::Debug("[perceive]   plane refit level at " + std::to_string(lo) + " m: " + std::to_string(sums[k]) +
               " points, region " + std::to_string(area) + " m^2");
    if (area > best_area) best_area = area, best_lo = lo;
  }
  if (best_area < 0) return plane;
  pcl::Indices inliers;
  for (std::size_t i = 0; i < band->size(); ++i)
    if (h[i] >= best_lo && h[i] < best_lo + window * bin) inliers.push_back(static_cast<int>(i));
  Eigen::Vector4d out(n.x(), n.y(), n.z(), -(best_lo + 0.5 * window * bin));
  pcl::SampleConsensusModelPlane<pcl::PointXYZ> model(band);
  Eigen::VectorXf refined;
  model.optimizeModelCoefficients(inliers, out.cast<float>(), refined);
  if (refined.size() == 4 && refined.allFinite() && refined.head<3>().norm() > 1e-6f) {
    refined /= refined.head<3>().norm();
    if (refined.head<3>().cast<double>().dot(n0) < 0) refined = -refined;
    out = refined.cast<double>();
  }
  return out;
}

}  // namespace

std::vector<ExtractedPlane> ExtractPlanes(const std::vector<Vec3f>& points, const PlaneOptions& options,
                                          std::vector<Vec3f>* sample) {
  options.Check();
  pcl::PointCloud<pcl::PointXYZ>::Ptr remaining = RansacCloud(points, options);
  if (sample) {
    sample->clear();
    sample->reserve(remaining->size());
    for (const auto& p : *remaining) sample->push_back(p.getVector3fMap());
  }
  const int min_inliers = MinInliersOn(*remaining, points.size(), options);
  const std::size_t stop_below = static_cast<std::size_t>(options.stop_remaining_fraction * remaining->size());
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  ConfigureRansac(pcl::SACMODEL_PLANE, options, &seg);
  std::vector<ExtractedPlane> planes;
  for (int iter = 0; iter < options.max_planes && remaining->size() > std::max<std::size_t>(stop_below, 3); ++iter) {
    pcl::PointIndices inliers;
    const auto plane = SegmentNextPlane(seg, remaining, min_inliers, &inliers);
    if (!plane) break;
    ExtractedPlane found;
    found.normal = plane->head<3>();
    found.offset = (*plane)[3];
    for (int i : inliers.indices) found.inliers.push_back((*remaining)[i].getVector3fMap());
    planes.push_back(std::move(found));
    remaining = Without(remaining, inliers);
  }
  return planes;
}

PlaneResult FindBoardPlane(const std::vector<Vec3f>& points, const PlaneOptions& options) {
  options.Check();
  PlaneResult result;
  const auto work = RansacCloud(points, options);
  const Eigen::Vector3d up =
      options.estimate_up ? EstimateUpFromEvidence(MakeScan(points), options).up : options.up.normalized();
  result.up = up;
  const int min_inliers_work = MinInliersOn(*work, points.size(), options);

  // Repeated extraction (authors' code): only planes whose normal is within
  // acos(min_up_alignment) of the up axis are accepted by the perpendicular-plane model, which
  // encodes the paper's prior directly in the RANSAC model.
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  ConfigureRansac(pcl::SACMODEL_PERPENDICULAR_PLANE, options, &seg);
  seg.setAxis(up.cast<float>());
  seg.setEpsAngle(std::acos(std::clamp(options.min_up_alignment, 0.0, 1.0)));

  const std::size_t stop_below = static_cast<std::size_t>(options.stop_remaining_fraction * work->size());
  std::vector<Eigen::Vector4d> candidates;
  std::vector<std::size_t> support;
  std::vector<Eigen::Vector3d> centroid;
  std::vector<char> board_shaped;
  const Eigen::Vector3d axis_u = up.unitOrthogonal(), axis_v = up.cross(axis_u);
  pcl::PointCloud<pcl::PointXYZ>::Ptr remaining = work;
  for (int iter = 0; iter < options.max_planes && remaining->size() > std::max<std::size_t>(stop_below, 3); ++iter) {
    pcl::PointIndices inliers;
    const auto segmented = SegmentNextPlane(seg, remaining, min_inliers_work, &inliers);
    if (!segmented) break;
    Eigen::Vector4d plane = *segmented;
    if (plane.head<3>().dot(up) < 0) plane = -plane;
    if (plane.head<3>().dot(up) >= options.min_up_alignment) {
      candidates.push_back(plane);
      support.push_back(inliers.indices.size());
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int i : inliers.indices) c += (*remaining)[i].getVector3fMap().cast<double>();
      centroid.push_back(c / static_cast<double>(inliers.indices.size()));
      std::vector<Eigen::Vector2f> xy;
      xy.reserve(inliers.indices.size());
      for (int i : inliers.indices) {
        const Eigen::Vector3d p = (*remaining)[i].getVector3fMap().cast<double>();
        xy.emplace_back(static_cast<float>(axis_u.dot(p)), static_cast<float>(axis_v.dot(p)));
      }
      OutlineOptions outline_options;
      outline_options.cell = std::max(0.01, options.voxel_size);
      const Outline outline = MakeOutline(xy, outline_options);
      board_shaped.push_back(outline.area_m2 >= options.min_board_area && outline.short_side >= options.min_board_width);
      log::Debug("[perceive]   plane candidate " + std::to_string(candidates.size() - 1) + ": d " +
                 std::to_string(plane[3]) + " m, " + std::to_string(inliers.indices.size()) + " inliers, outline " +
                 std::to_string(outline.area_m2) + " m^2" + (board_shaped.back() ? "" : " (not board-shaped)"));
    }
    remaining = Without(remaining, inliers);  // look for the next one
  }
  result.candidates = static_cast<int>(candidates.size());
  if (candidates.empty()) return result;

  // Choose: the highest along up (paper) = smallest d since n . p + d = 0 and n . up > 0 gives
  // height n . p = -d; or nearest to the scan origin (authors) = smallest |d|.
  const auto distance = [&](std::size_t plane, std::size_t point) {
    return std::abs(candidates[plane].head<3>().dot(centroid[point]) + candidates[plane][3]);
  };
  std::vector<char> shadowed(candidates.size(), 0);
  // Shape prior: only board-shaped planes compete, unless none is.
  if (std::any_of(board_shaped.begin(), board_shaped.end(), [](char b) { return b != 0; }))
    for (std::size_t i = 0; i < candidates.size(); ++i)
      if (!board_shaped[i]) shadowed[i] = 1, ++result.rejected_by_shape;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    for (std::size_t j = 0; j < candidates.size(); ++j)
      if (i != j && support[j] > support[i] && distance(j, i) < options.same_surface_distance)
        shadowed[i] = 1;
  std::size_t best = candidates.size();
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (!shadowed[i] && (best == candidates.size() || support[i] > support[best])) best = i;
  if (best == candidates.size()) best = std::max_element(support.begin(), support.end()) - support.begin();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (shadowed[i]) continue;
    const bool better = options.choice == PlaneOptions::Choice::kHighestAlongUp
                            ? -candidates[i][3] > -candidates[best][3]
                            : std::abs(candidates[i][3]) < std::abs(candidates[best][3]);
    if (better) best = i;
  }
  // The refit searches the band of the plane it starts from: a RANSAC plane 5 degrees off
  // leaves most of a 1 m board outside its 2 cm band, so one refit stops part way (held-out
  // household 4711_09, depth only: 5.4 -> 0.65 degrees, the towel then 1,255 of 28,043 points).
  // Refit again from the refit until it settles (at most three more times).
  result.coefficients = RefinePlane(work, candidates[best], min_inliers_work, options);
  for (int again = 0; again < 3 && options.refine_distance > 0; ++again) {
    const Eigen::Vector4d next = RefinePlane(work, result.coefficients, min_inliers_work, options);
    const double change = std::acos(std::clamp(next.head<3>().normalized().dot(result.coefficients.head<3>().normalized()), -1.0, 1.0));
    result.coefficients = next;
    if (change < 0.05 * M_PI / 180) break;
  }
  if (result.coefficients.head<3>().dot(up) < options.min_up_alignment) result.coefficients = candidates[best];
  result.found = true;
  const Eigen::Vector3f n = result.coefficients.head<3>().cast<float>();
  const float d = static_cast<float>(result.coefficients[3]);
  const float thr = static_cast<float>(options.distance_threshold);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (std::abs(n.dot(points[i]) + d) <= thr) result.inliers.push_back(static_cast<std::uint32_t>(i));
  if (result.inliers.size() < static_cast<std::size_t>(options.min_inliers)) {
    result.found = false;
    result.inliers.clear();
  }
  return result;
}

}  // namespace ironkit
