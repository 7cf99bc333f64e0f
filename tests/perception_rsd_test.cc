// RSD: radii on a cylinder and a plane, undefined points, options; ironkit's kernel against
// pcl::RSDEstimation on the same normals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "perception/normals.h"
#include "perception/rsd.h"
#include "perception_descriptor_test_clouds.h"

namespace ironkit {
namespace {

TEST(RsdOptions, DefaultsAreTheAuthorsAndValid) {
  const RsdOptions o;
  EXPECT_NO_THROW(o.Check());
  EXPECT_EQ(o.radius, 0.03);
  EXPECT_EQ(o.plane_radius, 0.1);
  EXPECT_EQ(o.subdivisions, 5);
  RsdOptions bad;
  bad.subdivisions = 0;
  try {
    bad.Check();
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("RsdOptions.subdivisions"), std::string::npos);
  }
  bad = RsdOptions();
  bad.plane_radius = -1;
  EXPECT_THROW(bad.Check(), Error);
}

TEST(ComputeRsd, CylinderRadiiFollowPclsBinnedFit) {
  // On a cylinder of radius R the largest angle between normals at distance d is ~ d / R, and
  // the smallest is 0 (along the axis). PCL bins distances into 5 bins of width b = r/5 and
  // fits r = sum(a_k f_k) / sum(a_k^2) with f_k = (k + 0.5) b the bin centre; the largest
  // angle in bin k is reached near its upper edge, a_k = (k + 1) b / R, so
  //   r_fit = R sum (k+1)(k+0.5) / sum (k+1)^2 = R * 47.5 / 55,
  // then scaled by 0.9 ("systematic error correction"). The zero angles give no fit: the
  // other radius is plane_radius * 1.1.
  const double R = 0.04;
  const auto points = testing::Cylinder(R, 0.12, 0.002, 1.5);
  const NormalsResult normals = EstimateNormals(points, NormalOptions());
  const RsdResult rsd = ComputeRsd(points, normals.normals, RsdOptions());
  int checked = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3f& p = points[i];
    const double theta = std::atan2(p.x(), p.z() - 0.7);
    if (std::abs(theta) > 0.6 || p.y() < 0.05 || p.y() > 0.07) continue;
    ++checked;
    EXPECT_NEAR(rsd.r_min[i], 0.9 * 47.5 / 55 * R, 0.02 * R) << i;
    EXPECT_NEAR(rsd.r_max[i], 0.11, 1e-6) << i;
  }
  EXPECT_GT(checked, 50);
}

TEST(ComputeRsd, PlaneRadiiAreThePlaneRadius) {
  const auto points = testing::Plane(40, 0.003);
  const NormalsResult normals = EstimateNormals(points, NormalOptions());
  const RsdResult rsd = ComputeRsd(points, normals.normals, RsdOptions());
  // All angles 0: both fits fall back to plane_radius, scaled by 0.9 and 1.1.
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_NEAR(rsd.r_min[i], 0.09, 1e-6);
    EXPECT_NEAR(rsd.r_max[i], 0.11, 1e-6);
  }
}

TEST(ComputeRsd, UndefinedWhereNoNormalOrNoNeighbour) {
  auto points = testing::Plane(20, 0.004);
  std::vector<Vec3f> normals(points.size(), Vec3f::UnitZ());
  normals[7] = Vec3f::Constant(std::nanf(""));
  points.push_back(Vec3f(5, 5, 5));  // isolated
  normals.push_back(Vec3f::UnitZ());
  RsdOptions o;
  o.threads = 2;
  const RsdResult rsd = ComputeRsd(points, normals, o);
  EXPECT_TRUE(std::isnan(rsd.r_min[7]));
  EXPECT_TRUE(std::isnan(rsd.r_min.back()));
  EXPECT_TRUE(std::isnan(rsd.r_max.back()));
  EXPECT_FALSE(std::isnan(rsd.r_min[8]));
  EXPECT_THROW(ComputeRsd(points, std::vector<Vec3f>(3), o), Error);
}

// ironkit's RSD against pcl::RSDEstimation on the same normals: NaN at the same points, radii
// equal to float rounding (the bins and the angles' extremes are decided exactly as PCL).
void ExpectFastEqualsPcl(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                         const RsdOptions& options, double tolerance) {
  const RsdResult fast = ComputeRsdFast(points, normals, options);
  const RsdResult pcl = ComputeRsdPcl(points, normals, options);
  ASSERT_EQ(fast.r_min.size(), points.size());
  std::size_t defined = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(std::isnan(fast.r_min[i]), std::isnan(pcl.r_min[i])) << "point " << i;
    ASSERT_EQ(std::isnan(fast.r_max[i]), std::isnan(pcl.r_max[i])) << "point " << i;
    if (std::isnan(pcl.r_min[i])) continue;
    ++defined;
    worst = std::max({worst, std::abs(double(fast.r_min[i]) - pcl.r_min[i]),
                      std::abs(double(fast.r_max[i]) - pcl.r_max[i])});
  }
  EXPECT_GT(defined, points.size() / 2);
  EXPECT_LE(worst, tolerance);
}

TEST(ComputeRsdFast, EqualsPclOnACurvedNoisySurface) {
  const auto points = testing::RandomSurface(6000, 7);
  const NormalsResult normals = EstimateNormals(points, NormalOptions());
  RsdOptions o;
  o.threads = 2;
  ExpectFastEqualsPcl(points, normals.normals, o, 1e-6);
  o.subdivisions = 7;  // another bin count, and clamping at a smaller plane radius
  o.plane_radius = 0.05;
  ExpectFastEqualsPcl(points, normals.normals, o, 1e-6);
}

TEST(ComputeRsdFast, EqualsPclOnSparsePointsWithUndefinedNormals) {
  const auto points = testing::SparseSurface(3000, 3);
  NormalsResult normals = EstimateNormals(points, NormalOptions());
  RsdOptions o;
  ExpectFastEqualsPcl(points, normals.normals, o, 1e-6);
}

TEST(ComputeRsdFast, IsTheDefaultAndAgreesOnTheCylinder) {
  EXPECT_EQ(RsdOptions().implementation, RsdOptions::Implementation::kFast);
  const auto points = testing::Cylinder(0.04, 0.12, 0.002, 1.5);
  const NormalsResult normals = EstimateNormals(points, NormalOptions());
  ExpectFastEqualsPcl(points, normals.normals, RsdOptions(), 1e-6);
  for (SimdLevel level : AvailableSimdLevels()) {
    RsdOptions o;
    o.simd = level;
    o.cells_per_radius = 3;
    const RsdResult a = ComputeRsd(points, normals.normals, o);
    const RsdResult b = ComputeRsdPcl(points, normals.normals, o);
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (std::isnan(b.r_min[i])) continue;
      ASSERT_NEAR(a.r_min[i], b.r_min[i], 1e-6) << SimdName(level) << " point " << i;
    }
  }
}

}  // namespace
}  // namespace ironkit
