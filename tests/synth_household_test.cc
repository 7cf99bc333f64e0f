// The household preset: walls, furniture and objects, patterns, export variations, garment
// ground truth, single RGB-D frames with structured-light noise, determinism.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <set>
#include <nlohmann/json.hpp>

#include "core/check.h"
#include "synth/dataset.h"
#include "synth/scene.h"

namespace ironkit::synth {
namespace {

// A quick scanner for tests: the household volume and sensor effects, coarse voxels, 6 frames.
ScannerOptions QuickHousehold() {
  ScannerOptions o = PresetScannerOptions("household");
  o.voxel = 0.005;
  o.pan_steps = 3;
  o.tilt_steps = 2;
  return o;
}

Scene Household(std::uint64_t seed, int index) { return MakeScene(SceneOptions{"household", seed, index}); }

// The first household scene of seed 1 with a wall at most max_distance from the board.
Scene SceneWithWall(double max_distance, std::string* side = nullptr) {
  for (int index = 0; index < 40; ++index) {
    Scene s = Household(1, index);
    for (const Wall& w : s.walls)
      if (w.distance <= max_distance) {
        if (side) *side = w.side;
        return s;
      }
  }
  ADD_FAILURE() << "no household scene of seed 1 with a wall within " << max_distance << " m";
  return Household(1, 0);
}

TEST(SynthHousehold, ScenesMixWallsFurnitureObjectsPatternsAndExports) {
  int walls = 0, touching = 0, furniture = 0, near_height = 0, on_board = 0, patterned = 0,
      patterned_cover = 0, flat = 0, wrinkled = 0, no_up = 0, no_color = 0, low_contrast = 0;
  std::set<int> wrinkle_counts;
  for (int index = 0; index < 24; ++index) {
    const Scene s = Household(1, index);
    EXPECT_TRUE(s.household());
    walls += !s.walls.empty();
    for (const Wall& w : s.walls) {
      touching += w.distance == 0.0;
      EXPECT_NEAR(w.normal.norm(), 1.0, 1e-9);
      // The wall stands outside the board outline, at its recorded distance.
      double min_d = 1e9;
      for (const Vec2d& q : s.board.Outline(256)) min_d = std::min(min_d, w.Distance(q));
      EXPECT_NEAR(min_d, w.distance, 1e-9) << w.side;
      // The sensor is inside the room.
      EXPECT_GT(w.Distance(s.BoardFromScan().translation().head<2>()), 0.2);
    }
    bool has_furniture = false;
    for (const SceneObject& o : s.objects) {
      if (o.on_board) {
        ++on_board;
        // Standing on the board top, clear of the garment layout.
        for (const SceneObject::Part& p : o.parts) {
          EXPECT_TRUE(s.board.Contains(p.centre.head<2>()));
          int ix, iy;
          ASSERT_TRUE(s.garment.CellOf(p.centre.head<2>(), &ix, &iy));
          EXPECT_EQ(s.garment.mask[s.garment.Index(ix, iy)], 0);
        }
      } else {
        has_furniture = true;
        near_height += std::abs(o.top_z) <= 0.15;
      }
    }
    furniture += has_furniture;
    patterned += s.garment_pattern.kind != Pattern::Kind::kSolid && s.garment_pattern.colors.size() >= 2;
    patterned_cover += s.cover_pattern.kind != Pattern::Kind::kSolid;
    (s.wrinkles.empty() ? flat : wrinkled) += 1;
    wrinkle_counts.insert(static_cast<int>(s.wrinkles.size()));
    no_up += !s.export_up;
    no_color += !s.export_color;
    const Rgb& g = s.garment_color;
    const Rgb& c = s.board.cover_color;
    low_contrast += std::abs(g[0] - c[0]) + std::abs(g[1] - c[1]) + std::abs(g[2] - c[2]) < 80;
  }
  EXPECT_GE(walls, 12);
  EXPECT_GE(touching, 2);
  EXPECT_GE(furniture, 22);  // nearly every scene has furniture (when it fits in the room)
  EXPECT_GE(near_height, 22);
  EXPECT_GE(on_board, 6);
  EXPECT_GE(patterned, 6);
  EXPECT_GE(patterned_cover, 4);
  EXPECT_GE(flat, 2);
  EXPECT_GE(wrinkled, 12);
  EXPECT_GE(wrinkle_counts.size(), 3u);
  EXPECT_GE(no_up, 4);
  EXPECT_GE(no_color, 2);
  EXPECT_GE(low_contrast, 3);
}

TEST(SynthHousehold, PatternsHaveTheirColours) {
  Pattern p;
  p.kind = Pattern::Kind::kStripes;
  p.colors = {{10, 10, 10}, {200, 0, 0}};
  p.period = 0.02;
  p.duty = 0.5;
  const Rgb fallback{1, 2, 3};
  EXPECT_EQ(p.At({0.005, 0.3}, fallback), p.colors[1]);  // first half of a period
  EXPECT_EQ(p.At({0.015, -0.2}, fallback), p.colors[0]);
  EXPECT_EQ(p.At({0.025, 0.0}, fallback), p.colors[1]);
  Pattern solid;
  EXPECT_EQ(solid.At({0.1, 0.1}, fallback), fallback);
  for (Pattern::Kind kind : {Pattern::Kind::kChecks, Pattern::Kind::kDots, Pattern::Kind::kPrint}) {
    p.kind = kind;
    p.colors = {{10, 10, 10}, {200, 0, 0}, {0, 0, 200}};
    p.period = 0.03;
    p.duty = 0.8;
    std::set<Rgb> seen;
    for (int i = 0; i < 100; ++i)
      for (int j = 0; j < 100; ++j) seen.insert(p.At({0.003 * i, 0.003 * j}, fallback));
    EXPECT_GE(seen.size(), 2u) << ToString(kind);
    for (const Rgb& c : seen) EXPECT_NE(std::find(p.colors.begin(), p.colors.end(), c), p.colors.end());
  }
}

TEST(SynthHousehold, DeterministicForASeedAndDifferentAcrossSeeds) {
  const Scene a = Household(7, 3), b = Household(7, 3), c = Household(8, 3);
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (std::size_t i = 0; i < a.walls.size(); ++i) {
    EXPECT_EQ(a.walls[i].point, b.walls[i].point);
    EXPECT_EQ(a.walls[i].color, b.walls[i].color);
  }
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) EXPECT_EQ(a.objects[i].parts.size(), b.objects[i].parts.size());
  EXPECT_TRUE(a.BoardFromScan().isApprox(b.BoardFromScan()));
  EXPECT_EQ(a.garment.mask, b.garment.mask);
  EXPECT_FALSE(a.BoardFromScan().isApprox(c.BoardFromScan()));
  const RgbdFrame fa = SimulateRgbdFrame(a, QuickHousehold()), fb = SimulateRgbdFrame(b, QuickHousehold());
  EXPECT_EQ(fa.depth, fb.depth);
  EXPECT_EQ(fa.color, fb.color);
  EXPECT_EQ(fa.label, fb.label);
}

TEST(SynthHousehold, FusedWallIsPresentAndVertical) {
  std::string side;
  const Scene s = SceneWithWall(0.15, &side);
  const KinfuResult r = SimulateKinfu(s, QuickHousehold());
  const auto* surface = r.scan.property("surface");
  ASSERT_NE(surface, nullptr);
  std::vector<Vec3d> wall;
  for (std::size_t i = 0; i < r.scan.size(); ++i)
    if ((*surface)[i] == static_cast<double>(Surface::kWall)) wall.push_back(r.board_from_scan * r.scan.points[i].cast<double>());
  ASSERT_GT(wall.size(), 500u) << "wall " << side;
  // Plane fit: the smallest principal direction of the wall vertices is horizontal.
  Vec3d mean = Vec3d::Zero();
  for (const Vec3d& p : wall) mean += p;
  mean /= static_cast<double>(wall.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3d& p : wall) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Vec3d normal = es.eigenvectors().col(0);
  EXPECT_LT(std::abs(normal.z()), 0.03) << "wall normal " << normal.transpose();
  EXPECT_LT(std::sqrt(es.eigenvalues()(0) / wall.size()), 0.004);  // flat within a few mm
  // It rises above the board top and reaches down toward the floor.
  double zmin = 1e9, zmax = -1e9;
  for (const Vec3d& p : wall) {
    zmin = std::min(zmin, p.z());
    zmax = std::max(zmax, p.z());
  }
  EXPECT_GT(zmax, 0.1);
  EXPECT_LT(zmin, -0.3);
}

TEST(SynthHousehold, GarmentPropertyMatchesTheGarmentSurface) {
  for (int index : {0, 1, 2}) {
    const Scene s = Household(2026, index);
    const KinfuResult r = SimulateKinfu(s, QuickHousehold());
    const auto& garment = *r.scan.property("garment");
    const auto& label = *r.scan.property("label");
    const auto& surface = *r.scan.property("surface");
    std::size_t on_top = 0, near_surface = 0, cloth_height = 0, cloth_height_garment = 0;
    for (std::size_t i = 0; i < r.scan.size(); ++i) {
      const Vec3d p = r.board_from_scan * r.scan.points[i].cast<double>();
      EXPECT_EQ(garment[i] != 0, surface[i] == static_cast<double>(Surface::kGarment));
      if (label[i] != 0) {
        EXPECT_NE(garment[i], 0) << i;
      }
      int ix, iy;
      const bool in_layout = s.garment.CellOf(p.head<2>(), &ix, &iy) && s.garment.mask[s.garment.Index(ix, iy)];
      if (garment[i] != 0 && s.board.Contains(p.head<2>())) {
        ++on_top;
        ASSERT_TRUE(in_layout);
        near_surface += std::abs(p.z() - s.garment.HeightAt(p.head<2>())) < 0.005;
      }
      // Conversely, a vertex on the cloth's surface well inside the layout is garment.
      if (in_layout && s.board.Contains(p.head<2>()) && std::abs(p.z() - s.garment.height[s.garment.Index(ix, iy)]) < 0.002) {
        ++cloth_height;
        cloth_height_garment += garment[i] != 0;
      }
    }
    ASSERT_GT(on_top, 2000u) << index;
    EXPECT_GT(near_surface, on_top * 97 / 100) << index;
    EXPECT_GT(cloth_height_garment, cloth_height * 99 / 100) << index;
  }
}

TEST(SynthHousehold, FrameDepthBackProjectsOntoTheSceneWithinTheNoise) {
  const Scene s = Household(1, 4);
  const ScannerOptions o = PresetScannerOptions("household");
  const RgbdFrame f = SimulateRgbdFrame(s, o);
  const CameraIntrinsics& K = f.intrinsics;
  ASSERT_EQ(f.depth.size(), static_cast<std::size_t>(K.width * K.height));
  std::size_t valid = 0, hit = 0, within = 0, on_surface = 0;
  std::size_t edges = 0, edges_missing = 0;
  const LabelGrid labels = ComputeLabelGrid(s);
  for (int v = 1; v + 1 < K.height; ++v)
    for (int u = 1; u + 1 < K.width; ++u) {
      const std::size_t i = f.Index(u, v);
      const double zt = f.true_depth[i], z = f.depth[i];
      if (zt > 0) ++hit;
      if (z <= 0) {
        EXPECT_TRUE(z == 0);
        continue;
      }
      ASSERT_GT(zt, 0) << "a reading where nothing is in range";
      ++valid;
      const double sigma = o.noise_a + o.noise_b * (zt - 0.4) * (zt - 0.4);
      const double step = zt * zt * o.disparity_step_px / (K.fx * o.baseline);
      // Noise plus the grazing-angle term and half a quantisation step.
      within += std::abs(z - zt) < 5 * sigma + 0.5 * step + 1e-4;
      const Vec3d p_cam(z * (u - K.cx) / K.fx, z * (v - K.cy) / K.fy, z);
      on_surface += ClassifyPoint(s, labels, f.board_from_camera * p_cam).surface != Surface::kNone;
      // Depth jumps (object and board edges) lose pixels.
      const float right = f.true_depth[f.Index(u + 1, v)];
      if (right > 0 && std::abs(right - zt) > 0.05) ++edges;
    }
  for (int v = 1; v + 1 < K.height; ++v)
    for (int u = 1; u + 1 < K.width; ++u) {
      const std::size_t i = f.Index(u, v);
      const float right = f.true_depth[f.Index(u + 1, v)], zt = f.true_depth[i];
      if (zt > 0 && right > 0 && std::abs(right - zt) > 0.05) edges_missing += f.depth[i] <= 0;
    }
  ASSERT_GT(valid, static_cast<std::size_t>(K.width * K.height) / 2);
  EXPECT_GT(within, valid * 995 / 1000);
  EXPECT_GT(on_surface, valid * 97 / 100);
  EXPECT_LT(valid, hit);  // holes
  // Depth is quantised: few distinct values within 1 mm steps at ~1 m.
  std::set<float> levels;
  for (std::size_t i = 0; i < f.depth.size(); ++i)
    if (f.depth[i] > 0.99f && f.depth[i] < 1.01f) levels.insert(f.depth[i]);
  EXPECT_LT(levels.size(), 20u);
  // Masks: only where there is a reading; wrinkle pixels are garment pixels.
  const auto wm = FrameWrinkleMask(f), gm = FrameGarmentMask(f);
  std::size_t garment = 0;
  for (std::size_t i = 0; i < wm.size(); ++i) {
    if (wm[i]) {
      EXPECT_EQ(gm[i], 255);
    }
    if (gm[i]) {
      EXPECT_GT(f.depth[i], 0.f);
    }
    garment += gm[i] != 0;
  }
  EXPECT_GT(garment, 5000u);
}

TEST(SynthHousehold, DatasetJsonRecordsNoUpWhereTheExportOmitsIt) {
  DatasetOptions o;
  o.preset = "household";
  o.seed = 1;
  o.points = 5000;  // the export plan does not depend on the scanner: dense sampling is quick
  std::vector<GeneratedScan> scans;
  for (int index = 0; index < 12; ++index) scans.push_back(GenerateScan(o, index));
  const nlohmann::json j = nlohmann::json::parse(DatasetJson(o, scans));
  EXPECT_FALSE(j.contains("up_axis"));  // poses differ per scan: never a dataset-wide up
  int omitted = 0, recorded = 0, colorless = 0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const auto& e = j["scans"][k];
    ASSERT_TRUE(e.contains("truth_up_axis"));
    EXPECT_EQ(e.contains("up_axis"), scans[k].up_recorded);
    EXPECT_EQ(e.contains("robot_from_scan"), scans[k].up_recorded);
    (scans[k].up_recorded ? recorded : omitted) += 1;
    EXPECT_EQ(scans[k].scan.colors.empty(), !scans[k].has_color);
    colorless += !scans[k].has_color;
    EXPECT_TRUE(e.contains("walls"));
    EXPECT_TRUE(e.contains("objects"));
  }
  EXPECT_GT(omitted, 0);
  EXPECT_GT(recorded, 0);
  EXPECT_GT(colorless, 0);
  o.up_axis = "omit";
  o.color = "no";
  const GeneratedScan forced = GenerateScan(o, 0);
  EXPECT_FALSE(forced.up_recorded);
  EXPECT_TRUE(forced.scan.colors.empty());
  o.up_axis = "sometimes";
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace ironkit::synth
