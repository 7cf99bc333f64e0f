// The PCL way of the authors' code, kept as the reference for agreement tests and the
// side-by-side benchmark: one sorted pcl::search::KdTree radiusSearch per point, then the
// mean of n_i . n_j over the neighbours (the point itself included).
#include <pcl/search/kdtree.h>

#include <cmath>
#include <limits>

#include "core/check.h"
#include "core/threads.h"
#include "perception/pcl_bridge.h"
#include "perception/wild.h"

namespace ironkit {

std::vector<float> ComputeWildPcl(const std::vector<Vec3f>& points,
                                  const std::vector<Vec3f>& normals, const WildOptions& options,
                                  std::vector<int>* neighbor_counts) {
  options.Check();
  IRONKIT_CHECK(points.size() == normals.size(), "ComputeWildPcl: ", points.size(),
                " points but ", normals.size(), " normals (must be one per point)");
  std::vector<float> wild(points.size(), std::numeric_limits<float>::quiet_NaN());
  if (neighbor_counts) neighbor_counts->assign(points.size(), 0);
  if (points.empty()) return wild;
  const auto cloud = ToPclXyz(points);
  pcl::search::KdTree<pcl::PointXYZ> tree;  // sorted results, as the authors' code
  tree.setInputCloud(cloud);
  const auto n = static_cast<std::int64_t>(points.size());
#pragma omp parallel num_threads(ResolveThreads(options.threads))
  {
    pcl::Indices indices;
    std::vector<float> sqr_distances;
#pragma omp for schedule(dynamic, 256)
    for (std::int64_t i = 0; i < n; ++i) {
      const Vec3f& ni = normals[i];
      if (!ni.allFinite()) continue;
      tree.radiusSearch(static_cast<pcl::index_t>(i), options.radius, indices, sqr_distances);
      // Neighbours with a NaN normal are skipped (the authors' code let them poison the mean).
      double sum = 0.0;
      int k = 0;
      for (const pcl::index_t j : indices) {
        if (!normals[j].allFinite()) continue;
        sum += ni.dot(normals[j]);
        ++k;
      }
      wild[i] = static_cast<float>(options.authors_plus_one_bias ? (1.0 + sum) / k : sum / k);
      if (neighbor_counts) (*neighbor_counts)[i] = k;
    }
  }
  return wild;
}

}  // namespace ironkit
