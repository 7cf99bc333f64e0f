// Fast exact normals: analytic cases, agreement with the PCL way, determinism, options.
#include <gtest/gtest.h>

#include <cmath>

#include "core/check.h"
#include "perception/normals.h"
#include "perception_descriptor_test_clouds.h"

namespace ironkit {
namespace {

// Compares the fast normals with the PCL way: identical NaN pattern; component and
// curvature differences within `tol` for points whose ball holds >= min_ball points.
void ExpectAgreesWithPcl(const std::vector<Vec3f>& points, const NormalOptions& options,
                         double tol, int min_ball) {
  const NormalsResult fast = EstimateNormals(points, options);
  const NormalsResult pcl = EstimateNormalsPcl(points, options);
  const std::vector<int> ball = testing::BallSizes(points, options.radius);
  ASSERT_EQ(fast.normals.size(), points.size());
  ASSERT_EQ(pcl.normals.size(), points.size());
  int compared = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(fast.normals[i].allFinite(), pcl.normals[i].allFinite()) << "point " << i;
    ASSERT_EQ(fast.normals[i].allFinite(), ball[i] >= 3) << "point " << i;
    if (!fast.normals[i].allFinite() || ball[i] < min_ball) continue;
    ++compared;
    EXPECT_LE((fast.normals[i] - pcl.normals[i]).cwiseAbs().maxCoeff(), tol)
        << "point " << i << " fast " << fast.normals[i].transpose() << " pcl "
        << pcl.normals[i].transpose() << " ball " << ball[i];
    EXPECT_NEAR(fast.curvature[i], pcl.curvature[i], tol) << "point " << i;
    EXPECT_NEAR(fast.normals[i].norm(), 1.0, 1e-5);
  }
  EXPECT_GT(compared, 0);
}

TEST(NormalOptions, DefaultsAreValidAndBadValuesNamed) {
  EXPECT_NO_THROW(NormalOptions().Check());
  NormalOptions o;
  o.radius = -0.01;
  try {
    o.Check();
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("NormalOptions.radius"), std::string::npos) << e.what();
  }
  o = NormalOptions();
  o.viewpoint.x() = std::nanf("");
  EXPECT_THROW(o.Check(), Error);
  o = NormalOptions();
  o.threads = -1;
  EXPECT_THROW(o.Check(), Error);
  o = NormalOptions();
  o.cells_per_radius = -2;
  EXPECT_THROW(EstimateNormals({Vec3f::Zero()}, o), Error);
}

TEST(EstimateNormals, PlaneNormalsPointToTheViewpointWithZeroCurvature) {
  const auto points = testing::Plane(60, 0.002);
  NormalOptions o;
  NormalsResult r = EstimateNormals(points, o);
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_TRUE(r.normals[i].allFinite());
    EXPECT_NEAR(r.normals[i].z(), 1.0, 1e-6);
    EXPECT_NEAR(r.curvature[i], 0.0, 1e-6);
  }
  o.viewpoint = Vec3f(0, 0, -1000);
  r = EstimateNormals(points, o);
  EXPECT_NEAR(r.normals[100].z(), -1.0, 1e-6);
}

TEST(EstimateNormals, CylinderNormalsAreRadial) {
  // On a cylinder the ball's PCA normal is radial by symmetry (away from the patch ends).
  const double R = 0.05;
  const auto points = testing::Cylinder(R, 0.1, 0.0015, 1.0);
  const NormalsResult r = EstimateNormals(points, NormalOptions());
  int checked = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3f& p = points[i];
    const double theta = std::atan2(p.x(), p.z() - 0.7);
    if (std::abs(theta) > 0.5 || p.y() < 0.03 || p.y() > 0.07) continue;
    const Vec3f radial = Vec3f(p.x(), 0.f, p.z() - 0.7f).normalized();
    EXPECT_NEAR(r.normals[i].dot(radial), 1.0, 2e-5) << i;
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

TEST(EstimateNormals, AgreesWithPclOnPlaneCylinderRandomSurfaceAndSparsePoints) {
  for (SimdLevel simd : AvailableSimdLevels()) {
    SCOPED_TRACE(SimdName(simd));
    NormalOptions o;
    o.threads = 2;
    o.simd = simd;
    ExpectAgreesWithPcl(testing::Plane(50, 0.003), o, 1e-5, 3);
    ExpectAgreesWithPcl(testing::Cylinder(0.04, 0.08, 0.002, 1.2), o, 1e-5, 3);
    ExpectAgreesWithPcl(testing::RandomSurface(6000, 1), o, 1e-4, 10);
    // Sparse: balls of 3..10 points are nearly degenerate; PCL's float covariance shows there.
    ExpectAgreesWithPcl(testing::SparseSurface(1000, 2), o, 1e-3, 10);
  }
}

TEST(EstimateNormals, EveryKernelVariantGivesTheSameNormals) {
  const auto points = testing::RandomSurface(5000, 5);
  NormalOptions o;
  o.simd = SimdLevel::kSse2;
  const NormalsResult base = EstimateNormals(points, o);
  for (SimdLevel simd : AvailableSimdLevels()) {
    o.simd = simd;
    const NormalsResult r = EstimateNormals(points, o);
    EXPECT_EQ(r.neighbors, base.neighbors) << SimdName(simd);
    for (std::size_t i = 0; i < points.size(); ++i) {
      ASSERT_EQ(r.normals[i].allFinite(), base.normals[i].allFinite()) << i;
      if (!r.normals[i].allFinite()) continue;
      ASSERT_LE((r.normals[i] - base.normals[i]).cwiseAbs().maxCoeff(), 1e-6)
          << SimdName(simd) << " point " << i;
    }
  }
}

TEST(SimdLevel, NamesRoundTripAndUnknownNamesAreRejected) {
  for (SimdLevel level : {SimdLevel::kAuto, SimdLevel::kSse2, SimdLevel::kAvx2, SimdLevel::kAvx512}) {
    EXPECT_EQ(ParseSimd(SimdName(level)), level);
  }
  EXPECT_THROW(ParseSimd("neon"), Error);
  EXPECT_EQ(ResolveSimd(SimdLevel::kSse2), SimdLevel::kSse2);
  EXPECT_EQ(ResolveSimd(SimdLevel::kAuto), AvailableSimdLevels().back());
}

TEST(EstimateNormals, SameBitsForAnyThreadCountAndCellSize) {
  const auto points = testing::RandomSurface(5000, 4);
  NormalOptions o;
  o.threads = 1;
  const NormalsResult one = EstimateNormals(points, o);
  o.threads = 2;
  const NormalsResult two = EstimateNormals(points, o);
  o.threads = 3;
  const NormalsResult three = EstimateNormals(points, o);
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(one.normals[i], two.normals[i]) << i;
    ASSERT_EQ(one.normals[i], three.normals[i]) << i;
    ASSERT_EQ(one.curvature[i], two.curvature[i]) << i;
  }
  o.cells_per_radius = 2;  // other grid: same neighbourhoods, sums in another order
  const NormalsResult coarse = EstimateNormals(points, o);
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_LE((coarse.normals[i] - one.normals[i]).cwiseAbs().maxCoeff(), 1e-6) << i;
  }
}

TEST(EstimateNormals, FewerThanThreePointsGiveNaN) {
  const std::vector<Vec3f> points = {Vec3f(0, 0, 0), Vec3f(0.001f, 0, 0), Vec3f(1, 1, 1)};
  const NormalsResult r = EstimateNormals(points, NormalOptions());
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(r.normals[i].allFinite());
    EXPECT_TRUE(std::isnan(r.curvature[i]));
  }
  EXPECT_TRUE(EstimateNormals({}, NormalOptions()).normals.empty());
}

}  // namespace
}  // namespace ironkit
