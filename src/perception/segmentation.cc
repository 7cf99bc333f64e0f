#include "perception/segmentation.h"

#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "perception/color.h"
#include "perception/kmeans.h"
#include "perception/pcl_bridge.h"

namespace ironkit {

void SegmentationOptions::Check() const {
  IRONKIT_CHECK_OPTION(clusters >= 2, "segmentation.clusters", clusters, ">= 2");
  IRONKIT_CHECK_OPTION(spatial_weight >= 0, "segmentation.spatial_weight", spatial_weight, ">= 0");
  IRONKIT_CHECK_OPTION(colour_weight >= 0, "segmentation.colour_weight", colour_weight, ">= 0");
  IRONKIT_CHECK_OPTION(attempts >= 1, "segmentation.attempts", attempts, ">= 1");
  IRONKIT_CHECK_OPTION(max_iterations >= 1, "segmentation.max_iterations", max_iterations, ">= 1");
  IRONKIT_CHECK_OPTION(cluster_tolerance > 0, "segmentation.cluster_tolerance", cluster_tolerance, "> 0");
  IRONKIT_CHECK_OPTION(min_cluster_size >= 1, "segmentation.min_cluster_size", min_cluster_size, ">= 1");
}

std::vector<std::uint32_t> LargestEuclideanCluster(const std::vector<Vec3f>& points,
                                                   const std::vector<std::uint32_t>& subset,
                                                   double tolerance, int min_size) {
  if (subset.empty()) return {};
  auto cloud = ToPclXyz(points, subset);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance);
  ec.setMinClusterSize(min_size);
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  if (clusters.empty()) return {};
  const auto largest = std::max_element(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
    return a.indices.size() < b.indices.size();
  });
  std::vector<std::uint32_t> out;
  out.reserve(largest->indices.size());
  for (int i : largest->indices) out.push_back(subset[i]);
  std::sort(out.begin(), out.end());
  return out;
}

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

  // Features: x, y, z min-max normalised over the candidates (authors), then h, s, v.
  const int hue_cols = options.hue_as_circle ? 2 : 1;
  Eigen::MatrixXd f(static_cast<Eigen::Index>(candidates.size()), 3 + hue_cols + 2);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = Eigen::Vector3d::Constant(-1e30);
  for (std::uint32_t i : candidates) {
    lo = lo.cwiseMin(points_board[i].cast<double>());
    hi = hi.cwiseMax(points_board[i].cast<double>());
  }
  const Eigen::Vector3d span = (hi - lo).cwiseMax(1e-9);
  for (std::size_t r = 0; r < candidates.size(); ++r) {
    const std::uint32_t i = candidates[r];
    const Eigen::Vector3d p = (points_board[i].cast<double>() - lo).cwiseQuotient(span);
    const auto hsv = RgbToHsv(colors[i]);
    const auto row = static_cast<Eigen::Index>(r);
    f.block<1, 3>(row, 0) = options.spatial_weight * p.transpose();
    int c = 3;
    if (options.hue_as_circle) {
      f(row, c++) = options.colour_weight * hsv[1] * std::cos(2 * M_PI * hsv[0]);
      f(row, c++) = options.colour_weight * hsv[1] * std::sin(2 * M_PI * hsv[0]);
    } else {
      f(row, c++) = options.colour_weight * hsv[0];
    }
    f(row, c++) = options.colour_weight * hsv[1];
    f(row, c++) = options.colour_weight * hsv[2];
  }
  KMeansOptions km;
  km.k = options.clusters;
  km.attempts = options.attempts;
  km.max_iterations = options.max_iterations;
  km.random_seed = options.random_seed;
  const KMeansResult clusters = KMeans(f, km);
  result.cluster_of = clusters.labels;

  // Per-cluster statistics in metric board coordinates.
  std::vector<Eigen::Vector3d> centroid(options.clusters, Eigen::Vector3d::Zero());
  std::vector<std::size_t> count(options.clusters, 0);
  Eigen::Vector3d all = Eigen::Vector3d::Zero();
  for (std::size_t r = 0; r < candidates.size(); ++r) {
    const Eigen::Vector3d p = points_board[candidates[r]].cast<double>();
    centroid[clusters.labels[r]] += p;
    ++count[clusters.labels[r]];
    all += p;
  }
  all /= static_cast<double>(candidates.size());
  int garment = -1;
  double best = 0;
  for (int c = 0; c < options.clusters; ++c) {
    if (count[c] == 0) continue;
    centroid[c] /= static_cast<double>(count[c]);
    double score = 0;
    switch (options.rule) {
      case SegmentationOptions::GarmentRule::kHighestCentroid: score = centroid[c].z(); break;
      case SegmentationOptions::GarmentRule::kCentralCentroid: score = -(centroid[c] - all).head<2>().norm(); break;
      case SegmentationOptions::GarmentRule::kSmallest: score = -static_cast<double>(count[c]); break;
    }
    if (garment < 0 || score > best) {
      garment = c;
      best = score;
    }
  }
  result.garment_cluster = garment;
  std::vector<std::uint32_t> members;
  for (std::size_t r = 0; r < candidates.size(); ++r)
    if (clusters.labels[r] == garment) members.push_back(candidates[r]);
  result.garment = LargestEuclideanCluster(points_board, members, options.cluster_tolerance,
                                           options.min_cluster_size);
  return result;
}

}  // namespace ironkit
