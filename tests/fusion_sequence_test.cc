// `ironkit fuse` graded on the simulator's own scene: `synth --sequence` writes 60 noisy
// 640x480 frames of a paper10 scene with the exact poses and the true surface; the fused mesh
// (4 mm voxels) is compared with that surface.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "cli_run.h"
#include "fusion/fuse.h"
#include "fusion/sequence.h"
#include "fusion/truth.h"
#include "io/scan_io.h"

namespace ironkit {
namespace {

namespace fs = std::filesystem;
using testing::RunIronkit;

const fs::path kDir = fs::path(IRONKIT_TEST_OUTPUT_DIR) / "sequence";

struct SurfaceError {
  double rms = 0;
  std::size_t graded = 0, far = 0;
};

// Over the vertices whose nearest true point is on the board top or the garment (the surfaces
// perception reads), within 5 mm; `far` counts the vertices with no true point within 5 mm.
SurfaceError GradeMesh(const Scan& mesh, const Eigen::Isometry3d& truth_from_mesh) {
  static const Scan truth = ReadScan((kDir / "seq" / "surface.ply").string());
  static const fusion::TruthIndex index(truth, 0.005);
  const std::vector<double>* surface = truth.property("surface");
  EXPECT_TRUE(surface && truth.normals.size() == truth.points.size());
  SurfaceError e;
  double sq = 0;
  for (const Vec3f& v : mesh.points) {
    const Eigen::Vector3f p = (truth_from_mesh * v.cast<double>()).cast<float>();
    const int j = index.Nearest(p);
    if (j < 0) {
      ++e.far;
      continue;
    }
    const int s = static_cast<int>((*surface)[j]);
    if (s != 2 && s != 4) continue;  // Surface::kBoard, kGarment
    const double d = truth.normals[j].dot(p - truth.points[j]);
    sq += d * d;
    ++e.graded;
  }
  e.rms = e.graded ? std::sqrt(sq / e.graded) : 1e9;
  return e;
}

class FuseSequence : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (fs::exists(kDir / "seq" / "surface.ply")) return;  // made once per build tree
    fs::create_directories(kDir);
    const auto r = RunIronkit("synth " + (kDir / "scans").string() + " --preset paper10 --count 1 --sequence " +
                              (kDir / "seq").string() + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
};

TEST_F(FuseSequence, WithTruePosesTheMeshLiesOnTheTrueSurface) {
  const std::string out = (kDir / "gt_poses.ply").string();
  const auto r = RunIronkit("fuse " + (kDir / "seq").string() + " -o " + out + " --voxel 0.004 --poses groundtruth");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::printf("%s", r.output.substr(r.output.rfind("[fuse] frame 60/60")).c_str());
  const Scan mesh = ReadScan(out);
  const SurfaceError e = GradeMesh(mesh, Eigen::Isometry3d::Identity());
  std::printf("true poses: RMS %.3f mm over %zu board/garment vertices; %zu of %zu vertices > 5 mm from the truth\n",
              e.rms * 1000, e.graded, e.far, mesh.points.size());
  EXPECT_GT(e.graded, 20000u);
  EXPECT_LE(e.rms, 0.0015);
}

// ICP tracking (no poses) with depth to 3 m (the default; the floor far away in view).
// Unweighted depth-only ICP drifted to 338 mm RMS over these 60 frames (measured at 7baf0fe)
// without the lost-track check firing: the far floor's noisy readings outweighed the board (in
// a 1.5 m volume unweighted ICP stays within 0.83 mm, so that case would not tell the fix).
// Noise-weighted (tracking.h): 1.74 mm, mesh 0.436 mm. The targets: trajectory <= 5 mm, mesh <= 3 mm.
TEST_F(FuseSequence, TrackedTrajectoryAndMeshAreAccurate) {
  const std::string out = (kDir / "tracked.ply").string();
  const auto r = RunIronkit("fuse " + (kDir / "seq").string() + " -o " + out + " --voxel 0.004");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fusion::RgbdSequence seq = fusion::ReadSequence((kDir / "seq").string(), fusion::SequenceOptions());
  const auto truth = fusion::PosesForFrames(seq, fusion::ReadTumPoses(seq.groundtruth), seq.groundtruth, 0.02);
  const auto tracked = fusion::PosesForFrames(seq, fusion::ReadTumPoses((kDir / "tracked.poses.txt").string()),
                                              "tracked.poses.txt", 0.02);
  const double rms = fusion::TrajectoryRmsError(truth, tracked);
  const SurfaceError e = GradeMesh(ReadScan(out), truth[0] * tracked[0].inverse());
  std::printf("tracked: trajectory RMS %.2f mm; mesh RMS %.3f mm over %zu board/garment vertices\n", rms * 1000,
              e.rms * 1000, e.graded);
  EXPECT_LE(rms, 0.005);
  EXPECT_GT(e.graded, 10000u);
  EXPECT_LE(e.rms, 0.003);
}

}  // namespace
}  // namespace ironkit
