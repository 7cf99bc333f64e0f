// Measured need (issue 25): `perceive paper10_00` took 0.67 s with its seven small images and
// 0.23 s without; nearly all the difference was loading OpenImageIO's module. OpenCV's
// imgcodecs is no lighter on Debian (it maps GDAL: 139 libraries, `ldd`), so the two formats
// of the common path are written with libpng and libtiff directly.
#include "io/image_write_light.h"

#include <png.h>
#include <tiffio.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/check.h"

namespace ironkit {
namespace {

std::string LowerExtension(const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool IsPng(const std::string& ext) { return ext == ".png"; }
bool IsTiff(const std::string& ext) { return ext == ".tif" || ext == ".tiff"; }

// BGR -> RGB into a new buffer: converting in place (cvtColor(img, img) on a Mat
// sharing the caller's pixels, as image_io.cc does) would swap the caller's channels too.
cv::Mat FileOrder(const cv::Mat& image) {
  cv::Mat out;
  if (image.channels() == 3) {
    cv::cvtColor(image, out, cv::COLOR_BGR2RGB);
  } else {
    out = image;
  }
  return out;
}

struct PngError {
  std::jmp_buf jump;
  char message[256] = "";
};

void OnPngError(png_structp png, png_const_charp message) {
  auto* error = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(error->message, sizeof error->message, "%s", message);
  std::longjmp(error->jump, 1);
}
void OnPngWarning(png_structp, png_const_charp) {}

void WritePng(const std::string& path, const cv::Mat& img) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throw FileError(path, "cannot open for writing");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(file, &std::fclose);
  PngError error;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, &OnPngError, &OnPngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw FileError(path, "cannot start the PNG writer (out of memory)");
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(img.rows));
  for (int r = 0; r < img.rows; ++r) rows[static_cast<std::size_t>(r)] = const_cast<png_bytep>(img.ptr(r));
  // No C++ object with a destructor is created between setjmp and the last libpng call.
  if (setjmp(error.jump)) {
    png_destroy_write_struct(&png, &info);
    throw FileError(path, std::string("PNG write failed: ") + error.message);
  }
  png_init_io(png, file);
  static constexpr int kColorType[] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                       PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.cols), static_cast<png_uint_32>(img.rows),
               img.depth() == CV_16U ? 16 : 8, kColorType[img.channels()], PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // zlib's fastest level and one fixed filter (issue 25): the same pixels; figures and label
  // images are mostly flat colour, where this cut the writer's time in eval (140 figures).
  png_set_compression_level(png, 1);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(png, info);
  if (img.depth() == CV_16U) png_set_swap(png);  // PNG stores 16-bit samples big-endian
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(file) != 0) throw FileError(path, "PNG write failed (disk full?)");
}

// libtiff reports through process-wide handlers: the message of the last error, per thread.
thread_local std::string tiff_error;
void OnTiffError(const char* module, const char* format, va_list args) {
  char text[512];
  std::vsnprintf(text, sizeof text, format, args);
  tiff_error = (module ? std::string(module) + ": " : std::string()) + text;
}
void OnTiffWarning(const char*, const char*, va_list) {}

void WriteTiff(const std::string& path, const cv::Mat& img) {
  TIFFSetErrorHandler(&OnTiffError);
  TIFFSetWarningHandler(&OnTiffWarning);
  tiff_error.clear();
  TIFF* tif = TIFFOpen(path.c_str(), "w");
  if (!tif) throw FileError(path, "cannot open for writing" + (tiff_error.empty() ? "" : ": " + tiff_error));
  const int channels = img.channels();
  const bool is_float = img.depth() == CV_32F;
  const int bits = img.depth() == CV_8U ? 8 : img.depth() == CV_16U ? 16 : 32;
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(img.cols));
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(img.rows));
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, static_cast<std::uint16_t>(channels));
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, static_cast<std::uint16_t>(bits));
  TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, is_float ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT);
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, channels >= 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_ADOBE_DEFLATE);  // OpenImageIO's default
  TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(tif, 0));
  bool ok = true;
  for (int r = 0; r < img.rows && ok; ++r) {
    ok = TIFFWriteScanline(tif, const_cast<uchar*>(img.ptr(r)), static_cast<std::uint32_t>(r), 0) == 1;
  }
  ok = TIFFWriteDirectory(tif) == 1 && ok;
  TIFFClose(tif);
  if (!ok) throw FileError(path, "TIFF write failed" + (tiff_error.empty() ? "" : ": " + tiff_error));
}

}  // namespace

bool LightWriterHandles(const std::string& path, const cv::Mat& image) {
  const std::string ext = LowerExtension(path);
  const int c = image.channels();
  // Four channels stay with OpenImageIO: it takes them as premultiplied alpha and divides
  // the colours by alpha when writing a PNG, which these writers would not reproduce.
  if (image.empty() || (c != 1 && c != 3)) return false;
  if (IsPng(ext)) return image.depth() == CV_8U || image.depth() == CV_16U;
  if (IsTiff(ext)) return image.depth() == CV_8U || image.depth() == CV_16U || image.depth() == CV_32F;
  return false;
}

void WriteImageLight(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw FileError(path, "refusing to write an empty image");
  if (!LightWriterHandles(path, image)) {
    throw FileError(path, "the PNG/TIFF writer does not handle this extension or image type");
  }
  const cv::Mat img = FileOrder(image);
  if (IsPng(LowerExtension(path))) {
    WritePng(path, img);
  } else {
    WriteTiff(path, img);
  }
}

}  // namespace ironkit
