// Garment versus board cover (GarmentRule::kProudOfCover): colour clusters labelled by how far
// they stand proud of the cover, so printed garments and patterned covers stay whole.
#include <gtest/gtest.h>

#include <random>

#include "perception/segmentation.h"

namespace ironkit {
namespace {

struct Scene {
  std::vector<Vec3f> points;
  std::vector<Rgb> colors;
  std::vector<std::uint32_t> candidates;
  std::vector<char> garment;
};

// A 1.0 x 0.4 m board whose cover alternates two colours in 5 cm checks, with a 0.5 x 0.3 m
// garment of `thickness` striped in two colours (3 cm stripes) lying on it; 0.5 mm noise.
Scene PatternedScene(Rgb cover_a, Rgb cover_b, Rgb stripe_a, Rgb stripe_b, double thickness) {
  Scene s;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.0005);
  for (double x = -0.5; x <= 0.5; x += 0.003)
    for (double y = -0.2; y <= 0.2; y += 0.003) {
      const bool on = std::abs(x) <= 0.25 && std::abs(y) <= 0.15;
      const bool check = (static_cast<int>(std::floor(x / 0.05)) + static_cast<int>(std::floor(y / 0.05))) % 2 == 0;
      const bool stripe = static_cast<int>(std::floor((x + 1) / 0.03)) % 2 == 0;
      s.points.emplace_back(x, y, (on ? thickness : 0.0) + noise(rng));
      s.colors.push_back(on ? (stripe ? stripe_a : stripe_b) : (check ? cover_a : cover_b));
      s.garment.push_back(on);
      s.candidates.push_back(static_cast<std::uint32_t>(s.points.size() - 1));
    }
  return s;
}

double GarmentIoU(const Scene& s, const std::vector<std::uint32_t>& found) {
  std::size_t inter = 0, truth = 0;
  for (std::uint32_t i : found) inter += s.garment[i];
  for (char g : s.garment) truth += g;
  return static_cast<double>(inter) / static_cast<double>(truth + found.size() - inter);
}

TEST(Segmentation, StripedGarmentOnACheckeredCoverStaysWhole) {
  const Scene s = PatternedScene({200, 200, 205}, {90, 110, 160}, {220, 40, 40}, {240, 230, 60}, 0.002);
  const SegmentationResult r = SegmentGarment(s.points, s.colors, s.candidates, SegmentationOptions());
  EXPECT_GT(GarmentIoU(s, r.garment), 0.97);
  EXPECT_NEAR(r.garment_lift, 0.002, 0.0007);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(Segmentation, WhiteOnPaleGreyIsFoundByItsThickness) {
  const Scene s = PatternedScene({205, 205, 210}, {205, 205, 210}, {240, 240, 240}, {240, 240, 240}, 0.002);
  const SegmentationResult r = SegmentGarment(s.points, s.colors, s.candidates, SegmentationOptions());
  EXPECT_GT(GarmentIoU(s, r.garment), 0.95);
}

TEST(Segmentation, DepthOnlyWithTwoClusters) {
  const Rgb grey{128, 128, 128};
  const Scene s = PatternedScene(grey, grey, grey, grey, 0.003);
  SegmentationOptions o;
  o.clusters = 2;  // what the pipeline uses for a scan without colour
  const SegmentationResult r = SegmentGarment(s.points, s.colors, s.candidates, o);
  EXPECT_GT(GarmentIoU(s, r.garment), 0.95);
}

TEST(Segmentation, NothingProudIsAWarningNotASilentAnswer) {
  // A flat two-colour cover and no garment: k-means still splits it, but no cluster stands
  // proud, so the answer carries a warning.
  const Scene s = PatternedScene({200, 200, 205}, {90, 110, 160}, {200, 200, 205}, {90, 110, 160}, 0.0);
  const SegmentationResult r = SegmentGarment(s.points, s.colors, s.candidates, SegmentationOptions());
  if (r.garment.empty()) {
    EXPECT_FALSE(r.no_garment_reason.empty());
  } else {
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_NE(r.warnings[0].find("unsure"), std::string::npos);
  }
}

TEST(Segmentation, AFlatUniformBoardHasNoGarment) {
  // One colour, one height: whatever k-means splits, nothing is proud and nothing differs in
  // colour, so there is no garment (and a reason), never the highest slice of the noise.
  const Rgb c{200, 200, 205};
  const Scene s = PatternedScene(c, c, c, c, 0.0);
  const SegmentationResult r = SegmentGarment(s.points, s.colors, s.candidates, SegmentationOptions());
  EXPECT_TRUE(r.garment.empty()) << r.garment.size() << " points, lift " << r.garment_lift;
  EXPECT_NE(r.no_garment_reason.find("proud"), std::string::npos) << r.no_garment_reason;
}


// Garment and cover share a colour (a cream and dark striped garment on a cream and white
// checked cover): a colour cluster holding cream mixes both. Split by height, the cream checks
// of the cover stay out; colour clusters alone cannot do it.
TEST(Segmentation, ClustersMixingGarmentAndCoverAreSplitByHeight) {
  const Rgb cream{214, 204, 178};
  const Scene s = PatternedScene(cream, {240, 240, 238}, cream, {60, 60, 70}, 0.002);
  SegmentationOptions o;
  o.clusters = 3;  // one per colour: no spare cluster to slice the cream by height
  const SegmentationResult split = SegmentGarment(s.points, s.colors, s.candidates, o);
  EXPECT_GT(GarmentIoU(s, split.garment), 0.9);
  EXPECT_TRUE(split.by_height);
  o.split_mixed_clusters = false;
  const SegmentationResult colour_only = SegmentGarment(s.points, s.colors, s.candidates, o);
  EXPECT_LT(GarmentIoU(s, colour_only.garment), 0.8);
}


// A grey (depth-only) board, tilted 1 mm/m in its frame, with a garment covering two thirds of
// it: the lower plane must come from the cover, not from the lower half of the cells (half
// garment: the lift threshold rose to 3 mm and the garment was lost), and the cover below
// z = 0 must not join the garment as "overhang" on a tie of two identical grey centres.
TEST(Segmentation, DepthOnlyGarmentCoveringMostOfTheBoardIsFound) {
  Scene s;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.0003);
  for (double x = -0.5; x <= 0.5; x += 0.003)
    for (double y = -0.2; y <= 0.2; y += 0.003) {
      const bool on = std::abs(x) <= 0.42 && std::abs(y) <= 0.16;
      s.points.emplace_back(x, y, 0.001 * x + (on ? 0.002 : 0.0) + noise(rng));
      s.colors.push_back({128, 128, 128});
      s.garment.push_back(on);
      s.candidates.push_back(static_cast<std::uint32_t>(s.points.size() - 1));
    }
  SegmentationOptions o;
  o.clusters = 2;
  const SegmentationResult r = SegmentGarment(s.points, s.colors, s.candidates, o);
  EXPECT_GT(GarmentIoU(s, r.garment), 0.95);
}

}  // namespace
}  // namespace ironkit
