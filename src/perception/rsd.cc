// RSD options, the dispatch, and the PCL way: pcl::RSDEstimation as the authors' code
// (radius 0.03, plane radius 0.1, 5 subdivisions), run on index chunks in parallel (PCL's
// RSD is single-threaded) over one shared kd-tree. The fast kernel is rsd_fast.cc.
#include "perception/rsd.h"

#include <pcl/features/rsd.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "core/threads.h"
#include "perception/pcl_bridge.h"

namespace ironkit {

void RsdOptions::Check() const {
  IRONKIT_CHECK_OPTION(std::isfinite(radius) && radius > 0.0, "RsdOptions.radius", radius,
                       "finite and > 0 (m)");
  IRONKIT_CHECK_OPTION(std::isfinite(plane_radius) && plane_radius > 0.0,
                       "RsdOptions.plane_radius", plane_radius, "finite and > 0 (m)");
  IRONKIT_CHECK_OPTION(subdivisions >= 1 && subdivisions <= 1000, "RsdOptions.subdivisions",
                       subdivisions, "in [1, 1000]");
  IRONKIT_CHECK_OPTION(threads >= 0, "RsdOptions.threads", threads, ">= 0 (0 = all cores)");
  IRONKIT_CHECK_OPTION(cells_per_radius >= 0, "RsdOptions.cells_per_radius", cells_per_radius,
                       ">= 0 (0 = automatic)");
}

namespace {

// Checks the inputs; the points with a finite normal and position (the authors passed NaN-filtered
// normals with the unfiltered cloud, which PCL rejects: here they are neither queries nor
// neighbours); a result of NaN.
std::vector<std::uint32_t> Prepare(const std::vector<Vec3f>& points,
                                   const std::vector<Vec3f>& normals, const RsdOptions& options,
                                   RsdResult* result) {
  options.Check();
  IRONKIT_CHECK(points.size() == normals.size(), "ComputeRsd: ", points.size(), " points but ",
                normals.size(), " normals (must be one per point)");
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  result->r_min.assign(points.size(), kNaN);
  result->r_max.assign(points.size(), kNaN);
  std::vector<std::uint32_t> kept;
  kept.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (normals[i].allFinite() && points[i].allFinite()) kept.push_back(static_cast<std::uint32_t>(i));
  }
  return kept;
}

}  // namespace

RsdResult ComputeRsd(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                     const RsdOptions& options) {
  return options.implementation == RsdOptions::Implementation::kPcl
             ? ComputeRsdPcl(points, normals, options)
             : ComputeRsdFast(points, normals, options);
}

RsdResult ComputeRsdFast(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                         const RsdOptions& options) {
  RsdResult result;
  const std::vector<std::uint32_t> kept = Prepare(points, normals, options, &result);
  if (kept.empty()) return result;
  if (!sse2::RsdFastSupports(options.subdivisions)) return ComputeRsdPcl(points, normals, options);
  std::vector<Vec3f> kept_points(kept.size()), kept_normals(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    kept_points[k] = points[kept[k]];
    kept_normals[k] = normals[kept[k]];
  }
  std::vector<float> r_min, r_max;
  const SimdLevel level = ResolveSimd(options.simd);
#if defined(IRONKIT_HAVE_AVX2_KERNELS)
  if (level == SimdLevel::kAvx512) {
    avx512::ComputeRsdFastKept(kept_points, kept_normals, options, &r_min, &r_max);
  } else if (level == SimdLevel::kAvx2) {
    avx2::ComputeRsdFastKept(kept_points, kept_normals, options, &r_min, &r_max);
  } else {
    sse2::ComputeRsdFastKept(kept_points, kept_normals, options, &r_min, &r_max);
  }
#else
  (void)level;
  sse2::ComputeRsdFastKept(kept_points, kept_normals, options, &r_min, &r_max);
#endif
  for (std::size_t k = 0; k < kept.size(); ++k) {
    result.r_min[kept[k]] = r_min[k];
    result.r_max[kept[k]] = r_max[k];
  }
  return result;
}

RsdResult ComputeRsdPcl(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                        const RsdOptions& options) {
  RsdResult result;
  const std::vector<std::uint32_t> kept = Prepare(points, normals, options, &result);
  if (kept.empty()) return result;
  const auto cloud = ToPclXyz(points, kept);
  pcl::PointCloud<pcl::Normal>::Ptr cloud_normals(new pcl::PointCloud<pcl::Normal>);
  cloud_normals->resize(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    (*cloud_normals)[k].getNormalVector3fMap() = normals[kept[k]];
  }
  // One tree for all threads: Feature::initCompute only rebuilds it when its cloud differs.
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  const int threads = ResolveThreads(options.threads);
  const auto n = static_cast<std::int64_t>(kept.size());
  const std::int64_t chunks = std::min<std::int64_t>(n, 8 * static_cast<std::int64_t>(threads));
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::int64_t chunk = 0; chunk < chunks; ++chunk) {
    const std::int64_t begin = n * chunk / chunks, end = n * (chunk + 1) / chunks;
    pcl::IndicesPtr indices(new pcl::Indices);
    for (std::int64_t k = begin; k < end; ++k) indices->push_back(static_cast<pcl::index_t>(k));
    pcl::RSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalRadiiRSD> rsd;
    rsd.setInputCloud(cloud);
    rsd.setInputNormals(cloud_normals);
    rsd.setIndices(indices);
    rsd.setSearchMethod(tree);
    rsd.setRadiusSearch(options.radius);
    rsd.setPlaneRadius(options.plane_radius);
    rsd.setNrSubdivisions(options.subdivisions);
    pcl::PointCloud<pcl::PrincipalRadiiRSD> radii;
    rsd.compute(radii);
    for (std::int64_t k = begin; k < end && static_cast<std::size_t>(k - begin) < radii.size();
         ++k) {
      const pcl::PrincipalRadiiRSD& r = radii[static_cast<std::size_t>(k - begin)];
      // PCL writes 0, 0 when the ball holds fewer than 2 points: undefined.
      if (r.r_min == 0.f && r.r_max == 0.f) continue;
      result.r_min[kept[k]] = r.r_min;
      result.r_max[kept[k]] = r.r_max;
    }
  }
  return result;
}

}  // namespace ironkit
