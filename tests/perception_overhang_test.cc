// Cloth hanging over the board's edge, found by geometry alone (GrowOverhangByGeometry).
#include <gtest/gtest.h>

#include "perception/overhang.h"

namespace ironkit {
namespace {

enum Part { kBoardTop, kBoardSide, kLeg, kGarmentTop, kHanging };

struct EdgeScene {
  std::vector<Vec3f> points;
  std::vector<Part> part;
  Outline outline;
  std::vector<std::uint32_t> garment_top;
};

// A 1.0 x 0.4 m board 3 cm thick (its sides drawn), a leg 1 cm inside its long edge, a
// 0.5 x 0.2 m garment lying up to the edge y = 0.2 and hanging 10 cm down over it, and a second
// garment strip lying 1 cm short of the other edge (nothing hangs there).
EdgeScene MakeEdgeScene() {
  EdgeScene s;
  const auto add = [&](float x, float y, float z, Part p) {
    s.points.emplace_back(x, y, z);
    s.part.push_back(p);
  };
  for (float x = -0.5f; x <= 0.5f; x += 0.003f) {
    for (float y = -0.2f; y <= 0.2f; y += 0.003f) {
      const bool top = std::abs(x) <= 0.25f && y >= 0.0f;
      const bool strip = std::abs(x) <= 0.25f && y <= -0.05f && y >= -0.19f;
      add(x, y, top || strip ? 0.002f : 0.0f, top || strip ? kGarmentTop : kBoardTop);
      if (top || strip) s.garment_top.push_back(static_cast<std::uint32_t>(s.points.size() - 1));
    }
    for (float z = -0.003f; z >= -0.03f; z -= 0.003f) {
      if (std::abs(x) > 0.25f) add(x, 0.2f, z, kBoardSide);
      add(x, -0.2f, z, kBoardSide);
    }
    if (std::abs(x) <= 0.25f)
      for (float z = -0.001f; z >= -0.1f; z -= 0.003f) add(x, 0.201f, z, kHanging);
  }
  for (float z = -0.03f; z >= -0.5f; z -= 0.003f)
    for (float dx = 0; dx <= 0.03f; dx += 0.003f) add(0.1f + dx, 0.19f, z, kLeg);
  std::vector<Eigen::Vector2f> xy;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    if (s.part[i] == kBoardTop || s.part[i] == kGarmentTop) xy.emplace_back(s.points[i].x(), s.points[i].y());
  s.outline = MakeOutline(xy, OutlineOptions());
  return s;
}

TEST(GeometricOverhang, TheHangingSheetJoinsTheGarmentButNotTheBoardSideOrALeg) {
  const EdgeScene s = MakeEdgeScene();
  const std::vector<std::uint32_t> grown = GrowOverhangByGeometry(s.points, s.outline, s.garment_top,
                                                                  GeometricOverhangOptions());
  std::size_t hanging = 0, hanging_found = 0, leg = 0, side = 0;
  for (Part p : s.part) hanging += p == kHanging;
  for (std::uint32_t i : grown) {
    hanging_found += s.part[i] == kHanging;
    leg += s.part[i] == kLeg;
    side += s.part[i] == kBoardSide;
  }
  EXPECT_GT(hanging_found, 0.95 * hanging);
  EXPECT_EQ(leg, 0u);
  // The side strip beside the sheet's ends (2 cm reach) may join it; the side along the strip
  // lying 1 cm short of the other edge must not (it reaches only the board's 3 cm).
  EXPECT_LT(side, 150u);
}

TEST(GeometricOverhang, NothingHangsWhenTheDropIsShallowerThanTheBoardSide) {
  const EdgeScene s = MakeEdgeScene();
  GeometricOverhangOptions o;
  o.min_drop = 0.2;  // deeper than the 10 cm sheet
  const std::vector<std::uint32_t> grown = GrowOverhangByGeometry(s.points, s.outline, s.garment_top, o);
  EXPECT_EQ(grown, s.garment_top);
}

}  // namespace
}  // namespace ironkit
