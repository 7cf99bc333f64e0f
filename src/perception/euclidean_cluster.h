// Euclidean cluster extraction (the authors' cleanup after k-means): the connected components
// of "closer than the tolerance", largest one kept.
#pragma once

#include <cstdint>
#include <vector>

#include "core/scan.h"

namespace ironkit {

// Largest Euclidean cluster of points[subset]: indices into points, ascending; empty when the
// largest cluster has fewer than min_size points. Two points are linked when their float
// squared distance is < float(tolerance^2), the test of a kd-tree radius search, so the
// clusters are PCL EuclideanClusterExtraction's. Ties between equally large clusters go to the
// one holding the earliest subset entry, as PCL's.
// @throws Error when tolerance <= 0 or min_size < 1.
std::vector<std::uint32_t> LargestEuclideanCluster(const std::vector<Vec3f>& points,
                                                   const std::vector<std::uint32_t>& subset,
                                                   double tolerance, int min_size,
                                                   int threads = 0);

// The same with pcl::EuclideanClusterExtraction on a kd-tree (reference for tests).
std::vector<std::uint32_t> LargestEuclideanClusterPcl(const std::vector<Vec3f>& points,
                                                      const std::vector<std::uint32_t>& subset,
                                                      double tolerance, int min_size);

}  // namespace ironkit
