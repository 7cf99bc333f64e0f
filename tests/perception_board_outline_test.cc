// Board outline (connected region of the inliers) and the garment candidates inside it.
#include <gtest/gtest.h>

#include "perception/board_outline.h"

namespace ironkit {
namespace {

std::vector<Eigen::Vector2f> Rectangle(double x0, double y0, double w, double h, double step = 0.004) {
  std::vector<Eigen::Vector2f> xy;
  for (double x = x0; x < x0 + w; x += step)
    for (double y = y0; y < y0 + h; y += step) xy.emplace_back(x, y);
  return xy;
}

TEST(MakeOutline, AreaAndSidesOfARectangle) {
  const Outline o = MakeOutline(Rectangle(0, 0, 1.2, 0.4), OutlineOptions());
  EXPECT_NEAR(o.area_m2, 0.48, 0.03);
  EXPECT_NEAR(o.long_side, 1.2, 0.03);
  EXPECT_NEAR(o.short_side, 0.4, 0.03);
  EXPECT_TRUE(o.Contains(0.6, 0.2));
  EXPECT_FALSE(o.Contains(1.5, 0.2));
}

TEST(MakeOutline, TheFootOfAWallIsCutOff) {
  // A board plus a 1 cm wide, 2 m long strip of inliers along its back edge (the foot of a
  // wall within the RANSAC band): the strip is not board.
  auto xy = Rectangle(0, 0, 1.2, 0.4);
  const auto strip = Rectangle(-0.4, 0.4, 2.0, 0.01);
  xy.insert(xy.end(), strip.begin(), strip.end());
  const Outline o = MakeOutline(xy, OutlineOptions());
  EXPECT_NEAR(o.area_m2, 0.48, 0.04);
  EXPECT_FALSE(o.Contains(-0.3, 0.405));
  EXPECT_FALSE(o.Contains(1.5, 0.405));
  EXPECT_NEAR(o.long_side, 1.2, 0.04);
}

TEST(MakeOutline, HolesAreFilled) {
  auto xy = Rectangle(0, 0, 0.4, 0.4);
  std::vector<Eigen::Vector2f> holed;
  for (const auto& p : xy)
    if ((p - Eigen::Vector2f(0.2f, 0.2f)).norm() > 0.08f) holed.push_back(p);
  EXPECT_TRUE(MakeOutline(holed, OutlineOptions()).Contains(0.2, 0.2));
}

TEST(GarmentCandidates, ObjectsStandingOnTheBoardAreNotGarment) {
  const Outline o = MakeOutline(Rectangle(0, 0, 1.0, 0.4), OutlineOptions());
  std::vector<Vec3f> points;
  for (const auto& p : Rectangle(0.1, 0.1, 0.3, 0.2)) points.emplace_back(p.x(), p.y(), 0.003f);  // garment
  // A bottle: a 4 cm radius column from 0 to 0.25 m at (0.7, 0.2).
  for (double z = 0; z < 0.25; z += 0.005)
    for (double a = 0; a < 6.28; a += 0.2)
      points.emplace_back(0.7 + 0.04 * std::cos(a), 0.2 + 0.04 * std::sin(a), z);
  points.emplace_back(2.0f, 0.2f, 0.003f);  // outside the outline
  std::size_t excluded = 0;
  const auto c = GarmentCandidates(points, o, -0.01, 0.10, 2.0, 0.01, &excluded);
  std::size_t garment = 0;
  for (std::uint32_t i : c) {
    EXPECT_LT(points[i].x(), 0.5f) << "a bottle point at " << points[i].transpose();
    garment += points[i].x() < 0.5f;
  }
  EXPECT_EQ(garment, Rectangle(0.1, 0.1, 0.3, 0.2).size());
  EXPECT_GT(excluded, 0u);
}

TEST(GarmentCandidates, AnIronsBodyBelowTheGarmentHeightIsNotGarmentButAWrinkleIs) {
  const Outline o = MakeOutline(Rectangle(0, 0, 1.0, 0.4), OutlineOptions());
  std::vector<Vec3f> points;
  for (const auto& p : Rectangle(0.05, 0.05, 0.4, 0.3)) points.emplace_back(p.x(), p.y(), 0.003f);  // garment
  // A wrinkle 1.5 cm high on the garment, away from the iron.
  for (const auto& p : Rectangle(0.2, 0.1, 0.04, 0.2)) points.emplace_back(p.x(), p.y(), 0.015f);
  // An iron: a sole 25 x 10 cm, 2-3 cm high, 3 cm beside the garment; a 4 x 4 cm handle up to 13 cm.
  for (const auto& p : Rectangle(0.6, 0.15, 0.25, 0.1)) points.emplace_back(p.x(), p.y(), 0.025f);
  for (double z = 0.03; z < 0.13; z += 0.005)
    for (const auto& p : Rectangle(0.7, 0.18, 0.04, 0.04)) points.emplace_back(p.x(), p.y(), static_cast<float>(z));
  const auto count = [&](double skirt, float x_lo, float x_hi, float z_lo) {
    std::size_t excluded = 0, n = 0;
    for (std::uint32_t i : GarmentCandidates(points, o, -0.01, 0.10, 2.0, skirt, &excluded))
      n += points[i].x() >= x_lo && points[i].x() < x_hi && points[i].z() >= z_lo;
    return n;
  };
  EXPECT_EQ(count(0.01, 0.55f, 1.0f, 0.0f), 0u) << "the iron's sole stayed a garment candidate";
  EXPECT_GT(count(0.0, 0.55f, 1.0f, 0.0f), 500u) << "without the skirt rule the sole should stay (the test proves nothing)";
  EXPECT_EQ(count(0.01, 0.19f, 0.25f, 0.01f), Rectangle(0.2, 0.1, 0.04, 0.2).size()) << "the wrinkle was lost";
}

}  // namespace
}  // namespace ironkit
