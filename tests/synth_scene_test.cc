// Scene geometry, ridge profile, labelling rule, pressing, frames, presets.
#include <gtest/gtest.h>

#include <cmath>

#include "core/check.h"
#include "synth/scene.h"

namespace ironkit::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

Wrinkle StraightWrinkle(Vec2d a, Vec2d b, double height, double width) {
  Wrinkle w;
  for (int k = 0; k <= 40; ++k) w.centreline.push_back(a + (b - a) * (k / 40.0));
  w.height = height;
  w.width = width;
  w.length = (b - a).norm();
  return w;
}

// A hand-made scene: a 0.40 x 0.30 m garment covering the middle of the board top, one
// straight wrinkle along x (10 mm high, 40 mm wide, 200 mm long) centred at the origin.
Scene KnownScene() {
  Scene s;
  s.preset = "test";
  GarmentGrid& g = s.garment;
  g.cell = 0.002;
  g.nx = 201;
  g.ny = 151;
  g.origin = Vec2d(-0.2, -0.15);
  const std::size_t n = static_cast<std::size_t>(g.nx) * g.ny;
  g.mask.assign(n, 0);
  g.flat.assign(n, 0.002f);
  g.height.assign(n, 0.002f);
  g.wrinkle_id.assign(n, 0);
  s.wrinkles.push_back(StraightWrinkle({-0.1, 0.0}, {0.1, 0.0}, 0.010, 0.040));
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const Vec2d p = g.CellCentre(ix, iy);
      const std::size_t i = g.Index(ix, iy);
      g.mask[i] = std::abs(p.y()) < 0.14 ? 1 : 0;
      const double e = RidgeExcess(s.wrinkles[0], p);
      if (e > 0 && g.mask[i]) {
        g.height[i] += static_cast<float>(e);
        g.wrinkle_id[i] = 1;
      }
    }
  return s;
}

TEST(SynthRidge, ProfileHasTheDocumentedShape) {
  const Wrinkle w = StraightWrinkle({0.0, 0.0}, {0.2, 0.0}, 0.01, 0.04);
  EXPECT_NEAR(RidgeExcess(w, {0.1, 0.0}), 0.010, 1e-12);     // peak on the centreline
  EXPECT_NEAR(RidgeExcess(w, {0.1, 0.01}), 0.005, 1e-12);    // d = width/4 -> half
  EXPECT_NEAR(RidgeExcess(w, {0.1, -0.01}), 0.005, 1e-12);   // symmetric
  EXPECT_NEAR(RidgeExcess(w, {0.1, 0.02}), 0.0, 1e-12);      // base edge
  EXPECT_EQ(RidgeExcess(w, {0.1, 0.03}), 0.0);               // outside
  // Taper zone e = min(length/4, width) = 0.04: at 0.02 from the end, half of the peak.
  EXPECT_NEAR(RidgeExcess(w, {0.02, 0.0}), 0.005, 1e-12);
  EXPECT_NEAR(RidgeExcess(w, {0.18, 0.0}), 0.005, 1e-12);
  EXPECT_NEAR(RidgeExcess(w, {0.0, 0.0}), 0.0, 1e-12);
  // Raised cosine at an arbitrary distance.
  EXPECT_NEAR(RidgeExcess(w, {0.1, 0.007}), 0.01 * 0.5 * (1 + std::cos(kPi * 0.007 / 0.02)), 1e-12);
}

TEST(SynthLabels, KnownWrinkleIsLabelledByTheFractionRule) {
  const Scene s = KnownScene();
  LabelOptions opt;  // fraction 0.25, min height 2 mm
  const LabelGrid labels = ComputeLabelGrid(s, opt);
  ASSERT_EQ(labels.wrinkles.size(), 1u);
  EXPECT_NEAR(labels.wrinkles[0].peak_height, 0.010, 1e-6);
  EXPECT_TRUE(labels.wrinkles[0].visible);
  EXPECT_EQ(labels.visible_wrinkles, 1);
  // Middle cross-section (x = 0): labelled iff 0.5 (1 + cos(pi d / 0.02)) >= 0.25, i.e.
  // d <= 0.02 * 2/3 = 13.3 mm: cells y = -12 .. 12 mm -> 13 cells.
  const GarmentGrid& g = s.garment;
  int ix0, iy0;
  ASSERT_TRUE(g.CellOf({0.0, 0.0}, &ix0, &iy0));
  int column = 0;
  for (int iy = 0; iy < g.ny; ++iy) column += labels.label[g.Index(ix0, iy)] == 1;
  EXPECT_EQ(column, 13);
  // Every cell: labelled exactly when its excess reaches a quarter of the peak.
  std::size_t expected = 0;
  for (std::size_t i = 0; i < labels.label.size(); ++i)
    expected += g.mask[i] && g.height[i] - g.flat[i] >= 0.25f * static_cast<float>(labels.wrinkles[0].peak_height);
  EXPECT_EQ(labels.labelled_cells, expected);
  EXPECT_GT(expected, 500u);
}

TEST(SynthLabels, FlatteningAWrinkleRemovesItsLabels) {
  Scene s = KnownScene();
  const std::size_t before = ComputeLabelGrid(s).labelled_cells;
  // Press the x > 0 half fully flat: the other half keeps its labels (same peak).
  PressFlat(&s.garment, {0.1, 0.0}, 0.0, {0.1, 0.05}, 0.0);
  LabelGrid half = ComputeLabelGrid(s);
  EXPECT_NEAR(half.wrinkles[0].peak_height, 0.010, 1e-6);
  EXPECT_LT(half.labelled_cells, before * 0.6);
  EXPECT_GT(half.labelled_cells, before * 0.4);
  for (int iy = 0; iy < s.garment.ny; ++iy)
    for (int ix = 0; ix < s.garment.nx; ++ix)
      if (s.garment.CellCentre(ix, iy).x() > 0.001) EXPECT_EQ(half.label[s.garment.Index(ix, iy)], 0);
  // Press everything to 15 % of its height: peak 1.5 mm < 2 mm -> no longer a wrinkle.
  PressFlat(&s.garment, {0.0, 0.0}, 0.3, {0.3, 0.3}, 0.15);
  const LabelGrid flat = ComputeLabelGrid(s);
  EXPECT_NEAR(flat.wrinkles[0].peak_height, 0.0015, 1e-6);
  EXPECT_FALSE(flat.wrinkles[0].visible);
  EXPECT_EQ(flat.visible_wrinkles, 0);
  EXPECT_EQ(flat.labelled_cells, 0u);
  // A lower threshold still sees it.
  LabelOptions low;
  low.min_wrinkle_height = 0.001;
  EXPECT_EQ(ComputeLabelGrid(s, low).visible_wrinkles, 1);
}

TEST(SynthLabels, PressFlatRespectsItsRectangleAndKeepFraction) {
  Scene s = KnownScene();
  GarmentGrid& g = s.garment;
  int ix, iy;
  ASSERT_TRUE(g.CellOf({0.0, 0.0}, &ix, &iy));
  const std::size_t centre = g.Index(ix, iy);
  ASSERT_TRUE(g.CellOf({-0.05, 0.0}, &ix, &iy));
  const std::size_t outside = g.Index(ix, iy);
  const float outside_before = g.height[outside];
  // Rotated by 90 deg: half extents (0.01 along, 0.03 across) cover x in [-0.03, 0.03].
  PressFlat(&g, {0.0, 0.0}, 0.5 * kPi, {0.01, 0.03}, 0.5);
  EXPECT_NEAR(g.height[centre] - g.flat[centre], 0.005, 1e-6);
  EXPECT_EQ(g.height[outside], outside_before);
  EXPECT_THROW(PressFlat(&g, {0, 0}, 0, {0.1, 0.1}, 1.5), Error);
}

TEST(SynthBoard, OutlineTapersToARoundedNose) {
  Board b;
  EXPECT_NEAR(b.HalfWidthAt(-0.5 * b.length), b.tail_half_width, 1e-12);
  const double xn = 0.5 * b.length - b.nose_radius;
  EXPECT_NEAR(b.HalfWidthAt(xn), b.nose_radius, 1e-12);
  EXPECT_NEAR(b.HalfWidthAt(0.5 * b.length), 0.0, 1e-7);
  EXPECT_LT(b.HalfWidthAt(0.2), b.HalfWidthAt(-0.2));
  EXPECT_TRUE(b.Contains({0.0, 0.0}));
  EXPECT_FALSE(b.Contains({0.0, 0.2}));
  EXPECT_FALSE(b.Contains({0.7, 0.0}));
  // A nose point at 45 deg lies on the circle.
  const Vec2d on_nose(xn + b.nose_radius * std::cos(0.25 * kPi), b.nose_radius * std::sin(0.25 * kPi));
  EXPECT_NEAR(b.HalfWidthAt(on_nose.x()), on_nose.y(), 1e-9);
}

TEST(SynthScene, DrapeAndClassification) {
  SceneOptions so;
  so.preset = "paper10";
  so.index = 1;  // a T-shirt: wider than the board, droops over both sides
  const Scene s = MakeScene(so);
  const LabelGrid labels = ComputeLabelGrid(s);
  const GarmentGrid& g = s.garment;
  std::size_t drape = 0, drape_ok = 0, top = 0, top_ok = 0;
  for (int iy = 0; iy < g.ny; iy += 3)
    for (int ix = 0; ix < g.nx; ix += 3) {
      const std::size_t i = g.Index(ix, iy);
      if (!g.mask[i]) continue;
      const Vec2d p = g.CellCentre(ix, iy);
      const Vec3d q = DrapePoint(s, p, 0.0);
      const PointTruth t = ClassifyPoint(s, labels, q);
      if (s.board.Contains(p)) {
        ++top;
        EXPECT_NEAR(q.z(), g.height[i], 1e-6);
        top_ok += t.surface == Surface::kGarment && t.label == labels.label[i];
      } else {
        ++drape;
        EXPECT_LT(q.z(), g.flat[i] + 1e-9);  // droops, never rises
        drape_ok += t.surface == Surface::kGarment;
      }
    }
  EXPECT_GT(drape, 500u);
  EXPECT_EQ(top_ok, top);
  EXPECT_GE(drape_ok, drape * 99 / 100);
  // The bare cover, the floor.
  EXPECT_EQ(ClassifyPoint(s, labels, Vec3d(0.5, 0.0, 0.0)).surface, Surface::kBoard);
  EXPECT_EQ(ClassifyPoint(s, labels, Vec3d(1.0, 1.0, -s.board.height)).surface, Surface::kFloor);
}

TEST(SynthScene, FramesOfTheHeadAndTheScan) {
  const Scene s = MakeScene(SceneOptions{});
  const Eigen::Isometry3d board_from_scan = s.BoardFromScan();
  // The optical axis of the reference pose meets the board top at (-0.12, 0).
  const Vec3d o = board_from_scan.translation(), d = board_from_scan.rotation().col(2);
  const Vec3d hit = o - (o.z() / d.z()) * d;
  EXPECT_NEAR(hit.x(), -0.12, 1e-9);
  EXPECT_NEAR(hit.y(), 0.0, 1e-9);
  // Tilt 45 deg down: up in the scan frame is (0, -1, -1)/sqrt 2 (not +z).
  const Vec3d up = s.UpInScan();
  EXPECT_NEAR(up.x(), 0.0, 1e-9);
  EXPECT_NEAR(up.y(), -std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(up.z(), -std::sqrt(0.5), 1e-9);
  EXPECT_TRUE(s.RobotFromScan().isApprox(s.robot_from_board * board_from_scan, 1e-12));
  // The camera is in front of, above and a sensible distance from the board.
  EXPECT_GT(o.z(), 0.5);
  EXPECT_GT((o - hit).norm(), 0.8);
  EXPECT_LT((o - hit).norm(), 1.4);
  // Pan moves the optical axis sideways along the board.
  const Vec3d d_pan = s.BoardFromCamera(s.head.pan0_deg + 10, s.head.tilt0_deg).rotation().col(2);
  // (a 10 deg pan of a 45 deg-down axis turns it by about 10 cos 45 = 7.1 deg)
  EXPECT_NEAR(std::acos(d_pan.dot(d)) * 180 / kPi, 10 * std::cos(45 * kPi / 180), 0.5);
}

TEST(SynthScene, PlaceRobotMovesTheRobotAndItsCamera) {
  Scene s = MakeScene(SceneOptions{});
  const double far_y = s.robot_from_board.inverse().translation().y();
  RobotPlacement closer;
  closer.head_tilt_deg = 62.0;
  closer.target_board = Vec2d(-0.05, 0.02);
  PlaceRobot(closer, &s);
  const Eigen::Isometry3d board_from_robot = s.robot_from_board.inverse();
  EXPECT_GT(board_from_robot.translation().y(), far_y + 0.2);  // nearer the board
  EXPECT_NEAR(board_from_robot.translation().z(), closer.waist_above_board, 1e-12);
  const Eigen::Isometry3d board_from_scan = s.BoardFromScan();
  const Vec3d o = board_from_scan.translation(), d = board_from_scan.rotation().col(2);
  const Vec3d hit = o - (o.z() / d.z()) * d;
  EXPECT_NEAR(hit.x(), -0.05, 1e-9);
  EXPECT_NEAR(hit.y(), 0.02, 1e-9);
  const double t = 62.0 * kPi / 180.0;
  EXPECT_TRUE(s.UpInScan().isApprox(Vec3d(0, -std::cos(t), -std::sin(t)), 1e-9)) << s.UpInScan().transpose();
  closer.head_tilt_deg = 95;
  EXPECT_THROW(PlaceRobot(closer, &s), Error);
}

TEST(SynthScene, DeterministicForASeedAndDifferentAcrossSeeds) {
  SceneOptions a;
  a.preset = "mixed";
  a.seed = 7;
  a.index = 3;
  const Scene s1 = MakeScene(a), s2 = MakeScene(a);
  EXPECT_EQ(s1.garment.height, s2.garment.height);
  EXPECT_EQ(s1.garment.mask, s2.garment.mask);
  EXPECT_EQ(s1.wrinkles.size(), s2.wrinkles.size());
  a.seed = 8;
  const Scene s3 = MakeScene(a);
  EXPECT_NE(s1.garment.height, s3.garment.height);
}

TEST(SynthScene, PresetsHaveTheirWrinklePlans) {
  for (int i = 0; i < 10; ++i) {
    const Scene s = MakeScene(SceneOptions{"paper10", 1, i});
    EXPECT_EQ(s.wrinkles.size(), i < 5 ? 1u : 2u) << i;
    EXPECT_EQ(ComputeLabelGrid(s).visible_wrinkles, static_cast<int>(s.wrinkles.size())) << i;
  }
  for (int i = 0; i < 4; ++i) EXPECT_EQ(MakeScene(SceneOptions{"tune", 101, i}).wrinkles.size(), static_cast<std::size_t>(i));
  for (const char* p : {"mixed", "hard"})
    for (int i = 0; i < PresetDefaultCount(p); ++i) {
      const Scene s = MakeScene(SceneOptions{p, 3, i});
      EXPECT_LE(s.wrinkles.size(), 3u);
      EXPECT_GE(s.wrinkles.size(), std::string(p) == "hard" ? 1u : 0u);
      for (const Wrinkle& w : s.wrinkles) {
        EXPECT_GT(w.height, 0.0);
        EXPECT_GT(w.length, 0.05);
      }
    }
  const Scene hard = MakeScene(SceneOptions{"hard", 3, 0});
  ASSERT_FALSE(hard.wrinkles.empty());
  EXPECT_GE(hard.wrinkles[0].width, 0.07);  // wide and shallow
  EXPECT_LE(hard.wrinkles[0].height, 0.007);
}

TEST(SynthScene, OptionErrorsNameTheField) {
  try {
    MakeScene(SceneOptions{"nope", 1, 0});
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("SceneOptions.preset"), std::string::npos) << e.what();
  }
  EXPECT_THROW(MakeScene(SceneOptions{"paper10", 1, -1}), Error);
  EXPECT_THROW(PresetDefaultCount("nope"), Error);
  LabelOptions bad;
  bad.label_fraction = 1.5;
  EXPECT_THROW(bad.Check(), Error);
  EXPECT_NO_THROW(LabelOptions{}.Check());
  EXPECT_NO_THROW(SceneOptions{}.Check());
}

}  // namespace
}  // namespace ironkit::synth
