#include <random>
#include <algorithm>
#include <gtest/gtest.h>

#include <cmath>

#include "core/check.h"
#include "perception/detectors.h"
#include "perception/options_json.h"
#include "perception/pipeline.h"
#include "test_scenes.h"

namespace ironkit {
namespace {

// Distance in the board plane from p to the ridge segment.
double DistanceToRidge(const Eigen::Vector3d& p, const testing::RidgeSpec& r) {
  const double along = p.x() < r.x0 ? r.x0 - p.x() : (p.x() > r.x1 ? p.x() - r.x1 : 0.0);
  return std::hypot(along, p.y() - r.y);
}

TEST(Pipeline, PathLiesOnTheRidge) {
  testing::RidgeSpec ridge;
  ridge.y = 0.03;
  const Scan scene = testing::MakeBoardScene({ridge}, 0.002, 0.0005);
  const PerceptionResult r = RunPerception(scene, PerceptionOptions());
  ASSERT_EQ(r.status, PerceptionStatus::kOk) << r.message;
  ASSERT_FALSE(r.path_scan.empty());
  EXPECT_GT(r.wrinkleness, 0.0);
  for (const auto& p : r.path_scan) EXPECT_LT(DistanceToRidge(p, ridge), 0.015) << p.transpose();
  // The path spans a good part of the ridge's 20 cm.
  EXPECT_GT((r.path_scan.front() - r.path_scan.back()).norm(), 0.08);
  // The garment is the red patch: 0.5 x 0.3 m at 2 mm spacing, give or take the border.
  EXPECT_NEAR(static_cast<double>(r.garment.size()), 251.0 * 151.0, 0.03 * 251.0 * 151.0);
  EXPECT_GT(r.Timing("total"), 0.0);
}

TEST(Pipeline, FlatGarmentHasNoWrinkles) {
  const Scan scene = testing::MakeBoardScene({}, 0.002, 0.0005);
  const PerceptionResult r = RunPerception(scene, PerceptionOptions());
  EXPECT_EQ(r.status, PerceptionStatus::kNoWrinkles) << r.BriefReport();
  EXPECT_EQ(r.wrinkleness, 0.0);
  EXPECT_TRUE(r.path_pixels.empty());
}

TEST(Pipeline, CheckedGarmentOnAStripedCoverIsFoundByItsHeight) {
  // The garment (checks) and the cover (stripes) share the same two colours, so every colour
  // cluster mixes both and none stands proud: split by height (segmentation.split_mixed_clusters)
  // or, without that, the height fallback finds the 3 mm garment.
  Scan scene = testing::MakeBoardScene({}, 0.003, 0.0003);
  const Rgb a{200, 60, 60}, b{60, 60, 200};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> shade(-40.0, 40.0);
  std::vector<char> truth(scene.size(), 0);
  for (std::size_t i = 0; i < scene.size(); ++i) {
    const Vec3f& p = scene.points[i];
    if (p.z() < -0.5f) continue;  // the floor
    const bool on = std::abs(p.x()) <= 0.25f && std::abs(p.y()) <= 0.15f;
    truth[i] = on;
    const bool check = (static_cast<int>(std::floor(p.x() / 0.05)) + static_cast<int>(std::floor(p.y() / 0.05))) % 2 == 0;
    const bool stripe = static_cast<int>(std::floor((p.x() + 1) / 0.03)) % 2 == 0;
    // Shading noise (a printed cloth under room light), so the extra k-means clusters go to
    // colour variation rather than to the 3 mm height difference.
    const Rgb base = (on ? check : stripe) ? a : b;
    const auto jitter = [&](std::uint8_t c) {
      return static_cast<std::uint8_t>(std::clamp(static_cast<int>(c) + static_cast<int>(shade(rng)), 0, 255));
    };
    const double light = shade(rng) / 40.0;
    scene.colors[i] = Rgb{jitter(static_cast<std::uint8_t>(base[0] * (1 + 0.3 * light))),
                          jitter(static_cast<std::uint8_t>(base[1] * (1 + 0.3 * light))),
                          jitter(static_cast<std::uint8_t>(base[2] * (1 + 0.3 * light)))};
  }
  const auto iou = [&](const PerceptionResult& r) {
    std::size_t inter = 0, n = 0;
    for (std::uint32_t i : r.garment) inter += truth[i];
    for (char t : truth) n += t;
    return static_cast<double>(inter) / static_cast<double>(n + r.garment.size() - inter);
  };
  const PerceptionResult r = RunPerception(scene, PerceptionOptions());
  EXPECT_GT(iou(r), 0.9) << r.BriefReport();
  EXPECT_TRUE(std::any_of(r.warnings.begin(), r.warnings.end(),
                          [](const std::string& w) { return w.find("split_mixed_clusters") != std::string::npos; }));
  PerceptionOptions fallback_only;
  fallback_only.segmentation.split_mixed_clusters = false;
  const PerceptionResult by_fallback = RunPerception(scene, fallback_only);
  EXPECT_GT(iou(by_fallback), 0.9) << by_fallback.BriefReport();
  EXPECT_TRUE(std::any_of(by_fallback.warnings.begin(), by_fallback.warnings.end(),
                          [](const std::string& w) { return w.find("height_fallback") != std::string::npos; }));
  // The choice is recorded once: the colour segmenter fell back to depth only.
  EXPECT_EQ(r.segmenter, "colour_proud_of_cover");
  EXPECT_FALSE(r.segmenter_fallback);
  EXPECT_EQ(by_fallback.segmenter, "depth_only");
  EXPECT_TRUE(by_fallback.segmenter_fallback);
  PerceptionOptions colour_only = fallback_only;
  colour_only.segmentation.height_fallback = false;
  EXPECT_LT(iou(RunPerception(scene, colour_only)), 0.6) << "colour alone found it: the test proves nothing";
}

TEST(Pipeline, TheSegmenterIsChosenFromTheEvidenceAndRecorded) {
  testing::RidgeSpec ridge;
  Scan coloured = testing::MakeBoardScene({ridge}, 0.003, 0.0003);
  Scan depth_only = coloured;
  depth_only.colors.clear();
  EXPECT_EQ(RunPerception(coloured, PerceptionOptions()).segmenter, "colour_proud_of_cover");
  const PerceptionResult without_colour = RunPerception(depth_only, PerceptionOptions());
  EXPECT_EQ(without_colour.segmenter, "depth_only");
  EXPECT_FALSE(without_colour.segmenter_fallback);
  EXPECT_GT(without_colour.garment.size(), 1000u) << without_colour.BriefReport();
  PerceptionOptions paper;
  paper.segmentation.features = SegmentationOptions::Features::kPaper;
  paper.segmentation.rule = SegmentationOptions::GarmentRule::kHighestCentroid;
  EXPECT_EQ(RunPerception(coloured, paper).segmenter, "paper_kmeans");
}

TEST(Pipeline, NoPlaneIsAStatus) {
  std::vector<Vec3f> wall;
  for (double y = -1.0; y <= 1.0; y += 0.01)
    for (double z = 0.0; z <= 1.5; z += 0.01) wall.emplace_back(1.2f, static_cast<float>(y), static_cast<float>(z));
  const PerceptionResult r = RunPerception(MakeScan(wall), PerceptionOptions());
  EXPECT_EQ(r.status, PerceptionStatus::kNoPlane);
  EXPECT_FALSE(r.message.empty());
}

// Issue 25: runs of several detectors on one scan share the scene and the normals through a
// memo, with the results each run computes alone, and the reused stages' measured times.
TEST(Pipeline, MemoSharesTheSceneAndNormalsOnlyWhereTheirOptionsAgree) {
  testing::RidgeSpec ridge;
  ridge.y = 0.03;
  const Scan scene = testing::MakeBoardScene({ridge}, 0.003, 0.0005);
  PerceptionOptions wild, rsd;
  rsd.detector = "rsd";
  const PerceptionResult wild_alone = RunPerception(scene, wild);
  const PerceptionResult rsd_alone = RunPerception(scene, rsd);
  PerceptionMemo memo;
  const PerceptionResult wild_first = RunPerception(scene, wild, &memo);
  EXPECT_EQ(memo.scan, &scene);
  EXPECT_FALSE(memo.normals_key.empty());
  const PerceptionResult rsd_shared = RunPerception(scene, rsd, &memo);
  EXPECT_EQ(wild_first.garment, wild_alone.garment);
  EXPECT_EQ(rsd_shared.garment, rsd_alone.garment);
  EXPECT_EQ(rsd_shared.garment_wrinkle, rsd_alone.garment_wrinkle);
  const auto same_values = [](const std::vector<float>& a, const std::vector<float>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
    return !a.empty();
  };
  EXPECT_TRUE(same_values(rsd_shared.descriptor, rsd_alone.descriptor));
  EXPECT_TRUE(same_values(wild_first.descriptor, wild_alone.descriptor));
  EXPECT_EQ(rsd_shared.wrinkleness, rsd_alone.wrinkleness);
  EXPECT_EQ(rsd_shared.detector, "rsd");
  // Reused, so the times are the first run's, and they count in the total.
  EXPECT_EQ(rsd_shared.Timing("plane"), wild_first.Timing("plane"));
  EXPECT_EQ(rsd_shared.Timing("segmentation"), wild_first.Timing("segmentation"));
  EXPECT_EQ(rsd_shared.Timing("normals"), wild_first.Timing("normals"));
  EXPECT_GE(rsd_shared.Timing("total"), rsd_shared.Timing("plane") + rsd_shared.Timing("segmentation") +
                                            rsd_shared.Timing("normals"));
  // Other normals options: the scene is shared, the normals are not.
  PerceptionOptions wide = wild;
  wide.normals.radius = 0.03;
  const std::string wild_normals_key = memo.normals_key;
  const PerceptionResult wide_shared = RunPerception(scene, wide, &memo);
  EXPECT_EQ(wide_shared.Timing("plane"), wild_first.Timing("plane"));
  EXPECT_NE(memo.normals_key, wild_normals_key);
  EXPECT_TRUE(same_values(wide_shared.descriptor, RunPerception(scene, wide).descriptor));
  EXPECT_FALSE(same_values(wide_shared.descriptor, wild_first.descriptor));
  // Other scene options: nothing is shared.
  PerceptionOptions other_plane = wild;
  other_plane.plane.distance_threshold = 0.015;
  EXPECT_NE(SceneKey(other_plane), SceneKey(wild));
  EXPECT_EQ(SceneKey(rsd), SceneKey(wild));
  const PerceptionResult replanned = RunPerception(scene, other_plane, &memo);
  EXPECT_EQ(memo.scene_key, SceneKey(other_plane));
  EXPECT_EQ(memo.normals_key, wild_normals_key);  // the scene anew, so its normals too
  EXPECT_EQ(replanned.garment, RunPerception(scene, other_plane).garment);
  // Another scan: the memo starts afresh.
  const Scan flat = testing::MakeBoardScene({}, 0.003, 0.0005);
  const PerceptionResult flat_shared = RunPerception(flat, wild, &memo);
  EXPECT_EQ(flat_shared.garment, RunPerception(flat, wild).garment);
  EXPECT_EQ(memo.scan, &flat);
}

TEST(Pipeline, RobotFrameIsTheGivenTransformOfTheScanFrame) {
  testing::RidgeSpec ridge;
  PerceptionOptions o;
  Eigen::Isometry3d robot_from_scan = Eigen::Isometry3d::Identity();
  robot_from_scan.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  robot_from_scan.translation() = Eigen::Vector3d(0.5, -0.2, 0.1);
  o.robot_from_scan = robot_from_scan;
  const PerceptionResult r = RunPerception(testing::MakeBoardScene({ridge}), o);
  ASSERT_EQ(r.status, PerceptionStatus::kOk);
  ASSERT_EQ(r.path_robot.size(), r.path_scan.size());
  for (std::size_t i = 0; i < r.path_scan.size(); ++i)
    EXPECT_LT((r.path_robot[i] - robot_from_scan * r.path_scan[i]).norm(), 1e-9);
}

TEST(OptionsJson, RoundTripAndOverrides) {
  PerceptionOptions o;
  o.region.lower_threshold = 0.33;
  o.plane.up = Eigen::Vector3d(0, -1, 0);
  const PerceptionOptions back = FromJson(ToJson(o), PerceptionOptions());
  EXPECT_EQ(ToJson(back), ToJson(o));
  const PerceptionOptions set = ApplySetting("projection.aggregate=mean", o);
  EXPECT_EQ(set.projection.aggregate, ProjectionOptions::Aggregate::kMean);
  EXPECT_THROW(ApplySetting("region.lower_treshold=0.3", o), Error);
  EXPECT_THROW(ApplySetting("projection.aggregate=median", o), Error);
  EXPECT_THROW(ApplySetting("region.lower_threshold=abc", o), Error);
}

}  // namespace
}  // namespace ironkit
