// The grid + union-find Euclidean clusters against PCL's EuclideanClusterExtraction.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <numeric>

#include "core/check.h"
#include "io/scan_io.h"
#include "perception/euclidean_cluster.h"
#include "perception_descriptor_test_clouds.h"

namespace ironkit {
namespace {

std::vector<std::uint32_t> All(std::size_t n) {
  std::vector<std::uint32_t> v(n);
  std::iota(v.begin(), v.end(), 0u);
  return v;
}

TEST(LargestEuclideanCluster, TwoSeparatedSheetsGiveTheBiggerOne) {
  std::vector<Vec3f> points = testing::Plane(30, 0.003);  // 900 points, 3 mm apart
  const std::size_t small = points.size();
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      points.emplace_back(0.5f + 0.003f * i, 0.5f + 0.003f * j, 0.8f);  // 400 points, far away
  const auto subset = All(points.size());
  const auto largest = LargestEuclideanCluster(points, subset, 0.005, 100);
  ASSERT_EQ(largest.size(), small);
  EXPECT_EQ(largest.front(), 0u);
  EXPECT_EQ(largest.back(), small - 1);
  // A gap of 6 mm (> 5 mm tolerance) splits the sheet; 2.9 mm does not.
  EXPECT_TRUE(LargestEuclideanCluster(points, subset, 0.002, 1).size() == 1);
  EXPECT_TRUE(LargestEuclideanCluster(points, subset, 0.005, 901).empty());
}

TEST(LargestEuclideanCluster, MatchesPclOnNoisySurfacesAndSparseClouds) {
  for (const auto& points : {testing::RandomSurface(6000, 3), testing::SparseSurface(3000, 4),
                             testing::SparseCube(2000, 5)}) {
    std::vector<std::uint32_t> subset;
    for (std::uint32_t i = 0; i < points.size(); i += 1 + i % 3) subset.push_back(i);  // a subset
    for (double tol : {0.002, 0.004, 0.008}) {
      const auto fast = LargestEuclideanCluster(points, subset, tol, 10, 2);
      const auto pcl = LargestEuclideanClusterPcl(points, subset, tol, 10);
      std::vector<std::uint32_t> only_one;
      std::set_symmetric_difference(fast.begin(), fast.end(), pcl.begin(), pcl.end(),
                                    std::back_inserter(only_one));
      EXPECT_TRUE(only_one.empty())
          << "tolerance " << tol << ", " << points.size() << " points: fast " << fast.size()
          << ", PCL " << pcl.size() << ", " << only_one.size() << " in one only, e.g. "
          << (only_one.empty() ? 0u : only_one.front());
    }
  }
}

TEST(LargestEuclideanCluster, MatchesPclOnARealSensorCloud) {
  const std::string path = std::string(IRONKIT_SHARED_DIR) + "/data/real/table_scene_mug_stereo_textured.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent (a clone without ../shared)";
  const Scan scan = ReadScan(path);
  std::vector<std::uint32_t> subset;
  for (std::uint32_t i = 0; i < scan.points.size(); i += 2) subset.push_back(i);
  for (double tol : {0.005, 0.01}) {
    const auto fast = LargestEuclideanCluster(scan.points, subset, tol, 100, 2);
    EXPECT_GT(fast.size(), 1000u);
    EXPECT_EQ(fast, LargestEuclideanClusterPcl(scan.points, subset, tol, 100)) << tol;
  }
}

TEST(LargestEuclideanCluster, EmptySubsetAndBadArguments) {
  const auto points = testing::Plane(5, 0.01);
  EXPECT_TRUE(LargestEuclideanCluster(points, {}, 0.005, 1).empty());
  EXPECT_THROW(LargestEuclideanCluster(points, All(points.size()), 0.0, 1), Error);
  EXPECT_THROW(LargestEuclideanCluster(points, All(points.size()), 0.005, 0), Error);
}

}  // namespace
}  // namespace ironkit
