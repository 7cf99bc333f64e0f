// WiLD: analytic values (plane, cylinder, sharp edge), agreement with the PCL way, NaN
// handling, the authors' bias option, determinism, options.
#include <gtest/gtest.h>

#include <cmath>

#include "core/check.h"
#include "perception/normals.h"
#include "perception/wild.h"
#include "perception_descriptor_test_clouds.h"

namespace ironkit {
namespace {

// Mean of cos(angle between normals) over the ball of radius r on a cylinder of radius R
// around a point (uniform area density, radial normals). A neighbour at angle phi around the
// axis and axial offset t is at chord distance^2 = 4 R^2 sin^2(phi/2) + t^2, so for each phi
// the ball holds an axial segment of length 2 w(phi), w = sqrt(r^2 - 4 R^2 sin^2(phi/2)), and
//   WiLD = int cos(phi) w(phi) dphi / int w(phi) dphi,  |phi| <= 2 asin(r / 2R).
double CylinderWild(double R, double r) {
  const double phi_max = 2 * std::asin(std::min(1.0, r / (2 * R)));
  const int n = 20000;  // Simpson
  double num = 0, den = 0;
  for (int i = 0; i <= n; ++i) {
    const double phi = -phi_max + 2 * phi_max * i / n;
    const double s = std::sin(phi / 2);
    const double w = std::sqrt(std::max(0.0, r * r - 4 * R * R * s * s));
    const double c = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    num += c * std::cos(phi) * w;
    den += c * w;
  }
  return num / den;
}

TEST(WildOptions, DefaultsAreValidAndBadValuesNamed) {
  EXPECT_NO_THROW(WildOptions().Check());
  WildOptions o;
  o.radius = 0;
  try {
    o.Check();
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("WildOptions.radius"), std::string::npos) << e.what();
  }
  o = WildOptions();
  o.threads = -3;
  EXPECT_THROW(o.Check(), Error);
  const std::vector<Vec3f> p = {Vec3f::Zero(), Vec3f::Ones()};
  const std::vector<Vec3f> n = {Vec3f::UnitZ()};
  EXPECT_THROW(ComputeWild(p, n, WildOptions()), Error);
  EXPECT_THROW(ComputeWildPcl(p, n, WildOptions()), Error);
}

TEST(ComputeWild, PlaneIsOne) {
  const auto points = testing::Plane(50, 0.003);
  const NormalsResult normals = EstimateNormals(points, NormalOptions());
  const auto wild = ComputeWild(points, normals.normals, WildOptions());
  for (float v : wild) EXPECT_NEAR(v, 1.0, 1e-6);
}

TEST(ComputeWild, CylinderMatchesTheAnalyticMeanCosine) {
  const double R = 0.05, r = 0.03;
  const double expected = CylinderWild(R, r);  // ~0.957
  EXPECT_GT(expected, 0.9);
  EXPECT_LT(expected, 0.99);
  const auto points = testing::Cylinder(R, 0.12, 0.001, 1.2);
  const NormalsResult normals = EstimateNormals(points, NormalOptions());  // rn = 0.02
  const auto wild = ComputeWild(points, normals.normals, WildOptions());
  int checked = 0;
  double worst = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3f& p = points[i];
    const double theta = std::atan2(p.x(), p.z() - 0.7);
    // Balls (and the normals' balls) must lie inside the sampled patch.
    if (std::abs(theta) * R > 1.2 * R - 0.055 || p.y() < 0.055 || p.y() > 0.065) continue;
    worst = std::max(worst, std::abs(wild[i] - expected));
    ++checked;
  }
  EXPECT_GT(checked, 50);
  // Lattice sampling of the ball (~2800 points) vs the integral: measured 2.6e-4.
  EXPECT_LT(worst, 1e-3) << "expected " << expected;
  // And clearly below a plane's 1 by the analytic amount.
  EXPECT_GT(1.0 - expected, 40 * 1e-3);
}

TEST(ComputeWild, SharpEdgeIsLow) {
  const auto points = testing::Roof(0.12, 0.12, 0.002);
  const NormalsResult normals = EstimateNormals(points, NormalOptions());
  const auto wild = ComputeWild(points, normals.normals, WildOptions());
  double ridge_max = 0, flat_min = 1;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3f& p = points[i];
    if (p.y() < 0.05 || p.y() > 0.07) continue;
    if (std::abs(p.x()) < 0.002) ridge_max = std::max(ridge_max, double(wild[i]));
    // Farther than normal radius + WiLD radius from the ridge, inside the patch.
    if (std::abs(p.x()) > 0.055 && std::abs(p.x()) < 0.05 + 0.03) flat_min = std::min(flat_min, double(wild[i]));
  }
  EXPECT_NEAR(flat_min, 1.0, 1e-6);
  // Normals within ~rn of the ridge are blended; farther ones are 45 degrees off the ridge
  // normal (cos = 0.707): the ridge value lies between.
  EXPECT_LT(ridge_max, 0.9);
  EXPECT_GT(ridge_max, 0.70);
}

// Fast vs PCL way on the same normals, and end to end (each with its own normals).
void ExpectAgreesWithPcl(const std::vector<Vec3f>& points, double tol_end_to_end, int min_k,
                         SimdLevel simd) {
  NormalOptions no;
  no.threads = 2;
  no.simd = simd;
  WildOptions wo;
  wo.threads = 2;
  wo.simd = simd;
  const NormalsResult pcl_normals = EstimateNormalsPcl(points, no);
  const NormalsResult fast_normals = EstimateNormals(points, no);
  std::vector<int> k_fast, k_pcl;
  const auto same_fast = ComputeWild(points, pcl_normals.normals, wo, &k_fast);
  const auto same_pcl = ComputeWildPcl(points, pcl_normals.normals, wo, &k_pcl);
  EXPECT_EQ(k_fast, k_pcl);
  const auto fast = ComputeWild(points, fast_normals.normals, wo);
  int compared = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(std::isnan(same_fast[i]), std::isnan(same_pcl[i])) << i;
    ASSERT_EQ(std::isnan(fast[i]), std::isnan(same_pcl[i])) << i;
    if (std::isnan(fast[i])) continue;
    EXPECT_NEAR(same_fast[i], same_pcl[i], 1e-6) << i;
    if (k_pcl[i] < min_k) continue;
    ++compared;
    EXPECT_NEAR(fast[i], same_pcl[i], tol_end_to_end) << i << " k " << k_pcl[i];
  }
  EXPECT_GT(compared, 0);
}

TEST(ComputeWild, AgreesWithPclOnPlaneCylinderRandomSurfaceAndSparsePoints) {
  for (SimdLevel simd : AvailableSimdLevels()) {
    SCOPED_TRACE(SimdName(simd));
    ExpectAgreesWithPcl(testing::Plane(50, 0.003), 1e-6, 1, simd);
    ExpectAgreesWithPcl(testing::Cylinder(0.04, 0.08, 0.002, 1.2), 1e-5, 1, simd);
    ExpectAgreesWithPcl(testing::RandomSurface(6000, 1), 1e-4, 10, simd);
    ExpectAgreesWithPcl(testing::SparseSurface(1000, 2), 1e-3, 10, simd);
  }
}

TEST(ComputeWild, NaNNormalsAreSkippedAndGiveNaN) {
  const auto points = testing::Plane(30, 0.004);
  std::vector<Vec3f> normals(points.size(), Vec3f::UnitZ());
  for (std::size_t i = 0; i < normals.size(); i += 5) normals[i] = Vec3f::Constant(std::nanf(""));
  // Tilted normals next to NaN ones: a NaN that leaked into a sum would show.
  for (std::size_t i = 1; i < normals.size(); i += 5) normals[i] = Vec3f(0.6f, 0.f, 0.8f);
  std::vector<int> k_fast, k_pcl;
  const auto fast = ComputeWild(points, normals, WildOptions(), &k_fast);
  const auto pcl = ComputeWildPcl(points, normals, WildOptions(), &k_pcl);
  EXPECT_EQ(k_fast, k_pcl);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i % 5 == 0) {
      EXPECT_TRUE(std::isnan(fast[i]));
      EXPECT_EQ(k_fast[i], 0);
      continue;
    }
    ASSERT_FALSE(std::isnan(fast[i])) << i;
    EXPECT_NEAR(fast[i], pcl[i], 1e-6);
    EXPECT_LT(fast[i], 1.0f);
  }
}

TEST(ComputeWild, AuthorsBiasOptionAddsOneOverK) {
  const auto points = testing::Plane(30, 0.004);
  const std::vector<Vec3f> normals(points.size(), Vec3f::UnitZ());
  WildOptions o;
  o.authors_plus_one_bias = true;
  std::vector<int> k;
  const auto biased = ComputeWild(points, normals, o, &k);
  const auto biased_pcl = ComputeWildPcl(points, normals, o);
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_GT(k[i], 0);
    EXPECT_NEAR(biased[i], 1.0 + 1.0 / k[i], 1e-6);
    EXPECT_NEAR(biased_pcl[i], biased[i], 1e-6);
  }
}

TEST(ComputeWild, SameBitsForAnyThreadCount) {
  const auto points = testing::RandomSurface(5000, 9);
  const NormalsResult normals = EstimateNormals(points, NormalOptions());
  WildOptions o;
  o.threads = 1;
  const auto one = ComputeWild(points, normals.normals, o);
  o.threads = 2;
  const auto two = ComputeWild(points, normals.normals, o);
  o.threads = 4;
  const auto four = ComputeWild(points, normals.normals, o);
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(std::isnan(one[i]), std::isnan(two[i]));
    if (std::isnan(one[i])) continue;
    ASSERT_EQ(one[i], two[i]) << i;
    ASSERT_EQ(one[i], four[i]) << i;
  }
}

}  // namespace
}  // namespace ironkit
