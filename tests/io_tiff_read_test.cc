// TIFF reading through libtiff (tiff_read.h, issue 27): the pixels OpenImageIO wrote (strips,
// tiles, LZW and deflate) come back exactly; 16-bit grey read as an 8-bit image keeps the high
// byte (as the PNG reader's strip_16); a cut or lying file is one FileError naming it.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <string>
#include <unistd.h>

#include "core/check.h"
#include "io/tiff_read.h"

namespace ironkit {
namespace {

namespace fs = std::filesystem;

std::string Dir() {
  const fs::path dir = fs::temp_directory_path() / ("ironkit_tiff_read_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir.string();
}

// OpenImageIO's writer with a layout: tile size (0 = strips) and compression.
void WriteOiio(const std::string& path, const cv::Mat& image, int tile, const char* compression) {
  cv::Mat img = image.clone();
  if (img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
  const OIIO::TypeDesc type = img.depth() == CV_8U ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
  OIIO::ImageSpec spec(img.cols, img.rows, img.channels(), type);
  if (tile > 0) spec.tile_width = spec.tile_height = tile;
  spec.attribute("compression", compression);
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(type, img.data)) << out->geterror();
  out->close();
}

cv::Mat Random(int type, int seed) {
  cv::Mat m(37, 53, type);  // odd sizes, not a multiple of the tile size
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_8U ? 256 : 65536);
  return m;
}

double MaxDiff(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return 1e9;
  return cv::norm(a, b, cv::NORM_INF);
}

TEST(ReadTiff, ThePixelsOpenImageIoWroteInEveryLayout) {
  int k = 0;
  for (int tile : {0, 16}) {
    for (const char* compression : {"none", "lzw", "zip"}) {
      const std::string tag = std::to_string(tile) + compression;
      const cv::Mat depth = Random(CV_16UC1, k++);
      const std::string d = Dir() + "/d" + tag + ".tif";
      WriteOiio(d, depth, tile, compression);
      int w = 0, h = 0;
      const std::vector<std::uint16_t> v = ReadTiffU16(d, w, h);
      ASSERT_EQ(w, depth.cols) << d;
      ASSERT_EQ(h, depth.rows) << d;
      EXPECT_EQ(MaxDiff(cv::Mat(h, w, CV_16UC1, const_cast<std::uint16_t*>(v.data())), depth), 0) << d;
      cv::Mat high(depth.size(), CV_8UC1);  // the high byte (libtiff's 16 -> 8 bit map)
      for (int r = 0; r < depth.rows; ++r)
        for (int x = 0; x < depth.cols; ++x) high.at<std::uint8_t>(r, x) = depth.at<std::uint16_t>(r, x) >> 8;
      EXPECT_EQ(MaxDiff(ReadTiff(d, false), high), 0) << d;

      const cv::Mat grey = Random(CV_8UC1, k++), bgr = Random(CV_8UC3, k++);
      const std::string g = Dir() + "/g" + tag + ".tif", c = Dir() + "/c" + tag + ".tiff";
      WriteOiio(g, grey, tile, compression);
      WriteOiio(c, bgr, tile, compression);
      EXPECT_EQ(MaxDiff(ReadTiff(g, false), grey), 0) << g;
      cv::Mat grey_bgr;
      cv::cvtColor(grey, grey_bgr, cv::COLOR_GRAY2BGR);
      EXPECT_EQ(MaxDiff(ReadTiff(g, true), grey_bgr), 0) << g;
      EXPECT_EQ(MaxDiff(ReadTiff(c, true), bgr), 0) << c;
      std::vector<cv::Mat> ch;
      cv::split(bgr, ch);
      EXPECT_EQ(MaxDiff(ReadTiff(c, false), ch[2]), 0) << c << ": the first channel (red)";
    }
  }
}

void ExpectFileError(const std::string& path, const std::string& words) {
  try {
    int w = 0, h = 0;
    ReadTiffU16(path, w, h);
    FAIL() << "no throw for " << path;
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(ReadTiff, CutLyingOrWrongFilesAreOneFileErrorNamingThem) {
  const std::string d = Dir() + "/whole.tif";
  WriteOiio(d, Random(CV_16UC1, 7), 0, "none");
  std::ifstream in(d, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = Dir() + "/cut.tif";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  ExpectFileError(cut, "TIFF");
  const std::string grey8 = Dir() + "/grey8.tif";
  WriteOiio(grey8, Random(CV_8UC1, 8), 0, "none");
  ExpectFileError(grey8, "16-bit unsigned with one channel");
  fs::create_directories(Dir() + "/dir.tif");
  ExpectFileError(Dir() + "/dir.tif", "is a directory");
  ExpectFileError(Dir() + "/missing.tif", "cannot open");
}

}  // namespace
}  // namespace ironkit
