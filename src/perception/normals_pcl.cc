// The PCL way of the authors' code, kept as the reference for agreement tests and the
// side-by-side benchmark: pcl::NormalEstimationOMP with pcl::search::KdTree at a radius.
#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>

#include "core/threads.h"
#include "perception/normals.h"
#include "perception/pcl_bridge.h"

namespace ironkit {

NormalsResult EstimateNormalsPcl(const std::vector<Vec3f>& points, const NormalOptions& options) {
  options.Check();
  NormalsResult result;
  if (points.empty()) return result;
  const auto cloud = ToPclXyz(points);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation(
      static_cast<unsigned int>(ResolveThreads(options.threads)));
  estimation.setInputCloud(cloud);
  estimation.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(
      new pcl::search::KdTree<pcl::PointXYZ>));
  estimation.setRadiusSearch(options.radius);
  estimation.setViewPoint(options.viewpoint.x(), options.viewpoint.y(), options.viewpoint.z());
  pcl::PointCloud<pcl::Normal> normals;
  estimation.compute(normals);
  result.normals.resize(points.size());
  result.curvature.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    result.normals[i] = normals[i].getNormalVector3fMap();
    result.curvature[i] = normals[i].curvature;
  }
  return result;
}

}  // namespace ironkit
