#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/check.h"
#include "io/image_io.h"
#include "io/scan_io.h"

namespace ironkit {
namespace {

namespace fs = std::filesystem;

class ScanIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ironkit_io_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void Write(const std::string& name, const std::string& content) const {
    std::ofstream(Path(name), std::ios::binary) << content;
  }
  // Expects a FileError whose one-line message names the file and contains `what`.
  void ExpectFileError(const std::string& name, const std::string& what) const {
    try {
      ReadScan(Path(name));
      FAIL() << "expected an error for " << name;
    } catch (const FileError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(Path(name)), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
  fs::path dir_;
};

PlyMesh SampleMesh() {
  PlyMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0.5f}};
  m.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
  m.properties = {{"label", PlyProperty::Type::kUChar, {0, 1, 7}},
                  {"scalar_wrinkle", PlyProperty::Type::kFloat, {0.25, -1.5, 3.0}},
                  {"index", PlyProperty::Type::kInt, {10, -20, 30}}};
  m.faces = {{0, 1, 2}};
  return m;
}

TEST_F(ScanIo, PlyRoundTripBinaryAndAscii) {
  for (bool binary : {true, false}) {
    const std::string file = Path(binary ? "b.ply" : "a.ply");
    WritePly(file, SampleMesh(), binary);
    const Scan s = ReadScan(file);
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s.input_vertex_count, 3u);
    EXPECT_FLOAT_EQ(s.points[2].z(), 0.5f);
    ASSERT_EQ(s.colors.size(), 3u);
    EXPECT_EQ(s.colors[1][1], 255);
    ASSERT_NE(s.property("label"), nullptr);
    EXPECT_EQ((*s.property("label"))[2], 7.0);  // uchar label read by name, not zeroed
    EXPECT_DOUBLE_EQ((*s.property("scalar_wrinkle"))[1], -1.5);
    EXPECT_DOUBLE_EQ((*s.property("index"))[1], -20);
    ASSERT_EQ(s.faces.size(), 1u);
    EXPECT_EQ(s.faces[0][2], 2u);
  }
}

TEST_F(ScanIo, NonFiniteVerticesAreDroppedAndCounted) {
  Write("nan.ply",
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "property uchar label\nend_header\n0 0 0 1\nnan 0 0 1\n1 inf 0 0\n2 2 2 0\n");
  const Scan s = ReadScan(Path("nan.ply"));
  EXPECT_EQ(s.size(), 2u);
  EXPECT_EQ(s.dropped_nonfinite, 2u);
  EXPECT_EQ(s.input_index, (std::vector<std::uint32_t>{0, 3}));
  EXPECT_EQ(s.property("label")->size(), 4u);  // per input vertex
}

TEST_F(ScanIo, KinfuTriangleSoupLoads) {
  // PCL's kinfu writes triangle soups: every face has its own three vertices.
  std::string ply = "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
                    "0 0 0\n1 0 0\n0 1 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 3 4 5\n";
  Write("soup.ply", ply);
  const Scan s = ReadScan(Path("soup.ply"));
  EXPECT_EQ(s.size(), 6u);
  EXPECT_EQ(s.faces.size(), 2u);
}

TEST_F(ScanIo, BadInputsGiveOneLineErrorsNamingTheFile) {
  ExpectFileError("missing.ply", "no such file");
  Write("empty.ply", "");
  ExpectFileError("empty.ply", "empty file");
  Write("notply.ply", "hello\n");
  ExpectFileError("notply.ply", "not a PLY");
  Write("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
  ExpectFileError("noend.ply", "end_header");
  Write("zero.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  ExpectFileError("zero.ply", "0 vertices");
  Write("noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n");
  ExpectFileError("noxyz.ply", "x, y or z");
  Write("short.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 1\n");
  ExpectFileError("short.ply", "truncated");
  Write("garbage.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 zz 0\n");
  ExpectFileError("garbage.ply", "malformed");
  WritePly(Path("full.ply"), SampleMesh(), true);
  std::ifstream in(Path("full.ply"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Write("cut.ply", bytes.substr(0, bytes.size() - 20));
  ExpectFileError("cut.ply", "truncated");
  Write("allnan.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\nnan 0 0\n0 nan 0\n");
  ExpectFileError("allnan.ply", "no finite point");
  Write("cloud.xyz", "0 0 0\n");
  ExpectFileError("cloud.xyz", "unsupported extension");
  Write("bad.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary\n\x01\x02");
  ExpectFileError("bad.pcd", "PCD");
  Write("empty.pcd", "");
  ExpectFileError("empty.pcd", "empty file");
}

TEST_F(ScanIo, AsciiPcdWithLabelsAndNaN) {
  Write("a.pcd",
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
        "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 0 5\nnan nan nan 0\n1 2 3 9\n");
  const Scan s = ReadScan(Path("a.pcd"));
  EXPECT_EQ(s.size(), 2u);
  EXPECT_EQ(s.dropped_nonfinite, 1u);
  EXPECT_EQ((*s.property("label"))[2], 9.0);
  EXPECT_FLOAT_EQ(s.points[1].y(), 2.0f);
}

TEST_F(ScanIo, RealCompressedOrganisedPcdLoads) {
  const std::string file = std::string(IRONKIT_SHARED_DIR) + "/data/real/table_scene_mug_stereo_textured.pcd";
  if (!fs::exists(file)) GTEST_SKIP() << "shared data not present";
  const Scan s = ReadScan(file);
  EXPECT_EQ(s.input_vertex_count, 640u * 480u);
  EXPECT_GT(s.dropped_nonfinite, 0u);
  EXPECT_EQ(s.size() + s.dropped_nonfinite, s.input_vertex_count);
  EXPECT_EQ(s.colors.size(), s.size());
  for (const Vec3f& p : s.points) ASSERT_TRUE(p.allFinite());
}

TEST_F(ScanIo, ImageRoundTrip) {
  cv::Mat mask = cv::Mat::zeros(20, 30, CV_8U);
  mask(cv::Rect(5, 5, 10, 4)).setTo(255);
  WriteImage(Path("m.png"), mask);
  const cv::Mat back = ReadImage(Path("m.png"));
  EXPECT_EQ(cv::countNonZero(back != mask), 0);
  cv::Mat f(4, 4, CV_32F, cv::Scalar(0.25f));
  EXPECT_NO_THROW(WriteImage(Path("f.tif"), f));
  EXPECT_THROW(WriteImage(Path("x.unknownext"), f), FileError);
}

}  // namespace
}  // namespace ironkit
