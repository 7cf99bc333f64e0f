// EstimateUpAxis: the largest plane's normal, signed toward the sensor in a camera frame and
// toward +z in a frame that is already z-up.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "perception/plane.h"

namespace ironkit {
namespace {

// A 60 x 40 cm noisy plane through `centre` with unit normal `n`, plus a few stray points.
std::vector<Vec3f> PlaneCloud(const Eigen::Vector3d& centre, const Eigen::Vector3d& n) {
  const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.001);
  std::uniform_real_distribution<double> stray(-0.5, 0.5);
  std::vector<Vec3f> points;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 130; ++j)
      points.push_back((centre + (i * 0.003 - 0.3) * a + (j * 0.003 - 0.2) * b + noise(rng) * n).cast<float>());
  for (int k = 0; k < 500; ++k)
    points.push_back((centre + Eigen::Vector3d(stray(rng), stray(rng), stray(rng))).cast<float>());
  return points;
}

TEST(EstimateUpAxis, CameraFrameBoardGivesTheNormalFacingTheSensor) {
  // Camera at the origin looking along +z, y down: a board 1.2 m ahead, seen from above at 45
  // degrees. Its up (toward the sensor) is (0, -1, -1)/sqrt(2).
  const Eigen::Vector3d up = Eigen::Vector3d(0, -1, -1).normalized();
  const Eigen::Vector3d est = EstimateUpAxis(PlaneCloud({0, 0.4, 1.2}, -up), PlaneOptions());
  EXPECT_GT(est.dot(up), 0.999) << est.transpose();
}

TEST(EstimateUpAxis, ZUpFrameGivesPlusZWhateverTheOrigin) {
  // A table 0.8 m above a robot-base origin: the origin is below the plane, yet up is +z.
  const Eigen::Vector3d est = EstimateUpAxis(PlaneCloud({0.5, 0.2, 0.8}, {0, 0, -1}), PlaneOptions());
  EXPECT_GT(est.z(), 0.999) << est.transpose();
}

TEST(EstimateUpAxis, NoPlaneKeepsTheGivenUp) {
  PlaneOptions o;
  o.up = {0, 0, 2};
  const std::vector<Vec3f> few = {Vec3f(0, 0, 1), Vec3f(0.1f, 0, 1)};
  EXPECT_EQ(EstimateUpAxis(few, o), Eigen::Vector3d(0, 0, 1));
}

TEST(FindBoardPlane, EstimatedUpFindsATiltedCameraFrameBoard) {
  const Eigen::Vector3d up = Eigen::Vector3d(0, -1, -1).normalized();
  const auto points = PlaneCloud({0, 0.4, 1.2}, up);
  PlaneOptions o;  // up = +z: 45 degrees off, so the board is not an aligned plane
  const PlaneResult fixed = FindBoardPlane(points, o);
  EXPECT_LT(fixed.found ? std::abs(fixed.coefficients.head<3>().dot(up)) : 0.0, 0.99);
  o.estimate_up = true;
  const PlaneResult r = FindBoardPlane(points, o);
  ASSERT_TRUE(r.found);
  EXPECT_GT(r.up.dot(up), 0.999);
  EXPECT_GT(r.coefficients.head<3>().dot(up), 0.999);
}

}  // namespace
}  // namespace ironkit
