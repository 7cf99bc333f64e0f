// The light PNG/TIFF writers (image_write_light.h) against OpenImageIO: the same pixels,
// channel counts and sample types when read back through OpenImageIO, for each type the
// pipeline writes; errors name the file.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cstring>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include "core/check.h"
#include "io/image_write_light.h"

namespace ironkit {
namespace {

namespace fs = std::filesystem;

struct Pixels {
  int width = 0, height = 0, channels = 0;
  OIIO::TypeDesc format;
  std::vector<unsigned char> bytes;
};

Pixels ReadBack(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  EXPECT_TRUE(in) << path << ": " << OIIO::geterror();
  Pixels p;
  if (!in) return p;
  const OIIO::ImageSpec& spec = in->spec();
  p.width = spec.width;
  p.height = spec.height;
  p.channels = spec.nchannels;
  p.format = spec.format;
  p.bytes.resize(spec.image_bytes());
  EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, spec.format, p.bytes.data())) << in->geterror();
  return p;
}

// OpenImageIO's own writer, as src/io/image_io.cc calls it.
void WriteWithOiio(const std::string& path, const cv::Mat& image) {
  cv::Mat img = image.clone();
  if (img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
  if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2RGBA);
  const OIIO::TypeDesc type = img.depth() == CV_8U    ? OIIO::TypeDesc::UINT8
                              : img.depth() == CV_16U ? OIIO::TypeDesc::UINT16
                                                      : OIIO::TypeDesc::FLOAT;
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path, OIIO::ImageSpec(img.cols, img.rows, img.channels(), type)));
  ASSERT_TRUE(out->write_image(type, img.data));
  out->close();
}

cv::Mat RandomImage(int type, std::uint64_t seed) {
  cv::Mat m(37, 53, type);  // odd sizes: no row padding hides a stride bug
  cv::RNG rng(seed);
  if (CV_MAT_DEPTH(type) == CV_32F) {
    rng.fill(m, cv::RNG::NORMAL, 0.0, 1.0);
    m.at<float>(3, 4) = std::numeric_limits<float>::quiet_NaN();  // NaN pixels are kept
  } else {
    rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_8U ? 256 : 65536);
  }
  return m;
}

std::string Dir() {
  // ctest runs in the build tree (build/tests): the files stay there.
  const fs::path dir = fs::current_path() / ("io_image_write_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir.string();
}

TEST(WriteImageLight, SamePixelsAndTypesAsOpenImageIo) {
  struct Case {
    const char* ext;
    int type;
  };
  const Case cases[] = {{".png", CV_8UC1},  {".png", CV_8UC3},
                        {".png", CV_16UC1}, {".tif", CV_32FC1},  {".tif", CV_8UC1},
                        {".tif", CV_8UC3},  {".tiff", CV_16UC1}, {".TIF", CV_32FC1}};
  int k = 0;
  for (const Case& c : cases) {
    const cv::Mat image = RandomImage(c.type, 100 + k);
    const std::string light = Dir() + "/light" + std::to_string(k) + c.ext;
    const std::string oiio = Dir() + "/oiio" + std::to_string(k) + c.ext;
    ++k;
    ASSERT_TRUE(LightWriterHandles(light, image)) << light;
    const cv::Mat before = image.clone();
    WriteImageLight(light, image);
    // The caller's pixels are left alone (BGR -> RGB happens in a copy).
    EXPECT_EQ(0, cv::norm(before, image, cv::NORM_INF) > 0 ? 1 : 0) << light;
    WriteWithOiio(oiio, image);
    const Pixels a = ReadBack(light), b = ReadBack(oiio);
    EXPECT_EQ(a.width, image.cols) << light;
    EXPECT_EQ(a.height, image.rows) << light;
    EXPECT_EQ(a.channels, b.channels) << light;
    EXPECT_EQ(a.format, b.format) << light << ": " << a.format.c_str() << " vs " << b.format.c_str();
    ASSERT_EQ(a.bytes.size(), b.bytes.size()) << light;
    EXPECT_EQ(0, std::memcmp(a.bytes.data(), b.bytes.data(), a.bytes.size())) << light;
  }
}

TEST(WriteImageLight, LeavesOtherFormatsToOpenImageIo) {
  EXPECT_FALSE(LightWriterHandles("a.jpg", cv::Mat(4, 4, CV_8UC3)));
  EXPECT_FALSE(LightWriterHandles("a.exr", cv::Mat(4, 4, CV_32FC1)));
  EXPECT_FALSE(LightWriterHandles("a.png", cv::Mat(4, 4, CV_32FC1)));  // PNG has no float
  EXPECT_FALSE(LightWriterHandles("a.png", cv::Mat(4, 4, CV_8UC2)));
  EXPECT_FALSE(LightWriterHandles("a.png", cv::Mat(4, 4, CV_8UC4)));  // OpenImageIO's alpha
  EXPECT_FALSE(LightWriterHandles("dir.png/a", cv::Mat(4, 4, CV_8UC1)));
  EXPECT_TRUE(LightWriterHandles("A.PNG", cv::Mat(4, 4, CV_8UC1)));
}

TEST(WriteImageLight, UnwritablePathIsAFileErrorNamingIt) {
  const cv::Mat image(4, 4, CV_8UC1, cv::Scalar(7));
  for (const char* name : {"/nonexistent-dir/a.png", "/nonexistent-dir/a.tif"}) {
    try {
      WriteImageLight(name, image);
      FAIL() << "no throw for " << name;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(WriteImageLight(Dir() + "/empty.png", cv::Mat()), FileError);
}

}  // namespace
}  // namespace ironkit
