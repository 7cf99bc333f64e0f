// Simulated RGB-D frames (noise, missing pixels), TSDF fusion determinism and accuracy, dense
// sampling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "synth/scene.h"

namespace ironkit::synth {
namespace {

// A camera at `eye` (board frame) looking at `target`, image x along board +x where possible.
Eigen::Isometry3d LookAt(const Vec3d& eye, const Vec3d& target) {
  const Vec3d z = (target - eye).normalized();
  Vec3d x = Vec3d::UnitX() - Vec3d::UnitX().dot(z) * z;
  if (x.norm() < 1e-6) x = Vec3d::UnitY() - Vec3d::UnitY().dot(z) * z;
  x.normalize();
  const Vec3d y = z.cross(x);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

// The board alone: no garment.
Scene BareBoard() {
  Scene s = MakeScene(SceneOptions{"tune", 101, 0});
  std::fill(s.garment.mask.begin(), s.garment.mask.end(), 0);
  return s;
}

TEST(SynthScanner, DepthNoiseGrowsWithDepthSquared) {
  const Scene s = BareBoard();
  ScannerOptions o;
  o.random_dropout = 0.0;
  for (double height : {1.0, 1.5}) {
    // Straight down on the board top: incidence ~0..16 deg, so only the depth term matters.
    const DepthFrame f = RenderDepth(s, LookAt({-0.1, 0.0, height}, {-0.1, 0.001, 0.0}), o, 42);
    double sum = 0, sum2 = 0;
    std::size_t n = 0, centre_missing = 0;
    for (std::size_t i = 0; i < f.depth.size(); ++i) {
      if (std::abs(f.true_depth[i] - height) > 1e-3) continue;  // board top at the image centre
      if (f.depth[i] <= 0) {
        ++centre_missing;
        continue;
      }
      const double e = f.depth[i] - f.true_depth[i];
      sum += e;
      sum2 += e * e;
      ++n;
    }
    ASSERT_GT(n, 2000u) << height;
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    const double expected = o.noise_a + o.noise_b * (height - 0.4) * (height - 0.4);
    EXPECT_NEAR(sd, expected, 0.06 * expected) << "height " << height;
    EXPECT_NEAR(mean, 0.0, 4 * expected / std::sqrt(static_cast<double>(n)));
    EXPECT_EQ(centre_missing, 0u);  // head-on: no missing pixels without random dropout
  }
}

TEST(SynthScanner, MissingPixelsAtGrazingAngles) {
  const Scene s = BareBoard();
  ScannerOptions o;
  o.random_dropout = 0.0;
  // Low over the board, looking along it: the board top is seen at 70-88 deg incidence.
  const DepthFrame f = RenderDepth(s, LookAt({-0.9, 0.0, 0.12}, {0.2, 0.0, 0.0}), o, 7);
  std::size_t low = 0, high = 0, mid = 0, mid_missing = 0;
  for (std::size_t i = 0; i < f.depth.size(); ++i) {
    if (f.true_depth[i] <= 0) {
      EXPECT_EQ(f.depth[i], 0.f);
      continue;
    }
    const double inc = f.incidence_deg[i];
    if (inc < o.grazing_start_deg) {
      ++low;
      EXPECT_GT(f.depth[i], 0.f) << inc;
    } else if (inc >= o.grazing_full_deg) {
      ++high;
      EXPECT_EQ(f.depth[i], 0.f) << inc;
    } else {
      ++mid;
      mid_missing += f.depth[i] <= 0;
    }
  }
  EXPECT_GT(high, 1000u);
  EXPECT_GT(mid, 1000u);
  // In between the dropout probability rises linearly: some but not all are missing.
  EXPECT_GT(mid_missing, mid / 10);
  EXPECT_LT(mid_missing, mid * 9 / 10);
  EXPECT_GT(low, 1000u);
}

ScannerOptions Coarse() {
  ScannerOptions o;
  o.voxel = 0.006;
  o.pan_steps = 3;
  o.tilt_steps = 2;
  return o;
}

TEST(SynthScanner, KinfuIsDeterministicWhateverTheThreads) {
  const Scene s = MakeScene(SceneOptions{"paper10", 1, 5});
  ScannerOptions o = Coarse();
  o.threads = 1;
  const KinfuResult a = SimulateKinfu(s, o);
  o.threads = 2;
  const KinfuResult b = SimulateKinfu(s, o);
  ASSERT_GT(a.scan.size(), 5000u);
  ASSERT_EQ(a.scan.size(), b.scan.size());
  EXPECT_TRUE(std::equal(a.scan.points.begin(), a.scan.points.end(), b.scan.points.begin()));
  EXPECT_EQ(a.scan.colors, b.scan.colors);
  EXPECT_EQ(*a.scan.property("label"), *b.scan.property("label"));
  o.seed = 99;  // another noise seed: another mesh
  const KinfuResult c = SimulateKinfu(s, o);
  EXPECT_FALSE(c.scan.size() == a.scan.size() &&
               std::equal(a.scan.points.begin(), a.scan.points.end(), c.scan.points.begin()));
}

TEST(SynthScanner, KinfuVerticesLieOnTheSceneWithGroundTruth) {
  Scene s = MakeScene(SceneOptions{"paper10", 1, 5});
  const KinfuResult r = SimulateKinfu(s, Coarse());
  EXPECT_EQ(r.frames, 6);
  EXPECT_GT(r.missing_pixel_fraction, 0.0);
  EXPECT_LT(r.missing_pixel_fraction, 0.5);
  EXPECT_TRUE(r.board_from_scan.isApprox(s.BoardFromScan()));
  const auto& label = *r.scan.property("label");
  const auto& garment = *r.scan.property("garment");
  ASSERT_EQ(label.size(), r.scan.size());
  std::vector<double> err;
  std::size_t labelled = 0, on_garment = 0, labelled_not_garment = 0;
  for (std::size_t i = 0; i < r.scan.size(); ++i) {
    const Vec3d p = r.board_from_scan * r.scan.points[i].cast<double>();
    labelled += label[i] != 0;
    on_garment += garment[i] != 0;
    labelled_not_garment += label[i] != 0 && garment[i] == 0;
    if (garment[i] != 0 && s.board.Contains(p.head<2>())) {
      const double h = s.garment.HeightAt(p.head<2>());
      if (std::isfinite(h)) err.push_back(std::abs(p.z() - h));
    }
  }
  EXPECT_EQ(labelled_not_garment, 0u);
  EXPECT_GT(labelled, 100u);
  EXPECT_GT(on_garment, r.scan.size() / 5);
  ASSERT_GT(err.size(), 1000u);
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  EXPECT_LT(err[err.size() / 2], 0.0015);  // fused surface within 1.5 mm of the true cloth
  // Pressing the wrinkles flat and relabelling the same vertices removes every label.
  PressFlat(&s.garment, {0.0, 0.0}, 0.0, {1.0, 1.0}, 0.0);
  Scan relabelled = r.scan;
  LabelScan(s, r.board_from_scan, LabelOptions{}, &relabelled);
  const auto& after = *relabelled.property("label");
  EXPECT_EQ(std::count_if(after.begin(), after.end(), [](double v) { return v != 0; }), 0);
  EXPECT_EQ(*relabelled.property("garment"), garment);
}

TEST(SynthScanner, DenseSceneHasAboutNPoints) {
  const Scene s = MakeScene(SceneOptions{"dense", 1, 0});
  DenseOptions o;
  o.points = 60000;
  const Scan a = SampleDenseScene(s, o);
  EXPECT_GT(a.size(), 54000u);
  EXPECT_LT(a.size(), 66000u);
  const Scan b = SampleDenseScene(s, o);
  EXPECT_TRUE(std::equal(a.points.begin(), a.points.end(), b.points.begin()));
  const auto& label = *a.property("label");
  const auto& garment = *a.property("garment");
  EXPECT_GT(std::count_if(label.begin(), label.end(), [](double v) { return v != 0; }), 200);
  EXPECT_GT(std::count_if(garment.begin(), garment.end(), [](double v) { return v != 0; }), 10000);
  // In the scan frame, like a KinectFusion scan: the board top is not z = const.
  const Eigen::Isometry3d board_from_scan = s.BoardFromScan();
  for (std::size_t i = 0; i < a.size(); i += 997) {
    const Vec3d p = board_from_scan * a.points[i].cast<double>();
    EXPECT_GT(p.z(), -0.30);
    EXPECT_LT(p.z(), 0.05);
  }
}

TEST(SynthScanner, OptionsAreCheckedWithTheFieldNamed) {
  EXPECT_NO_THROW(ScannerOptions{}.Check());
  EXPECT_NO_THROW(DenseOptions{}.Check());
  ScannerOptions o;
  o.voxel = 0.0;
  try {
    o.Check();
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ScannerOptions.voxel"), std::string::npos) << e.what();
  }
  o = ScannerOptions{};
  o.grazing_full_deg = 10;
  EXPECT_THROW(o.Check(), Error);
  EXPECT_EQ(PresetScannerOptions("hard").noise_scale, 2.0);
  EXPECT_THROW(PresetScannerOptions("nope"), Error);
}

}  // namespace
}  // namespace ironkit::synth
