#include "io/image_io.h"

#include <OpenImageIO/imageio.h>

#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <memory>

#include "core/check.h"

namespace ironkit {

namespace {

// The header's size and channels are checked before a pixel is allocated (issue 27). (PNG and
// TIFF files are read by io_module_loader.cc through png_read.h / tiff_read.h and do not come here.)
constexpr double kMaxImagePixels = 25e6;  // as png_read.h and the top-view grid
std::unique_ptr<OIIO::ImageInput> OpenChecked(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a directory, not an image");
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw FileError(path, "cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || static_cast<double>(spec.width) * spec.height > kMaxImagePixels)
    throw FileError(path, "image header claims " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                              " pixels, over the limit of 25e6 pixels (refused before decoding)");
  if (spec.nchannels < 1 || spec.nchannels > 4)
    throw FileError(path, "unsupported image with " + std::to_string(spec.nchannels) + " channels");
  return in;
}

}  // namespace

void WriteImage(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw FileError(path, "refusing to write an empty image");
  cv::Mat img = image;
  if (!img.isContinuous()) img = img.clone();
  OIIO::TypeDesc type;
  switch (img.depth()) {
    case CV_8U: type = OIIO::TypeDesc::UINT8; break;
    case CV_16U: type = OIIO::TypeDesc::UINT16; break;
    case CV_32F: type = OIIO::TypeDesc::FLOAT; break;
    default: throw FileError(path, "unsupported image depth for writing");
  }
  if (img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
  if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2RGBA);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw FileError(path, "no image writer for this extension: " + OIIO::geterror());
  OIIO::ImageSpec spec(img.cols, img.rows, img.channels(), type);
  if (!out->open(path, spec)) throw FileError(path, "cannot open for writing: " + out->geterror());
  if (!out->write_image(type, img.data)) throw FileError(path, "write failed: " + out->geterror());
  out->close();
}

cv::Mat ReadImage(const std::string& path, bool color) {
  auto in = OpenChecked(path);
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, pixels.data()))
    throw FileError(path, "cannot decode image: " + in->geterror());
  in->close();
  cv::Mat all(spec.height, spec.width, CV_8UC(spec.nchannels), pixels.data());
  if (!color) {
    cv::Mat first;
    cv::extractChannel(all, first, 0);
    return first;
  }
  cv::Mat bgr;
  if (spec.nchannels >= 3) {
    std::vector<cv::Mat> ch;
    cv::split(all, ch);
    cv::merge(std::vector<cv::Mat>{ch[2], ch[1], ch[0]}, bgr);
  } else {
    cv::Mat grey;
    cv::extractChannel(all, grey, 0);  // grey or grey+alpha
    cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  }
  return bgr;
}

std::vector<std::uint16_t> ReadImageU16(const std::string& path, int& width, int& height) {
  auto in = OpenChecked(path);
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels != 1 || spec.format != OIIO::TypeDesc::UINT16)
    throw FileError(path, "depth image must be 16-bit unsigned with one channel, got " +
                              std::to_string(spec.nchannels) + " channel(s) of " + spec.format.c_str());
  width = spec.width;
  height = spec.height;
  std::vector<std::uint16_t> depth(static_cast<std::size_t>(width) * height);
  if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::UINT16, depth.data()))
    throw FileError(path, "cannot decode depth image: " + in->geterror());
  in->close();
  return depth;
}


}  // namespace ironkit
