// Each detector declares the stages it needs and owns its timed stage (issue 12 item 4), and
// wrinkleness counts the garment points on the ironing surface only (item 10).
#include <gtest/gtest.h>

#include <algorithm>

#include "perception/detectors.h"
#include "perception/pipeline.h"
#include "test_scenes.h"

namespace ironkit {
namespace {

bool HasStage(const PerceptionResult& r, const std::string& stage) {
  return std::any_of(r.timings_s.begin(), r.timings_s.end(),
                     [&](const auto& t) { return t.first == stage; });
}

PerceptionResult RunDetector(const Scan& scan, const std::string& detector) {
  PerceptionOptions o = DefaultOptionsFor(detector);
  o.threads = 2;
  return RunPerception(scan, o);
}

TEST(DetectorStages, NormalsOnlyForDetectorsThatUseThem) {
  testing::RidgeSpec ridge;
  const Scan scene = testing::MakeBoardScene({ridge}, 0.003, 0.0005);
  for (const DetectorInfo& d : Detectors()) {
    const PerceptionResult r = RunDetector(scene, d.name);
    ASSERT_EQ(r.status, PerceptionStatus::kOk) << d.name << ": " << r.message;
    EXPECT_EQ(HasStage(r, "normals"), d.needs_normals) << d.name;
    EXPECT_EQ(r.garment_normals.empty(), !d.needs_normals) << d.name;
    // A detector with its own region stage has it timed on its own.
    EXPECT_EQ(HasStage(r, "detector_region"), d.IsTopView()) << d.name;
    // The stages still add up to the total (nothing timed twice).
    double sum = 0;
    for (const auto& [stage, s] : r.timings_s)
      if (stage != "total") sum += s;
    EXPECT_LE(sum, r.Timing("total") + 1e-9) << d.name;
  }
  EXPECT_FALSE(FindDetector("height")->needs_normals);
  EXPECT_FALSE(FindDetector("shape_index")->needs_normals);
  EXPECT_TRUE(FindDetector("wild")->needs_normals);
}

// A garment hanging over the board's +x edge: the overhang is garment but never projected.
Scan OverhangScene() {
  std::vector<Vec3f> pts;
  std::vector<Rgb> cols;
  const double s = 0.003;
  for (double x = -0.5; x <= 0.5 + 1e-9; x += s)
    for (double y = -0.2; y <= 0.2 + 1e-9; y += s) {
      const bool garment = x >= 0.1 && std::abs(y) <= 0.12;
      double z = garment ? 0.003 : 0.0;
      if (garment && std::abs(x - 0.3) < 0.05) z += 0.012 * std::exp(-(y * y) / (2 * 0.01 * 0.01));
      pts.emplace_back(x, y, z);
      cols.push_back(garment ? Rgb{200, 30, 30} : Rgb{170, 170, 175});
    }
  double edge = -0.5;  // the last grid column on the board
  while (edge + s <= 0.5 + 1e-9) edge += s;
  for (double z = 0.0015; z >= -0.12; z -= s)  // the hanging part, just past the board edge
    for (double y = -0.12; y <= 0.12 + 1e-9; y += s) {
      pts.emplace_back(edge + 0.0015, y, z);
      cols.push_back({200, 30, 30});
    }
  for (double x = -0.8; x <= 0.8; x += 4 * s)  // the floor
    for (double y = -0.6; y <= 0.6; y += 4 * s) {
      pts.emplace_back(x, y, -0.8);
      cols.push_back({90, 80, 70});
    }
  return MakeScan(std::move(pts), std::move(cols));
}

TEST(DetectorStages, WrinklenessLeavesOutGarmentPointsThatAreNotProjected) {
  const Scan scene = OverhangScene();
  for (const char* d : {"wild", "height"}) {
    const PerceptionResult r = RunDetector(scene, d);
    ASSERT_FALSE(r.garment.empty()) << d << ": " << r.message;
    std::size_t projected = 0, flagged = 0, hanging = 0;
    for (std::size_t i = 0; i < r.garment.size(); ++i) {
      if (r.garment_pixel[i] < 0) {
        ++hanging;
        EXPECT_FALSE(r.garment_wrinkle[i]);
        continue;
      }
      ++projected;
      flagged += r.garment_wrinkle[i];
    }
    EXPECT_GT(hanging, 0u) << d << ": the scene must have overhang in the garment";
    EXPECT_EQ(r.wrinkleness_points, projected) << d;
    EXPECT_DOUBLE_EQ(r.wrinkleness, projected ? double(flagged) / double(projected) : 0.0) << d;
  }
}

}  // namespace
}  // namespace ironkit
