#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/check.h"
#include "perception/board_frame.h"
#include "perception/color.h"
#include "perception/detectors.h"
#include "perception/kmeans.h"
#include "perception/perception_options.h"
#include "perception/plane.h"
#include "perception/projection.h"
#include "perception/region.h"
#include "perception/segmentation.h"
#include "perception/skeleton_path.h"
#include "test_scenes.h"

namespace ironkit {
namespace {

TEST(Options, DefaultsAreValidAndArePaperValues) {
  PerceptionOptions o;
  EXPECT_NO_THROW(o.Check());
  EXPECT_DOUBLE_EQ(o.plane.distance_threshold, 0.02);
  EXPECT_DOUBLE_EQ(o.normals.radius, 0.02);
  EXPECT_DOUBLE_EQ(o.wild.radius, 0.03);
  EXPECT_DOUBLE_EQ(o.region.lower_threshold, 0.4);
  EXPECT_DOUBLE_EQ(o.region.upper_threshold, 0.95);
  EXPECT_EQ(o.region.erosion_size_px, 11);
  for (const std::string& d : RegisteredDetectors()) EXPECT_NO_THROW(DefaultOptionsFor(d).Check()) << d;
}

TEST(Options, InvalidValuesNameTheField) {
  PerceptionOptions o;
  o.region.lower_threshold = 0.99;
  try {
    o.Check();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("region.lower_threshold"), std::string::npos) << e.what();
  }
  o = PerceptionOptions();
  o.plane.distance_threshold = -1;
  EXPECT_THROW(o.Check(), Error);
  EXPECT_THROW(DefaultOptionsFor("nope"), Error);
}

// Floor at z=0 and a table top 0.8 m higher, both tilted by `tilt` about x: the plane found
// must be the table (highest along up), with the tilted normal.
class PlaneTilt : public ::testing::TestWithParam<double> {};

TEST_P(PlaneTilt, FindsTheHighestAlignedPlane) {
  const double tilt = GetParam() * M_PI / 180.0;
  const Eigen::AngleAxisd rot(tilt, Eigen::Vector3d::UnitX());
  std::vector<Vec3f> pts;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  for (double x = -1.0; x <= 1.0; x += 0.01)
    for (double y = -1.0; y <= 1.0; y += 0.01) pts.push_back((rot * Eigen::Vector3d(x, y, noise(rng))).cast<float>());
  for (double x = -0.5; x <= 0.5; x += 0.005)
    for (double y = -0.2; y <= 0.2; y += 0.005)
      pts.push_back((rot * Eigen::Vector3d(x, y, 0.8 + noise(rng))).cast<float>());
  // A wall (vertical plane) that must be rejected by the up prior.
  for (double y = -1.0; y <= 1.0; y += 0.01)
    for (double z = 0.0; z <= 1.5; z += 0.01) pts.push_back((rot * Eigen::Vector3d(1.2, y, z)).cast<float>());
  PlaneOptions options;  // up = +z (the tilt stays within the 25.8 deg cone)
  const PlaneResult r = FindBoardPlane(pts, options);
  ASSERT_TRUE(r.found);
  const Eigen::Vector3d n_expected = rot * Eigen::Vector3d::UnitZ();
  EXPECT_GT(r.coefficients.head<3>().dot(n_expected), 0.999);
  // Distance of the plane from the origin along its normal = 0.8 (the table).
  EXPECT_NEAR(-r.coefficients[3], 0.8, 0.005);
  // Every table point is an inlier (plus the wall's points within 2 cm of the table's height).
  EXPECT_GE(static_cast<double>(r.inliers.size()), 200.0 * 80.0);
}

INSTANTIATE_TEST_SUITE_P(Tilts, PlaneTilt, ::testing::Values(0.0, 5.0, 12.0, 20.0));

TEST(Plane, NoAlignedPlaneIsAResultNotAnError) {
  std::vector<Vec3f> wall;
  for (double y = -1.0; y <= 1.0; y += 0.01)
    for (double z = 0.0; z <= 1.5; z += 0.01) wall.emplace_back(1.2f, static_cast<float>(y), static_cast<float>(z));
  const PlaneResult r = FindBoardPlane(wall, PlaneOptions());
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.inliers.empty());
}

TEST(BoardFrame, MapsPlaneToZZero) {
  const Scan scene = testing::MakeBoardScene({});
  // Rotate the scene into a camera-like frame: up becomes (0,-1,-1)/sqrt2.
  const Eigen::Isometry3d cam_from_world(Eigen::AngleAxisd(3 * M_PI / 4, Eigen::Vector3d::UnitX()));
  std::vector<Vec3f> cam = Transform(cam_from_world, scene.points);
  PlaneOptions options;
  options.up = cam_from_world.linear() * Eigen::Vector3d::UnitZ();
  const PlaneResult r = FindBoardPlane(cam, options);
  ASSERT_TRUE(r.found);
  const Eigen::Isometry3d board_from_scan = BoardFromScan(cam, r.inliers, r.coefficients);
  const std::vector<Vec3f> board = Transform(board_from_scan, cam);
  double mean_z = 0;
  for (std::uint32_t i : r.inliers) mean_z += board[i].z();
  mean_z /= r.inliers.size();
  EXPECT_NEAR(mean_z, 0.0, 1e-3);
  // Long axis of the board (world x, 1.0 m) maps to board x.
  const Eigen::Vector3d x_world_in_board = board_from_scan.linear() * cam_from_world.linear() * Eigen::Vector3d::UnitX();
  EXPECT_GT(std::abs(x_world_in_board.x()), 0.99);
}

TEST(Color, HsvOfPrimaries) {
  const auto red = RgbToHsv({255, 0, 0});
  EXPECT_NEAR(red[0], 0.0, 1e-9);
  EXPECT_NEAR(red[1], 1.0, 1e-9);
  const auto green = RgbToHsv({0, 255, 0});
  EXPECT_NEAR(green[0], 1.0 / 3.0, 1e-9);
  const auto grey = RgbToHsv({128, 128, 128});
  EXPECT_NEAR(grey[1], 0.0, 1e-9);
  EXPECT_NEAR(grey[2], 128.0 / 255.0, 1e-9);
}

TEST(KMeans, SeparatesTwoBlobsDeterministically) {
  Eigen::MatrixXd x(200, 2);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.1);
  for (int i = 0; i < 200; ++i) x.row(i) << (i < 120 ? 0.0 : 3.0) + n(rng), n(rng);
  const KMeansResult a = KMeans(x, KMeansOptions());
  const KMeansResult b = KMeans(x, KMeansOptions());
  EXPECT_EQ(a.labels, b.labels);
  for (int i = 1; i < 120; ++i) EXPECT_EQ(a.labels[i], a.labels[0]);
  for (int i = 120; i < 200; ++i) EXPECT_NE(a.labels[i], a.labels[0]);
}

TEST(Segmentation, SeparatesGarmentFromBoardByColour) {
  const Scan scene = testing::MakeBoardScene({}, 0.004);
  std::vector<std::uint32_t> candidates;
  std::size_t garment_truth = 0;
  for (std::size_t i = 0; i < scene.size(); ++i) {
    if (scene.points[i].z() < -0.01) continue;
    candidates.push_back(static_cast<std::uint32_t>(i));
    if (scene.colors[i][0] == 200) ++garment_truth;
  }
  const SegmentationResult r = SegmentGarment(scene.points, scene.colors, candidates, SegmentationOptions());
  ASSERT_FALSE(r.garment.empty());
  for (std::uint32_t i : r.garment) EXPECT_EQ(scene.colors[i][0], 200) << i;
  EXPECT_EQ(r.garment.size(), garment_truth);
}

TEST(Region, ThresholdsKeepTheBandAndDropSpecks) {
  cv::Mat values(60, 60, CV_32F, cv::Scalar(1.0f));
  cv::Mat mask(60, 60, CV_8U, cv::Scalar(255));
  values(cv::Rect(10, 28, 40, 4)).setTo(0.6f);  // a band: 160 px
  values.at<float>(5, 5) = 0.6f;                // a one-pixel speck
  values.at<float>(50, 50) = 0.0f;              // the minimum (edge-like)
  RegionOptions o;
  o.dilation_size_px = 1;
  o.erosion_size_px = 1;
  const Region r = ExtractWrinkleRegion(values, mask, 0.005, o);
  EXPECT_EQ(cv::countNonZero(r.region), 160);
  EXPECT_EQ(r.blobs, 1);
  EXPECT_EQ(r.region.at<std::uint8_t>(5, 5), 0);
}

TEST(Region, ErosionLargerThanDilationRemovesTheBorder) {
  cv::Mat mask = cv::Mat::zeros(100, 100, CV_8U);
  mask(cv::Rect(20, 20, 60, 60)).setTo(255);
  RegionOptions o;  // dilation 7, erosion 11: net border removal of 2 px per side
  const cv::Mat inner = InnerMask(mask, o);
  EXPECT_EQ(inner.at<std::uint8_t>(50, 50), 255);
  EXPECT_EQ(inner.at<std::uint8_t>(21, 50), 0);
  EXPECT_EQ(inner.at<std::uint8_t>(23, 50), 255);
}

TEST(SkeletonPath, FollowsADrawnRidgeFromContourSide) {
  cv::Mat inner = cv::Mat::zeros(80, 120, CV_8U);
  inner(cv::Rect(5, 5, 110, 70)).setTo(255);
  cv::Mat blob = cv::Mat::zeros(80, 120, CV_8U);
  // A horizontal bar from col 10 (near the left contour) to col 70 (towards the middle).
  cv::rectangle(blob, cv::Rect(10, 38, 61, 5), cv::Scalar(255), cv::FILLED);
  const SkeletonPath p = ComputeIroningPath(blob, inner, PathOptions());
  ASSERT_GE(p.pixels.size(), 40u);
  EXPECT_LT(p.pixels.front().x(), 20);  // start: leaf closest to the contour (left end)
  EXPECT_GT(p.pixels.back().x(), 60);   // end: furthest (right end)
  for (const auto& px : p.pixels) EXPECT_NEAR(px.y(), 40, 2);
  // Consecutive path pixels are 8-neighbours.
  for (std::size_t i = 1; i < p.pixels.size(); ++i)
    EXPECT_LE((p.pixels[i] - p.pixels[i - 1]).cwiseAbs().maxCoeff(), 1);
  PathOptions authors;
  authors.authors_start_end = true;
  const SkeletonPath q = ComputeIroningPath(blob, inner, authors);
  ASSERT_FALSE(q.pixels.empty());
  EXPECT_GT(q.pixels.front().x(), 60);
}

TEST(SkeletonPath, HandlesLoopsAndSinglePixels) {
  cv::Mat inner(60, 60, CV_8U, cv::Scalar(255));
  cv::Mat ring = cv::Mat::zeros(60, 60, CV_8U);
  cv::circle(ring, {30, 30}, 15, cv::Scalar(255), 3);
  const SkeletonPath loop = ComputeIroningPath(ring, inner, PathOptions());
  EXPECT_TRUE(loop.loop);
  EXPECT_GT(loop.pixels.size(), 10u);
  cv::Mat dot = cv::Mat::zeros(60, 60, CV_8U);
  dot.at<std::uint8_t>(10, 10) = 255;
  const SkeletonPath one = ComputeIroningPath(dot, inner, PathOptions());
  ASSERT_EQ(one.pixels.size(), 1u);
  EXPECT_EQ(one.pixels[0], Eigen::Vector2i(10, 10));
}

TEST(Projection, ZBufferKeepsTheTopPointAndMeanAverages) {
  const std::vector<Vec3f> pts = {{0.0011f, 0.0011f, 0.0f}, {0.0012f, 0.0012f, 0.01f}, {0.02f, 0.02f, 0.0f}};
  const std::vector<float> vals = {0.2f, 0.8f, 0.5f};
  const ImageGrid grid = MakeGrid(pts, 0.005);
  ProjectionOptions z;
  const Projection pz = ProjectToImage(pts, vals, grid, z);
  const Eigen::Vector2i px = grid.PixelOf(0.0011, 0.0011);
  EXPECT_FLOAT_EQ(pz.values.at<float>(px.y(), px.x()), 0.8f);
  ProjectionOptions m;
  m.aggregate = ProjectionOptions::Aggregate::kMean;
  const Projection pm = ProjectToImage(pts, vals, grid, m);
  EXPECT_FLOAT_EQ(pm.values.at<float>(px.y(), px.x()), 0.5f);
  EXPECT_EQ(cv::countNonZero(pz.mask), 2);
  EXPECT_EQ(pz.pixel_of[0], pz.pixel_of[1]);
}

// A line along the garment's outline (a hem) is dropped; a wrinkle crossing the garment, which
// touches the outline at its ends, is kept; so is a blob in the middle.
TEST(EdgeBandGate, DropsBlobsAlongTheOutlineKeepsBlobsThatCrossIt) {
  cv::Mat inner = cv::Mat::zeros(60, 60, CV_8U);
  inner(cv::Rect(5, 5, 50, 50)).setTo(255);
  cv::Mat region = cv::Mat::zeros(60, 60, CV_8U);
  region(cv::Rect(12, 5, 30, 2)).setTo(255);   // hem: rows 5-6, at the top edge
  region(cv::Rect(28, 5, 3, 50)).setTo(255);   // crossing wrinkle, from edge to edge
  region(cv::Rect(45, 30, 4, 4)).setTo(255);   // blob in the middle (8 px from the edge)
  // The crossing wrinkle would merge with the hem: keep them apart by one column.
  region(cv::Rect(27, 5, 5, 2)).setTo(0);
  cv::Mat gated = region.clone();
  EXPECT_EQ(ApplyEdgeBandGate(gated, inner, 3.0, 0.6), 2);
  EXPECT_EQ(cv::countNonZero(gated(cv::Rect(12, 5, 15, 2))), 0);     // hem gone
  EXPECT_EQ(cv::countNonZero(gated(cv::Rect(28, 7, 3, 48))), 3 * 48);  // wrinkle kept whole
  EXPECT_EQ(cv::countNonZero(gated(cv::Rect(45, 30, 4, 4))), 16);
  // A 12 px band reaches the middle blob (7-10 px from the right edge); the crossing wrinkle
  // still has fewer than 60 % of its rows within 12 px of the top or bottom.
  cv::Mat wide = region.clone();
  EXPECT_EQ(ApplyEdgeBandGate(wide, inner, 12.0, 0.6), 1);
  EXPECT_EQ(cv::countNonZero(wide(cv::Rect(28, 7, 3, 48))), 3 * 48);
  // Through WrinkleRegion (the stage every detector uses): the option turns it off.
  RegionOptions off;
  off.min_blob_area_m2 = 0;
  off.min_blob_relief = 0;
  off.edge_band_m = 0;
  cv::Mat values;
  region.convertTo(values, CV_32F, 1.0 / 255.0);
  int blobs = 0;
  WrinkleRegion(values, inner, 0.5, 2.0, cv::Mat(), 0.005, off, &blobs);
  EXPECT_EQ(blobs, 4);  // the hem is two pieces (cut where the wrinkle meets it)
  RegionOptions on = off;
  on.edge_band_m = 0.015;  // 3 px of 5 mm
  WrinkleRegion(values, inner, 0.5, 2.0, cv::Mat(), 0.005, on, &blobs);
  EXPECT_EQ(blobs, 2);
}

}  // namespace
}  // namespace ironkit
