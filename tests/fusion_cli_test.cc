// `ironkit fuse` end to end on small analytic sequences: outputs, and every bad input gives
// one line naming the file or frame and exit 1.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "cli_run.h"
#include "fusion/sequence.h"
#include "fusion_test_scenes.h"
#include "io/image_io.h"
#include "io/scan_io.h"

namespace ironkit {
namespace {

namespace fs = std::filesystem;
using testing::RunIronkit;

// A depth image in metres as a 16-bit PNG of `units_per_metre`.
void WriteDepth(const fusion::DepthImage& img, double units_per_metre, const std::string& path) {
  cv::Mat depth(img.height, img.width, CV_16UC1);
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u)
      depth.at<std::uint16_t>(v, u) =
          static_cast<std::uint16_t>(std::lround(img.depth[static_cast<std::size_t>(v) * img.width + u] * units_per_metre));
  WriteImage(path, depth);
}

class FuseCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(IRONKIT_TEST_OUTPUT_DIR) / ("cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "seq" / "depth");
    fs::create_directories(dir_ / "seq" / "rgb");
  }
  std::string Seq() const { return (dir_ / "seq").string(); }
  std::string Out() const { return (dir_ / "mesh.ply").string(); }
  // A TUM-style sequence of the analytic scene: `frames` frames, 0.5 degree apart, 5000/m.
  void WriteSequence(int frames = 4, bool write_gt = true) {
    const testing::AnalyticScene scene;
    const PinholeCamera K = testing::TestCamera(160, 120);
    std::ofstream depth_txt(dir_ / "seq" / "depth.txt"), rgb_txt(dir_ / "seq" / "rgb.txt");
    std::ofstream gt;
    if (write_gt) gt.open(dir_ / "seq" / "groundtruth.txt");
    for (int k = 0; k < frames; ++k) {
      const double a = 0.01 * k;
      const Eigen::Isometry3d T =
          testing::LookAt(Eigen::Vector3d(0.7 * std::cos(a), 0.7 * std::sin(a), 0.7), Eigen::Vector3d(0.05, 0.05, 0));
      const fusion::DepthImage img = scene.Render(K, T);
      cv::Mat bgr(K.height, K.width, CV_8UC3);
      for (int v = 0; v < K.height; ++v)
        for (int u = 0; u < K.width; ++u) {
          const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
          bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(img.color[i][2], img.color[i][1], img.color[i][0]);
        }
      char name[32];
      std::snprintf(name, sizeof name, "%.6f", 1.0 + k / 30.0);
      WriteDepth(img, 5000, (dir_ / "seq" / "depth" / (std::string(name) + ".png")).string());
      WriteImage((dir_ / "seq" / "rgb" / (std::string(name) + ".png")).string(), bgr);
      depth_txt << name << " depth/" << name << ".png\n";
      rgb_txt << name << " rgb/" << name << ".png\n";
      const Eigen::Quaterniond q(T.rotation());
      if (write_gt)
        gt << name << " " << T.translation().x() << " " << T.translation().y() << " " << T.translation().z() << " "
           << q.x() << " " << q.y() << " " << q.z() << " " << q.w() << "\n";
    }
    std::ofstream(dir_ / "seq" / "intrinsics.json")
        << "{\"fx\": " << K.fx << ", \"fy\": " << K.fy << ", \"cx\": " << K.cx << ", \"cy\": " << K.cy
        << ", \"width\": " << K.width << ", \"height\": " << K.height << ", \"depth_scale\": 0.0002}\n";
  }
  // Expects exit 1 and one error line containing `needle`.
  static void ExpectError(const testing::RunResult& r, const std::string& needle) {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_FALSE(r.signaled);
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
    const std::size_t err = r.output.find("error:");
    ASSERT_NE(err, std::string::npos) << r.output;
    EXPECT_EQ(r.output.find('\n', err), r.output.size() - 1) << "one line at the end: " << r.output;
  }
  fs::path dir_;
};

TEST_F(FuseCli, HelpExplainsTheInputs) {
  const auto r = RunIronkit("fuse --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("TUM"), std::string::npos);
  EXPECT_NE(r.output.find("--poses"), std::string::npos);
  EXPECT_NE(r.output.find("--voxel"), std::string::npos);
}

TEST_F(FuseCli, TrackedRunWritesMeshAndPoses) {
  WriteSequence();
  const auto r = RunIronkit("fuse " + Seq() + " -o " + Out() + " --voxel 0.004");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[fuse] frame 4/4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("peak memory"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("trajectory RMS error"), std::string::npos) << r.output;
  const Scan mesh = ReadScan(Out());
  EXPECT_GT(mesh.points.size(), 1000u);
  EXPECT_EQ(mesh.colors.size(), mesh.points.size());
  const auto poses = fusion::ReadTumPoses((dir_ / "mesh.poses.txt").string());
  ASSERT_EQ(poses.size(), 4u);
  EXPECT_NEAR(poses[0].timestamp, 1.0, 1e-6);
  EXPECT_TRUE(poses[0].world_from_camera.isApprox(Eigen::Isometry3d::Identity()));
}

TEST_F(FuseCli, GivenPosesAreUsedAndWrittenBack) {
  WriteSequence();
  const auto r = RunIronkit("fuse " + Seq() + " -o " + Out() + " --voxel 0.004 --poses groundtruth -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto truth = fusion::ReadTumPoses(Seq() + "/groundtruth.txt");
  const auto used = fusion::ReadTumPoses((dir_ / "mesh.poses.txt").string());
  ASSERT_EQ(used.size(), truth.size());
  for (std::size_t k = 0; k < used.size(); ++k)
    EXPECT_LT((used[k].world_from_camera.translation() - truth[k].world_from_camera.translation()).norm(), 1e-6);
}

TEST_F(FuseCli, MissingFrameIsNamed) {
  WriteSequence();
  fs::remove(dir_ / "seq" / "depth" / "1.033333.png");
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out()), "1.033333.png: missing (listed in depth.txt");
}

TEST_F(FuseCli, UnreadableFrameIsNamed) {
  WriteSequence();
  std::ofstream(dir_ / "seq" / "depth" / "1.066667.png") << "not a png";
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out() + " --poses groundtruth"), "1.066667.png");
}

TEST_F(FuseCli, FrameSizeDifferentFromTheIntrinsicsIsNamed) {
  WriteSequence();
  WriteImage((dir_ / "seq" / "depth" / "1.033333.png").string(), cv::Mat(60, 80, CV_16UC1, cv::Scalar(5000)));
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out() + " --poses groundtruth"), "1.033333.png: depth image is 80x60");
}

TEST_F(FuseCli, ColourSizeDifferentFromTheIntrinsicsIsNamed) {
  WriteSequence();
  WriteImage((dir_ / "seq" / "rgb" / "1.000000.png").string(), cv::Mat(60, 80, CV_8UC3, cv::Scalar(1, 2, 3)));
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out() + " --poses groundtruth"), "1.000000.png: colour image is 80x60");
}

TEST_F(FuseCli, NonFiniteQuaternionIsNamedWithItsLine) {
  WriteSequence();
  std::ofstream(dir_ / "poses.txt") << "# t tx ty tz qx qy qz qw\n1.0 0 0 0 0 0 0 1\n1.033333 0 0 0 nan 0 0 1\n";
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out() + " --poses " + (dir_ / "poses.txt").string()),
              "poses.txt:3: quaternion 'nan' is not finite");
}

TEST_F(FuseCli, NonUnitQuaternionIsNamedWithItsLine) {
  WriteSequence();
  std::ofstream(dir_ / "poses.txt") << "1.0 0 0 0 0 0 0 2\n";
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out() + " --poses " + (dir_ / "poses.txt").string()),
              "poses.txt:1: quaternion (0, 0, 0, 2) has norm 2, not 1");
}

TEST_F(FuseCli, FrameWithoutPoseIsNamed) {
  WriteSequence();
  std::ofstream(dir_ / "poses.txt") << "1.0 0 0 0 0 0 0 1\n";
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out() + " --poses " + (dir_ / "poses.txt").string()),
              "no pose within 0.020000 s of frame 1.033333");
}

TEST_F(FuseCli, EmptyVolumeIsAnError) {
  WriteSequence();
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out() + " --poses groundtruth --max-depth 0.4"),
              "empty volume: no surface in 4 frame(s)");
}

TEST_F(FuseCli, VolumeBeyondTheMemoryLimitIsRefusedBeforeAllocating) {
  WriteSequence();
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out() + " --voxel 0.001 --max-memory-mb 2"),
              "frame 1.000000 (");
  const auto r = RunIronkit("fuse " + Seq() + " -o " + Out() + " --voxel 0.001 --max-memory-mb 2");
  EXPECT_NE(r.output.find("more than the 2.0 MiB allowed"), std::string::npos) << r.output;
}

TEST_F(FuseCli, LostTrackingNamesTheFrame) {
  WriteSequence(3);
  // Frame 3 replaced by a view of other floor, far from the model: no overlap.
  const testing::AnalyticScene scene;
  const PinholeCamera K = testing::TestCamera(160, 120);
  const fusion::DepthImage img =
      scene.Render(K, testing::LookAt(Eigen::Vector3d(0.2, -0.6, 0.5), Eigen::Vector3d(0.2, -0.95, 0.0)));
  WriteDepth(img, 5000, (dir_ / "seq" / "depth" / "1.066667.png").string());
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out()), "frame 1.066667 (");
  const auto r = RunIronkit("fuse " + Seq() + " -o " + Out());
  EXPECT_NE(r.output.find("tracking lost"), std::string::npos) << r.output;
}

TEST_F(FuseCli, TumFolderWithoutIntrinsicsIsAnError) {
  WriteSequence(2);
  fs::remove(dir_ / "seq" / "intrinsics.json");
  ExpectError(RunIronkit("fuse " + Seq() + " -o " + Out()), "needs --intrinsics FILE");
}

TEST_F(FuseCli, NotASequenceIsAnError) {
  ExpectError(RunIronkit("fuse " + (dir_ / "nothing").string() + " -o " + Out()), "nothing: no such folder");
  ExpectError(RunIronkit("fuse " + (dir_ / "seq" / "rgb").string() + " -o " + Out()), "no frames");
}

TEST_F(FuseCli, FramesFolderInNameOrder) {
  // The project's own frame format: NAME.depth.png + NAME.intrinsics.json (millimetres).
  const testing::AnalyticScene scene;
  const PinholeCamera K = testing::TestCamera(160, 120);
  fs::create_directories(dir_ / "frames");
  for (int k = 0; k < 3; ++k) {
    const double a = 0.01 * k;
    const fusion::DepthImage img = scene.Render(
        K, testing::LookAt(Eigen::Vector3d(0.7 * std::cos(a), 0.7 * std::sin(a), 0.7), Eigen::Vector3d(0.05, 0.05, 0)));
    const std::string name = "shot_" + std::to_string(k);
    WriteDepth(img, 1000, (dir_ / "frames" / (name + ".depth.png")).string());
    std::ofstream(dir_ / "frames" / (name + ".intrinsics.json"))
        << "{\"fx\": " << K.fx << ", \"fy\": " << K.fy << ", \"cx\": " << K.cx << ", \"cy\": " << K.cy
        << ", \"width\": " << K.width << ", \"height\": " << K.height << ", \"depth_scale\": 0.001}\n";
  }
  const auto r = RunIronkit("fuse " + (dir_ / "frames").string() + " -o " + Out() + " --voxel 0.004");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("frame 3/3 shot_2"), std::string::npos) << r.output;
  const auto poses = fusion::ReadTumPoses((dir_ / "mesh.poses.txt").string());
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_DOUBLE_EQ(poses[2].timestamp, 2.0);
}

}  // namespace
}  // namespace ironkit
