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

std::string Header(const std::string& count, const std::string& format = "binary_little_endian",
                   const std::string& extra = "") {
  return "ply\nformat " + format + " 1.0\nelement vertex " + count +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar label\n" + extra + "end_header\n";
}

std::string Records(int n) {
  std::string body;
  for (int i = 0; i < n; ++i) {
    const float v[3] = {0.01f * i, 0.02f * i, 1.0f};
    body.append(reinterpret_cast<const char*>(v), 12);
    body.push_back(static_cast<char>(i % 3));
  }
  return body;
}

TEST_F(ScanIo, PlyHeaderCountsAreStrictAndCheckedAgainstTheBytes) {
  Write("ok.ply", Header("10") + Records(10));
  EXPECT_EQ(ReadScan(Path("ok.ply")).size(), 10u);
  // A count larger than the bytes present fails before allocating (no bad_alloc, no GBs).
  Write("huge.ply", Header("2147483648") + Records(10));
  ExpectFileError("huge.ply", "truncated");
  Write("plus1.ply", Header("11") + Records(10));
  ExpectFileError("plus1.ply", "truncated");
  // Fewer vertices in the header than in the body: trailing data is an error.
  Write("minus1.ply", Header("9") + Records(10));
  ExpectFileError("minus1.ply", "trailing data");
  Write("half.ply", Header("5") + Records(10));
  ExpectFileError("half.ply", "trailing data");
  for (const std::string bad : {"1e3", "2000abc", "-1", "0x10", "18446744073709551617", " "}) {
    Write("bad.ply", Header(bad) + Records(10));
    ExpectFileError("bad.ply", "header line 3");
  }
  // Lists: a length larger than the bytes left fails before allocating.
  std::string faces = Header("10", "binary_little_endian", "element face 1\nproperty list uint int vertex_indices\n") +
                      Records(10);
  const std::uint32_t huge = 0xFFFFFFFFu;
  faces.append(reinterpret_cast<const char*>(&huge), 4);
  Write("faces.ply", faces);
  ExpectFileError("faces.ply", "list 'vertex_indices'");
  Write("neg.ply", Header("10", "binary_little_endian", "element face 1\nproperty list char int vertex_indices\n") +
                       Records(10) + std::string(1, '\xff'));
  ExpectFileError("neg.ply", "negative list length");
  Write("junk.ply", Header("10", "binary_little_endian", "element junk 9000000000000000000\nproperty uchar a\n") + Records(10));
  ExpectFileError("junk.ply", "header line");
}

TEST_F(ScanIo, PlyDuplicatePropertiesAndElementsAreErrors) {
  Write("dup.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                   "property uchar label\nproperty uchar label\nend_header\n0 0 0 1 2\n");
  ExpectFileError("dup.ply", "property 'label' appears twice");
  Write("two.ply", Header("10", "binary_little_endian", "element vertex 2\nproperty float x\n") + Records(10));
  ExpectFileError("two.ply", "a second 'vertex' element");
  // Raw bytes in a header line are shown escaped, on one line.
  Write("bytes.ply", Header("10", "binary_little_endian", "\xff\x01\n") + Records(10));
  ExpectFileError("bytes.ply", "\\xff\\x01");
}

TEST_F(ScanIo, PlyAsciiRowsAreCounted) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  Write("ok.ply", head + "0 0 0\r\n1 1 1\n\n2 2 2\n\n");
  EXPECT_EQ(ReadScan(Path("ok.ply")).size(), 3u);
  Write("extra_row.ply", head + "0 0 0\n1 1 1\n2 2 2\n3 3 3\n");
  ExpectFileError("extra_row.ply", "trailing data");
  Write("long_row.ply", head + "0 0 0 7\n1 1 1\n2 2 2\n");
  ExpectFileError("long_row.ply", "more values");
  Write("one_line.ply", head + "0 0 0 1 1 1 2 2 2\n");
  ExpectFileError("one_line.ply", "more values");
}

TEST_F(ScanIo, AbsurdCoordinatesAreDroppedAndCounted) {
  Write("far.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                   "end_header\n0 0 0\n3e38 0 0\n0 -2e6 1\n");
  const Scan s = ReadScan(Path("far.ply"));
  EXPECT_EQ(s.size(), 1u);
  EXPECT_EQ(s.dropped_nonfinite, 2u);
}

TEST_F(ScanIo, DirectoriesAndDevicesAreNamedErrors) {
  fs::create_directories(dir_ / "d.ply");
  ExpectFileError("d.ply", "is a directory");
  fs::create_directories(dir_ / "d.pcd");
  ExpectFileError("d.pcd", "is a directory");
  try {
    ReadPcd("/dev/zero");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
}

// PCD helpers: a 4-field cloud (x y z rgb) in each DATA encoding.
std::string PcdHeader(const std::string& fields, const std::string& data, int n, const std::string& type = "F F F U") {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE 4 4 4 4\nTYPE " + type + "\nCOUNT 1 1 1 1\nWIDTH " +
         std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA " + data + "\n";
}

// LZF stream of literal runs only (valid LZF; what PCL's decompressor and ours read).
std::string LzfLiterals(const std::string& data) {
  std::string out;
  for (std::size_t k = 0; k < data.size(); k += 32) {
    const std::size_t len = std::min<std::size_t>(32, data.size() - k);
    out.push_back(static_cast<char>(len - 1));
    out.append(data, k, len);
  }
  return out;
}

TEST_F(ScanIo, PcdBinaryCompressedInAnyFieldOrder) {
  const int n = 40;
  // Field-major payload: each field's n values in FIELDS order (here rgb first).
  std::string soa;
  for (int f : {3, 0, 1, 2})
    for (int i = 0; i < n; ++i) {
      if (f == 3) {
        const std::uint32_t rgb = 0x102030u + static_cast<std::uint32_t>(i);
        soa.append(reinterpret_cast<const char*>(&rgb), 4);
      } else {
        const float v = f == 0 ? 0.1f * i : f == 1 ? -0.2f * i : 2.0f;
        soa.append(reinterpret_cast<const char*>(&v), 4);
      }
    }
  const std::string payload = LzfLiterals(soa);
  const auto sizes = [](std::uint32_t c, std::uint32_t u) {
    return std::string(reinterpret_cast<const char*>(&c), 4) + std::string(reinterpret_cast<const char*>(&u), 4);
  };
  const std::string head = PcdHeader("rgb x y z", "binary_compressed", n, "U F F F");
  Write("c.pcd", head + sizes(static_cast<std::uint32_t>(payload.size()), static_cast<std::uint32_t>(soa.size())) + payload);
  const Scan s = ReadScan(Path("c.pcd"));
  ASSERT_EQ(s.size(), static_cast<std::size_t>(n));
  EXPECT_FLOAT_EQ(s.points[7].x(), 0.7f);
  EXPECT_FLOAT_EQ(s.points[7].y(), -1.4f);
  EXPECT_FLOAT_EQ(s.points[7].z(), 2.0f);
  EXPECT_EQ(s.colors[7][2], 0x37);
  // Sizes that disagree with WIDTH x HEIGHT x point size, a cut payload, a bad back-reference.
  Write("usize0.pcd", head + sizes(static_cast<std::uint32_t>(payload.size()), 0) + payload);
  ExpectFileError("usize0.pcd", "uncompressed size 0");
  Write("usize_huge.pcd", head + sizes(static_cast<std::uint32_t>(payload.size()), 0xFFFFFFF0u) + payload);
  ExpectFileError("usize_huge.pcd", "disagrees");
  Write("cut.pcd", head + sizes(static_cast<std::uint32_t>(payload.size()), static_cast<std::uint32_t>(soa.size())) +
                       payload.substr(0, payload.size() - 3));
  ExpectFileError("cut.pcd", "compressed size");
  Write("backref.pcd", head + sizes(3, static_cast<std::uint32_t>(soa.size())) + "\xe0\xff\xff" + payload);
  ExpectFileError("backref.pcd", "corrupt");
  // PCL's zero padding after the payload is read; anything else there is an error.
  Write("padded.pcd", head + sizes(static_cast<std::uint32_t>(payload.size()), static_cast<std::uint32_t>(soa.size())) +
                          payload + std::string(4000, '\0'));
  EXPECT_EQ(ReadScan(Path("padded.pcd")).size(), static_cast<std::size_t>(n));
  Write("junk.pcd", head + sizes(static_cast<std::uint32_t>(payload.size()), static_cast<std::uint32_t>(soa.size())) +
                        payload + std::string(10, '\0') + "junk");
  ExpectFileError("junk.pcd", "data after the compressed payload");
  // A header that agrees with a 4 GB uncompressed size over a 100-byte payload: the stream is
  // decoded without writing first, so nothing near 4 GB is allocated (checked by the corpus).
  const std::uint32_t lie_n = 0xFFFFFFF0u / 16;
  Write("lie.pcd", PcdHeader("rgb x y z", "binary_compressed", static_cast<int>(lie_n), "U F F F") +
                       sizes(100, lie_n * 16) + "\x1f" + std::string(99, '\0'));
  ExpectFileError("lie.pcd", "corrupt");
}

TEST_F(ScanIo, PcdSizesAreCheckedBeforeAllocating) {
  const std::string head_big = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                               "WIDTH 2147483648\nHEIGHT 1\nPOINTS 2147483648\nDATA binary\n";
  Write("big.pcd", head_big + std::string(120, '\0'));
  ExpectFileError("big.pcd", "truncated");
  Write("trailing.pcd", PcdHeader("x y z rgb", "binary", 2) + std::string(32 + 5, '\0'));
  ExpectFileError("trailing.pcd", "trailing data");
  Write("short_row.pcd", PcdHeader("x y z rgb", "ascii", 2) + "10 10 10 1\n11 11 11\n");
  ExpectFileError("short_row.pcd", "has 3 values");
  Write("points.pcd", PcdHeader("x y z rgb", "ascii", 2).replace(PcdHeader("x y z rgb", "ascii", 2).find("POINTS 2"), 8, "POINTS 1") +
                          "0 0 0 1\n1 1 1 1\n");
  ExpectFileError("points.pcd", "disagrees");
  for (const std::string junk : {"#", "VERSION 0.7", "# .PC", "ply\nformat ascii 1.0\n"}) {
    Write("junk.pcd", junk);
    ExpectFileError("junk.pcd", "PCD");
  }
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
