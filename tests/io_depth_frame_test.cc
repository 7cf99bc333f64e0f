#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/check.h"
#include "io/depth_frame.h"
#include "io/image_io.h"
#include "io/scan_io.h"

namespace ironkit {
namespace {

namespace fs = std::filesystem;

class DepthFrame : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ironkit_frame_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void Write(const std::string& name, const std::string& content) const {
    std::ofstream(Path(name), std::ios::binary) << content;
  }
  // A 8x6 frame "f": depth 1000 + 10*u + v mm, pixel (2,3) without a reading.
  void WriteTinyFrame(const std::string& extra_json = "") const {
    cv::Mat depth(kH, kW, CV_16UC1);
    for (int v = 0; v < kH; ++v)
      for (int u = 0; u < kW; ++u) depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(1000 + 10 * u + v);
    depth.at<std::uint16_t>(3, 2) = 0;
    WriteImage(Path("f.depth.png"), depth);
    Write("f.intrinsics.json", "{\"fx\": 10, \"fy\": 20, \"cx\": 3.5, \"cy\": 2.5, \"width\": 8, \"height\": 6, "
                               "\"depth_scale\": 0.001" + extra_json + "}");
  }
  // Expects a FileError whose one-line message names `file` and contains `what`.
  template <typename F>
  void ExpectFileError(F&& read, const std::string& file, const std::string& what) const {
    try {
      read();
      FAIL() << "expected an error naming " << file;
    } catch (const FileError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(file), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
  static constexpr int kW = 8, kH = 6;
  fs::path dir_;
};

TEST_F(DepthFrame, BackProjectsEveryPixelIntoTheCameraFrame) {
  WriteTinyFrame();
  for (const char* name : {"f.depth.png", "f.intrinsics.json"}) {
    const Scan s = ReadScan(Path(name));
    EXPECT_EQ(s.source, Path("f.depth.png"));
    EXPECT_EQ(s.input_vertex_count, 48u);
    ASSERT_EQ(s.size(), 47u);
    EXPECT_EQ(s.dropped_nonfinite, 1u);
    EXPECT_FALSE(s.has_colors());
    for (std::size_t i = 0; i < s.size(); ++i) {
      const int u = static_cast<int>(s.input_index[i] % kW), v = static_cast<int>(s.input_index[i] / kW);
      ASSERT_FALSE(u == 2 && v == 3);
      const double z = (1000 + 10 * u + v) * 0.001;
      EXPECT_NEAR(s.points[i].z(), z, 1e-6);
      EXPECT_NEAR(s.points[i].x(), (u - 3.5) * z / 10.0, 1e-6);
      EXPECT_NEAR(s.points[i].y(), (v - 2.5) * z / 20.0, 1e-6);
    }
  }
  EXPECT_EQ(ScanName(Path("f.depth.png")), "f");
  EXPECT_EQ(ScanName(Path("f.intrinsics.json")), "f");
  EXPECT_EQ(ScanName("a/shirt.ply"), "shirt");
}

TEST_F(DepthFrame, DepthScaleOptionOverridesTheIntrinsics) {
  WriteTinyFrame();
  DepthFrameOptions o;
  o.depth_scale = 0.0001;  // 0.1 mm units
  const Scan s = ReadScan(Path("f.depth.png"), o);
  EXPECT_NEAR(s.points[0].z(), 0.1, 1e-7);  // pixel (0,0) = 1000 units
}

TEST_F(DepthFrame, RegisteredColourIsTakenPixelByPixel) {
  WriteTinyFrame();
  cv::Mat bgr(kH, kW, CV_8UC3);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(static_cast<std::uint8_t>(v), 7, static_cast<std::uint8_t>(u * 20));
  WriteImage(Path("f.color.png"), bgr);
  const Scan s = ReadScan(Path("f.depth.png"));
  ASSERT_TRUE(s.has_colors());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int u = static_cast<int>(s.input_index[i] % kW), v = static_cast<int>(s.input_index[i] / kW);
    EXPECT_EQ(s.colors[i], (Rgb{static_cast<std::uint8_t>(u * 20), 7, static_cast<std::uint8_t>(v)}));
  }
}

TEST_F(DepthFrame, SeparateColourCameraIsReprojected) {
  // Colour camera: twice the resolution, shifted 0.1 m along x (a point at x in the depth
  // camera is at x - 0.1 in the colour camera).
  WriteTinyFrame(", \"color\": {\"fx\": 20, \"fy\": 40, \"cx\": 7.5, \"cy\": 5.5, \"width\": 16, \"height\": 12, "
                 "\"color_from_depth\": [[1,0,0,-0.1],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}");
  cv::Mat bgr(12, 16, CV_8UC3);
  for (int v = 0; v < 12; ++v)
    for (int u = 0; u < 16; ++u) bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(0, static_cast<std::uint8_t>(v * 10), static_cast<std::uint8_t>(u * 10));
  WriteImage(Path("f.color.png"), bgr);
  const Scan s = ReadScan(Path("f.depth.png"));
  ASSERT_TRUE(s.has_colors());
  int checked = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d p = s.points[i].cast<double>();
    const long uc = std::lround(20 * (p.x() - 0.1) / p.z() + 7.5), vc = std::lround(40 * p.y() / p.z() + 5.5);
    if (uc < 0 || vc < 0 || uc >= 16 || vc >= 12) continue;
    EXPECT_EQ(s.colors[i][0], uc * 10) << i;
    EXPECT_EQ(s.colors[i][1], vc * 10) << i;
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

TEST_F(DepthFrame, BadInputIsOneLineNamingTheFile) {
  WriteTinyFrame();
  // Wrong size: intrinsics say 8x6, the image is 5x6.
  WriteImage(Path("small.depth.png"), cv::Mat(6, 5, CV_16UC1, cv::Scalar(1000)));
  Write("small.intrinsics.json", "{\"fx\": 10, \"fy\": 10, \"cx\": 3.5, \"cy\": 2.5, \"width\": 8, \"height\": 6}");
  ExpectFileError([&] { ReadScan(Path("small.depth.png")); }, Path("small.depth.png"), "5x6");
  // Wrong type: 8-bit depth.
  WriteImage(Path("byte.depth.png"), cv::Mat(6, 8, CV_8UC1, cv::Scalar(100)));
  fs::copy_file(Path("f.intrinsics.json"), Path("byte.intrinsics.json"));
  ExpectFileError([&] { ReadScan(Path("byte.depth.png")); }, Path("byte.depth.png"), "16-bit unsigned");
  // Intrinsics missing a field.
  WriteImage(Path("nofy.depth.png"), cv::Mat(6, 8, CV_16UC1, cv::Scalar(1000)));
  Write("nofy.intrinsics.json", "{\"fx\": 10, \"cx\": 3.5, \"cy\": 2.5, \"width\": 8, \"height\": 6}");
  ExpectFileError([&] { ReadScan(Path("nofy.depth.png")); }, Path("nofy.intrinsics.json"), "missing field \"fy\"");
  // No intrinsics at all.
  WriteImage(Path("bare.depth.png"), cv::Mat(6, 8, CV_16UC1, cv::Scalar(1000)));
  ExpectFileError([&] { ReadScan(Path("bare.depth.png")); }, Path("bare.depth.png"), "--intrinsics");
  // All zero.
  WriteImage(Path("zero.depth.png"), cv::Mat(6, 8, CV_16UC1, cv::Scalar(0)));
  fs::copy_file(Path("f.intrinsics.json"), Path("zero.intrinsics.json"));
  ExpectFileError([&] { ReadScan(Path("zero.depth.png")); }, Path("zero.depth.png"), "no pixel");
  // A registered colour image of another size.
  WriteImage(Path("f.color.png"), cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  ExpectFileError([&] { ReadScan(Path("f.depth.png")); }, Path("f.color.png"), "4x3");
  // Malformed intrinsics JSON.
  Write("f.intrinsics.json", "{\"fx\": ");
  ExpectFileError([&] { ReadScan(Path("f.depth.png")); }, Path("f.intrinsics.json"), "malformed JSON");
}

TEST_F(DepthFrame, DistortionIsIgnoredAndDefaultIntrinsicsAreKinectLike) {
  WriteTinyFrame(", \"distortion\": [0.1, -0.2, 0, 0, 0]");
  EXPECT_TRUE(ReadFrameIntrinsics(Path("f.intrinsics.json")).distortion_given);
  const Scan s = ReadScan(Path("f.depth.png"));  // a warning, same geometry
  EXPECT_NEAR(s.points[0].x(), (0 - 3.5) * 1.0 / 10.0, 1e-6);
  const FrameIntrinsics k = KinectLikeIntrinsics();
  EXPECT_EQ(k.depth.fx, 525.0);
  EXPECT_EQ(k.depth.cx, 319.5);
  EXPECT_EQ(k.depth.width, 640);
  EXPECT_EQ(ReadFrameIntrinsics("default").depth.cy, 239.5);
}

std::string SharedDir() {
  const char* env = std::getenv("IRONKIT_SHARED_DIR");
  return env ? env : IRONKIT_SHARED_DIR;
}

TEST(DepthFrameReal, ClopemaFramesWithDefaultIntrinsics) {
  const std::string dir = SharedDir() + "/data/real/clopema";
  if (!fs::exists(dir + "/cloD01158.png")) GTEST_SKIP() << dir << " is absent (CloPeMa frames not available)";
  DepthFrameOptions o;
  o.intrinsics = "default";
  for (const char* name : {"cloD00023.png", "cloD01158.png", "cloD02321.png"}) {
    const Scan s = ReadScan(dir + "/" + name, o);
    EXPECT_EQ(s.input_vertex_count, 640u * 480u);
    EXPECT_GT(s.size(), 200000u) << name;  // most pixels have a reading
    EXPECT_FALSE(s.has_colors()) << name;  // cloC*.png is not NAME.color.png: not registered
    double zmin = 1e9, zmax = 0;
    for (const Vec3f& p : s.points) {
      zmin = std::min<double>(zmin, p.z());
      zmax = std::max<double>(zmax, p.z());
    }
    EXPECT_GT(zmin, 0.3) << name;  // a table about a metre below a Kinect-like sensor
    EXPECT_LT(zmax, 3.0) << name;
  }
  // Without intrinsics: a clear error naming the file.
  try {
    ReadScan(dir + "/cloD01158.png");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("cloD01158.png"), std::string::npos);
  }
}

}  // namespace
}  // namespace ironkit
