// EstimateUpFromEvidence: the direction of the best supported family of parallel planes,
// signed by the strongest evidence the scan carries (normals, viewpoint, occlusion, sensor
// side, z-up prior).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <random>

#include "io/scan_io.h"
#include "perception/plane.h"
#include "perception/up_axis.h"

namespace ironkit {
namespace {

// A w x h noisy plane through `centre` with unit normal `n` (3 mm grid), appended to points.
void AddPlane(const Eigen::Vector3d& centre, const Eigen::Vector3d& n, double w, double h, std::vector<Vec3f>* points,
              unsigned seed = 3) {
  const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (double i = -w / 2; i < w / 2; i += 0.003)
    for (double j = -h / 2; j < h / 2; j += 0.003) points->push_back((centre + i * a + j * b + noise(rng) * n).cast<float>());
}

// A fold 4 cm high and 30 cm long lying on the plane, on the side of `up`.
void AddFold(const Eigen::Vector3d& centre, const Eigen::Vector3d& up, std::vector<Vec3f>* points) {
  const Eigen::Vector3d a = up.unitOrthogonal(), b = up.cross(a);
  for (double i = -0.15; i < 0.15; i += 0.003)
    for (double j = -0.05; j < 0.05; j += 0.003)
      points->push_back((centre + i * a + j * b + 0.04 * std::exp(-j * j / (2 * 0.02 * 0.02)) * up).cast<float>());
}

TEST(EstimateUpFromEvidence, CameraFrameBoardFacesTheSensorAtTheOrigin) {
  // Camera at the origin looking along +z, y down: a board 1.2 m ahead seen from above at 45
  // degrees. Its up (toward the sensor) is (0, -1, -1)/sqrt(2).
  const Eigen::Vector3d up = Eigen::Vector3d(0, -1, -1).normalized();
  std::vector<Vec3f> points;
  AddPlane({0, 0.4, 1.2}, -up, 0.6, 0.4, &points);
  const UpAxisResult r = EstimateUpFromEvidence(MakeScan(points), PlaneOptions());
  ASSERT_TRUE(r.found);
  EXPECT_GT(r.up.dot(up), 0.999) << r.up.transpose();
  EXPECT_EQ(r.source, "sensor_at_origin");
  EXPECT_TRUE(r.warnings.empty());
}

TEST(EstimateUpFromEvidence, CameraLookingStraightDownIsNotTakenForZUp) {
  // The real uc3m frames: a table 1.05 m along +z of the sensor, a towel fold on it. The
  // normal is along z, but up is -z (toward the sensor), never the "already z-up" guess.
  std::vector<Vec3f> points;
  AddPlane({0, 0, 1.05}, {0, 0, 1}, 0.8, 0.6, &points);
  AddFold({0.1, 0.05, 1.05}, {0, 0, -1}, &points);
  const UpAxisResult r = EstimateUpFromEvidence(MakeScan(points), PlaneOptions());
  ASSERT_TRUE(r.found);
  EXPECT_LT(r.up.z(), -0.999) << r.up.transpose();
  EXPECT_EQ(r.source, "sensor_at_origin");
  EXPECT_TRUE(r.warnings.empty());  // the fold is on the sensor's side: occlusion agrees
}

TEST(EstimateUpFromEvidence, ZUpWorldFrameWithTheOriginOnTheFloorFollowsTheOcclusion) {
  // A z-up room frame with its origin on the floor: the origin is no sensor (it lies on a
  // plane of the family), so the occlusion decides: a fold on the board and nothing just
  // under board or floor say up is +z.
  std::vector<Vec3f> points;
  AddPlane({0, 0, 0}, {0, 0, 1}, 2.0, 1.2, &points, 1);
  AddPlane({0.5, 0.2, 0.9}, {0, 0, 1}, 1.2, 0.4, &points, 2);
  AddFold({0.5, 0.2, 0.9}, {0, 0, 1}, &points);
  const UpAxisResult r = EstimateUpFromEvidence(MakeScan(points), PlaneOptions());
  EXPECT_GT(r.up.z(), 0.999) << r.up.transpose();
  EXPECT_EQ(r.source, "occlusion");
  EXPECT_TRUE(r.warnings.empty());
}

TEST(EstimateUpFromEvidence, DisagreeingEvidenceIsAWarning) {
  // A table 0.8 m above the origin with a fold on its +z side: the origin (taken as the
  // sensor) says -z and decides, the fold says +z: the answer carries a warning.
  std::vector<Vec3f> points;
  AddPlane({0.5, 0.2, 0.8}, {0, 0, 1}, 0.8, 0.6, &points);
  AddFold({0.5, 0.2, 0.8}, {0, 0, 1}, &points);
  const UpAxisResult r = EstimateUpFromEvidence(MakeScan(points), PlaneOptions());
  EXPECT_LT(r.up.z(), -0.999) << r.up.transpose();
  EXPECT_EQ(r.source, "sensor_at_origin");
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("occlusion"), std::string::npos) << r.warnings[0];
}

TEST(EstimateUpFromEvidence, MeshFacesOrientedTowardTheFreeSpaceDecide) {
  // A triangulated plane whose faces (right-hand winding) point along -x, far from the origin
  // on the -x side: the faces win over the origin's side.
  Scan scan;
  const int n = 120;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) scan.points.emplace_back(2.0f, 0.004f * i, 0.004f * j);
  for (std::size_t k = 0; k < scan.points.size(); ++k) scan.input_index.push_back(static_cast<std::uint32_t>(k));
  scan.input_vertex_count = scan.points.size();
  const auto id = [&](int i, int j) { return static_cast<std::uint32_t>(i * n + j); };
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      // (p(i+1,j) - p(i,j)) x (p(i,j+1) - p(i,j)) = (0,dy,0) x (0,0,dz) = +x; reversed: -x.
      scan.faces.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
      scan.faces.push_back({id(i + 1, j), id(i, j + 1), id(i + 1, j + 1)});
    }
  const UpAxisResult r = EstimateUpFromEvidence(scan, PlaneOptions());
  EXPECT_LT(r.up.x(), -0.999) << r.up.transpose();
  EXPECT_EQ(r.source, "normals");
}

TEST(EstimateUpFromEvidence, FloorAndBoardOutweighALargerWall) {
  // z-up room: a 2 x 1.5 m wall (3 m^2) is larger than the floor strip seen (1.6 m^2) and the
  // board (0.5 m^2) together, but floor and board are two parallel levels: the horizontal family.
  std::vector<Vec3f> points;
  AddPlane({0, 1.0, 1.0}, {0, -1, 0}, 2.0, 1.5, &points, 1);   // wall behind, normal -y
  AddPlane({0, 0.0, 0.0}, {0, 0, 1}, 2.0, 0.8, &points, 2);    // floor
  AddPlane({0, 0.0, 0.9}, {0, 0, 1}, 1.2, 0.4, &points, 3);    // board
  AddFold({0, 0, 0.9}, {0, 0, 1}, &points);
  for (auto& p : points) p += Vec3f(0, -2.0f, 0);  // the sensor (origin) stands in front
  const UpAxisResult r = EstimateUpFromEvidence(MakeScan(points), PlaneOptions());
  EXPECT_GT(std::abs(r.up.z()), 0.99) << r.up.transpose();
  EXPECT_GT(r.up.z(), 0) << "source " << r.source;
}

TEST(EstimateUpFromEvidence, NoPlaneKeepsTheGivenUp) {
  PlaneOptions o;
  o.up = {0, 0, 2};
  const UpAxisResult r = EstimateUpFromEvidence(MakeScan({Vec3f(0, 0, 1), Vec3f(0.1f, 0, 1)}), o);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.up, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(r.source, "fallback");
}

TEST(EstimateUpFromEvidence, PcdViewpointIsTheSensor) {
  // A plane through the origin (so the origin says nothing) with the PCD's VIEWPOINT 1 m
  // below it: up is -z, from the viewpoint.
  const auto dir = std::filesystem::temp_directory_path() / "ironkit_up_viewpoint";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "plane.pcd").string();
  std::vector<Vec3f> points;
  AddPlane({0, 0, 0}, {0, 0, 1}, 0.6, 0.6, &points);
  {
    std::ofstream out(path);
    out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << points.size()
        << "\nHEIGHT 1\nVIEWPOINT 0 0 -1 1 0 0 0\nPOINTS " << points.size() << "\nDATA ascii\n";
    for (const Vec3f& p : points) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  }
  const Scan scan = ReadScan(path);
  ASSERT_TRUE(scan.sensor_origin.has_value());
  EXPECT_FLOAT_EQ(scan.sensor_origin->z(), -1.0f);
  const UpAxisResult r = EstimateUpFromEvidence(scan, PlaneOptions());
  EXPECT_LT(r.up.z(), -0.999) << r.up.transpose();
  EXPECT_EQ(r.source, "viewpoint");
  std::filesystem::remove_all(dir);
}

TEST(FindBoardPlane, EstimatedUpFindsATiltedCameraFrameBoard) {
  const Eigen::Vector3d up = Eigen::Vector3d(0, -1, -1).normalized();
  std::vector<Vec3f> points;
  AddPlane({0, 0.4, 1.2}, up, 0.6, 0.4, &points);
  PlaneOptions o;  // up = +z: 45 degrees off, so the board is not an aligned plane
  const PlaneResult fixed = FindBoardPlane(points, o);
  EXPECT_LT(fixed.found ? std::abs(fixed.coefficients.head<3>().dot(up)) : 0.0, 0.99);
  o.estimate_up = true;
  const PlaneResult r = FindBoardPlane(points, o);
  ASSERT_TRUE(r.found);
  EXPECT_GT(r.up.dot(up), 0.999);
  EXPECT_GT(r.coefficients.head<3>().dot(up), 0.999);
}

TEST(FindBoardPlane, ASmallBoxTopAboveTheBoardIsNotTheBoard) {
  // z-up: board 1.2 x 0.4 m at 0.9 m; a 0.25 x 0.25 m box top at 1.0 m (higher, so the paper's
  // highest-plane rule alone would take it). The shape prior keeps the board.
  std::vector<Vec3f> points;
  AddPlane({0, 0, 0.9}, {0, 0, 1}, 1.2, 0.4, &points, 1);
  AddPlane({0.9, 0.5, 1.0}, {0, 0, 1}, 0.25, 0.25, &points, 2);
  PlaneOptions o;
  o.min_inlier_fraction = 0.01;
  const PlaneResult r = FindBoardPlane(points, o);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(-r.coefficients[3], 0.9, 0.01);
  EXPECT_EQ(r.rejected_by_shape, 1);
  o.min_board_area = 0;
  o.min_board_width = 0;  // the paper's rule
  EXPECT_NEAR(-FindBoardPlane(points, o).coefficients[3], 1.0, 0.01);
}

TEST(FindBoardPlane, RefitKeepsTheBoardLevelBesideAShelfAndUnderHangingCloth) {
  // z-up board 1.2 x 0.4 m at 0.9 m with a garment 3 mm proud on it, cloth hanging 2 cm down
  // over its front edge, and a level shelf 1.5 cm higher 5 cm behind it: inside RANSAC's 2 cm
  // band all of it pulls the least-squares fit; the refit must stay level and on the board (the
  // largest connected level surface; a shelf larger than the board would win: a known limit).
  std::vector<Vec3f> points;
  AddPlane({0, 0, 0.9}, {0, 0, 1}, 1.2, 0.4, &points, 1);
  AddPlane({0, 0, 0.903}, {0, 0, 1}, 0.6, 0.3, &points, 2);
  AddPlane({0, 0.45, 0.915}, {0, 0, 1}, 0.6, 0.4, &points, 4);
  for (double x = -0.3; x < 0.3; x += 0.003)
    for (double t = 0; t < 0.03; t += 0.002) points.emplace_back(x, -0.2 - 0.3 * t, 0.9 - 0.7 * t);
  PlaneOptions o;
  o.min_inlier_fraction = 0.01;
  const auto tilt_deg = [](const PlaneResult& r) { return std::acos(std::min(1.0, r.coefficients[2])) * 180 / M_PI; };
  const PlaneResult refined = FindBoardPlane(points, o);
  ASSERT_TRUE(refined.found);
  EXPECT_LT(tilt_deg(refined), 0.1);
  EXPECT_NEAR(-refined.coefficients[3], 0.9015, 0.003);  // the board and the garment on it, not the shelf
  o.refine_distance = 0;  // the paper: RANSAC's own fit
  const PlaneResult plain = FindBoardPlane(points, o);
  ASSERT_TRUE(plain.found);
  EXPECT_GT(tilt_deg(plain), 0.3) << "the scene no longer tilts RANSAC's fit: the test proves nothing";
}

}  // namespace
}  // namespace ironkit
