// The one place where ironkit's plain vectors become PCL clouds (internal header).
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <vector>

#include "core/scan.h"

namespace ironkit {

inline pcl::PointCloud<pcl::PointXYZ>::Ptr ToPclXyz(const std::vector<Vec3f>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) (*cloud)[i].getVector3fMap() = points[i];
  cloud->width = static_cast<std::uint32_t>(points.size());
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

inline pcl::PointCloud<pcl::PointXYZ>::Ptr ToPclXyz(const std::vector<Vec3f>& points,
                                                     const std::vector<std::uint32_t>& subset) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(subset.size());
  for (std::size_t i = 0; i < subset.size(); ++i) (*cloud)[i].getVector3fMap() = points[subset[i]];
  cloud->width = static_cast<std::uint32_t>(subset.size());
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

}  // namespace ironkit
