// TSDF volume, marching cubes and ICP tracking on analytic scenes (exact answers).
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/check.h"
#include "fusion/fuse.h"
#include "fusion_test_scenes.h"

namespace ironkit::fusion {
namespace {

using testing::AnalyticScene;
using testing::LookAt;
using testing::TestCamera;

TsdfOptions FourMm() {
  TsdfOptions o;
  o.voxel = 0.004;
  o.truncation = 0.02;
  return o;
}

std::vector<Eigen::Isometry3d> Orbit(int n) {
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < n; ++k) {
    const double a = 0.6 * k / std::max(1, n - 1) - 0.3;
    poses.push_back(LookAt(Eigen::Vector3d(0.8 * std::cos(a) - 0.1, 0.8 * std::sin(a), 0.7), Eigen::Vector3d(0.05, 0.05, 0.0)));
  }
  return poses;
}

TEST(TsdfOptions, DefaultsAreValidAndKinFus) {
  const TsdfOptions o;
  EXPECT_NO_THROW(o.Check());
  EXPECT_DOUBLE_EQ(o.voxel, 1.5 / 512);
  EXPECT_DOUBLE_EQ(o.truncation, 0.03);
  EXPECT_FLOAT_EQ(o.max_weight, 128.f);
  EXPECT_NO_THROW(TrackingOptions().Check());
  EXPECT_NO_THROW(FuseOptions().Check());
}

TEST(TsdfOptions, InvalidValuesNameTheField) {
  TsdfOptions o;
  o.truncation = o.voxel;  // less than 1.5 voxels
  try {
    o.Check();
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("TsdfOptions.truncation"), std::string::npos) << e.what();
  }
  o = TsdfOptions();
  o.voxel = std::nan("");
  EXPECT_THROW(o.Check(), Error);
}

TEST(TsdfVolume, MeshOfExactFramesLiesOnTheSurface) {
  const AnalyticScene scene;
  const PinholeCamera K = TestCamera();
  TsdfVolume volume(FourMm());
  for (const Eigen::Isometry3d& T : Orbit(5)) volume.Integrate(scene.Render(K, T), K, T);
  const PlyMesh mesh = volume.ExtractMesh();
  ASSERT_GT(mesh.points.size(), 5000u);
  double sq = 0, worst = 0;
  for (const Vec3f& p : mesh.points) {
    const double d = scene.Distance(p.cast<double>());
    sq += d * d;
    worst = std::max(worst, d);
  }
  const double rms = std::sqrt(sq / mesh.points.size());
  EXPECT_LT(rms, 0.0005) << "RMS distance to the analytic surface, m";
  EXPECT_LT(worst, 0.004);
  // Shared vertices: a triangulated surface has about two triangles per vertex; every index valid.
  EXPECT_GT(mesh.faces.size(), 1.7 * mesh.points.size());
  for (const auto& f : mesh.faces)
    for (std::uint32_t i : f) ASSERT_LT(i, mesh.points.size());
  // Colour follows the surface: vertices on the big sphere's top are red, on the floor green.
  ASSERT_EQ(mesh.colors.size(), mesh.points.size());
  int red = 0, green = 0, top = 0, floor = 0;
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    const Eigen::Vector3d p = mesh.points[i].cast<double>();
    if ((p - scene.spheres[0].centre).norm() < 0.125 && p.z() > 0.15) {
      ++top;
      red += mesh.colors[i][0] > 180 && mesh.colors[i][1] < 80;
    }
    if (std::abs(p.z()) < 0.002 && p.head<2>().norm() > 0.4) {
      ++floor;
      green += mesh.colors[i][1] > 160 && mesh.colors[i][0] < 90;
    }
  }
  ASSERT_GT(top, 50);
  ASSERT_GT(floor, 50);
  EXPECT_GT(red, 0.95 * top);
  EXPECT_GT(green, 0.95 * floor);
}

TEST(TsdfVolume, MeshDoesNotDependOnThreads) {
  const AnalyticScene scene;
  const PinholeCamera K = TestCamera(160, 120);
  PlyMesh meshes[2];
  for (int t = 0; t < 2; ++t) {
    TsdfOptions o = FourMm();
    o.threads = t + 1;
    TsdfVolume volume(o);
    for (const Eigen::Isometry3d& T : Orbit(3)) volume.Integrate(scene.Render(K, T), K, T);
    meshes[t] = volume.ExtractMesh();
  }
  ASSERT_EQ(meshes[0].points.size(), meshes[1].points.size());
  ASSERT_EQ(meshes[0].faces.size(), meshes[1].faces.size());
  for (std::size_t i = 0; i < meshes[0].points.size(); ++i) ASSERT_EQ(meshes[0].points[i], meshes[1].points[i]);
  for (std::size_t i = 0; i < meshes[0].faces.size(); ++i) ASSERT_EQ(meshes[0].faces[i], meshes[1].faces[i]);
}

TEST(TsdfVolume, RefusesToAllocateBeyondTheMemoryLimit) {
  const AnalyticScene scene;
  const PinholeCamera K = TestCamera(160, 120);
  TsdfOptions o = FourMm();
  o.max_memory_mb = 0.5;  // ~40 blocks
  TsdfVolume volume(o);
  try {
    volume.Integrate(scene.Render(K, Orbit(1)[0]), K, Orbit(1)[0]);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("more than the 0.5 MiB allowed"), std::string::npos) << e.what();
  }
  EXPECT_EQ(volume.BlockCount(), 0u);  // checked before allocating
}

TEST(TsdfVolume, RaycastFindsTheSurface) {
  const AnalyticScene scene;
  const PinholeCamera K = TestCamera(160, 120);
  TsdfVolume volume(FourMm());
  const auto poses = Orbit(3);
  for (const Eigen::Isometry3d& T : poses) volume.Integrate(scene.Render(K, T), K, T);
  std::vector<Eigen::Vector3f> pts, nrm;
  volume.Raycast(K, poses[1], &pts, &nrm);
  int hits = 0;
  double sq = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) continue;
    ++hits;
    const double d = scene.Distance(pts[i].cast<double>());
    sq += d * d;
    EXPECT_NEAR(nrm[i].norm(), 1.0, 1e-4);
  }
  EXPECT_GT(hits, 0.9 * pts.size());
  EXPECT_LT(std::sqrt(sq / hits), 0.001);  // a quarter voxel (the mesh: 0.5 mm)
}

TEST(Tracking, RecoversAKnownMotion) {
  const AnalyticScene scene;
  const PinholeCamera K = TestCamera();
  TsdfVolume volume(FourMm());
  const auto poses = Orbit(2);
  volume.Integrate(scene.Render(K, poses[0]), K, poses[0]);
  Eigen::Isometry3d moved = poses[0];
  moved.translation() += Eigen::Vector3d(0.02, -0.015, 0.01);
  moved.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix() * moved.linear();
  const TrackingResult r = TrackFrame(volume, scene.Render(K, moved), K, poses[0], TrackingOptions());
  ASSERT_TRUE(r.ok) << r.problem;
  const Eigen::Isometry3d err = moved.inverse() * r.world_from_camera;
  EXPECT_LT(err.translation().norm(), 0.001);
  EXPECT_LT(Eigen::AngleAxisd(err.rotation()).angle(), 0.002);
}

TEST(Tracking, ReportsALostTrack) {
  const AnalyticScene scene;
  const PinholeCamera K = TestCamera();
  TsdfVolume volume(FourMm());
  const Eigen::Isometry3d first = Orbit(1)[0];
  volume.Integrate(scene.Render(K, first), K, first);
  // The camera turned to look at empty floor far away: nothing of the model overlaps.
  const Eigen::Isometry3d away = LookAt(Eigen::Vector3d(0.2, -0.6, 0.5), Eigen::Vector3d(0.2, -0.95, 0.0));
  const TrackingResult r = TrackFrame(volume, scene.Render(K, away), K, first, TrackingOptions());
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.problem.empty());
}

// A floor (no spheres; a checkerboard of `checker` m squares when > 0) seen from above, then
// from `slid`: the camera moved by `move` (world) and turned by `turn` rad about the vertical;
// tracked with the first frame as the colour reference.
TrackingResult TrackAlongTheFloor(double checker, const Eigen::Vector3d& move, double turn, Eigen::Isometry3d* slid,
                                  double color_weight = 0.0) {
  AnalyticScene scene;
  scene.spheres.clear();
  scene.checker = checker;
  const PinholeCamera K = TestCamera();
  TsdfVolume volume(FourMm());
  const Eigen::Isometry3d first = LookAt(Eigen::Vector3d(0.0, -0.2, 0.8), Eigen::Vector3d(0.0, 0.0, 0.0));
  const DepthImage first_image = scene.Render(K, first);
  volume.Integrate(first_image, K, first);
  *slid = first;
  slid->translation() += move;
  slid->linear() = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * first.linear();
  TrackingOptions o;
  o.color_weight = color_weight;
  return TrackFrame(volume, scene.Render(K, *slid), K, first, o, ColorReference{&first_image, first});
}

// A floor of one colour: moving along it changes neither the depth nor the image. The old code
// stepped metres along the null directions and reported "too few correspondences", not why.
TEST(Tracking, NamesADegenerateSceneAsLost) {
  Eigen::Isometry3d slid;
  const TrackingResult r = TrackAlongTheFloor(0.0, Eigen::Vector3d(0.02, 0.01, 0.0), 0.0, &slid);
  EXPECT_FALSE(r.ok) << "tracked " << (r.world_from_camera.translation() - slid.translation()).norm() * 1000
                     << " mm from the true pose";
  EXPECT_NE(r.problem.find("degenerate"), std::string::npos) << r.problem;
  EXPECT_LT(r.conditioning, TrackingOptions().min_conditioning);
}

// The same floor with a checkerboard on it: the colour term (Open3D's weight) sees the slide
// that depth cannot.
TEST(Tracking, ColourTermTracksAlongATexturedPlane) {
  Eigen::Isometry3d slid;
  const TrackingResult r = TrackAlongTheFloor(0.05, Eigen::Vector3d(0.012, 0.008, 0.0), 0.01, &slid, 1.0 - 0.968);
  ASSERT_TRUE(r.ok) << r.problem;
  // Measured 0.84 mm, 0.042 deg (of a 14 mm, 0.57 deg motion; depth alone: degenerate). The
  // rest is the colour term's own error on a point-sampled checkerboard's hard edges.
  const Eigen::Isometry3d err = slid.inverse() * r.world_from_camera;
  EXPECT_LT(err.translation().norm(), 0.0015);
  EXPECT_LT(Eigen::AngleAxisd(err.rotation()).angle(), 0.002);
  EXPECT_GT(r.color_inliers, 1000);
}

TEST(Trajectory, RmsErrorIsRelativeToTheFirstPose) {
  std::vector<Eigen::Isometry3d> truth(3, Eigen::Isometry3d::Identity()), est(3, Eigen::Isometry3d::Identity());
  for (int k = 0; k < 3; ++k) {
    truth[k].translation() = Eigen::Vector3d(0.1 * k, 0, 0);
    est[k].translation() = Eigen::Vector3d(5 + 0.1 * k, 0, k == 2 ? 0.003 : 0.0);  // offset cancels
  }
  EXPECT_NEAR(TrajectoryRmsError(truth, est), 0.003 / std::sqrt(3.0), 1e-12);
}

}  // namespace
}  // namespace ironkit::fusion
