// TIFF reading through libtiff with our own error handlers (tiff_read.h).
#include "io/tiff_read.h"

#include <tiffio.h>

#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "io/png_read.h"  // kMaxImagePixels

namespace ironkit {
namespace {

// LZW's largest expansion (a 12-bit code for a 4096-byte string), above deflate's ~1032:1 and
// PackBits' 128:1; a little slack for the header and tags of tiny files.
constexpr double kMaxExpansion = 2731.0;

struct TiffFile {
  TIFF* tif = nullptr;
  std::string message;  // the first error libtiff reported
  ~TiffFile() {
    if (tif) TIFFClose(tif);
  }
};

int OnTiffError(TIFF*, void* user, const char* module, const char* format, va_list args) {
  auto* f = static_cast<TiffFile*>(user);
  if (f->message.empty()) {
    char text[256];
    std::vsnprintf(text, sizeof text, format, args);
    f->message = (module ? std::string(module) + ": " : std::string()) + text;
  }
  return 1;  // handled: nothing goes to stderr
}
// Warnings (unknown tags, odd but readable fields) do not affect the pixels.
int OnTiffWarning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

std::string Why(const TiffFile& f) { return f.message.empty() ? std::string() : ": " + f.message; }

struct TiffLayout {
  std::uint32_t width = 0, height = 0;
  std::uint16_t samples = 1, bits = 1, format = SAMPLEFORMAT_UINT;
  std::string Name() const {
    const char* kind = format == SAMPLEFORMAT_IEEEFP ? "float" : format == SAMPLEFORMAT_INT ? "signed" : "unsigned";
    return std::to_string(samples) + " channel(s) of " + std::to_string(bits) + "-bit " + kind;
  }
};

// Opens `path` and reads its first directory, checking the claimed size against the ceiling and
// the file's size before anything is decoded.
TiffLayout OpenTiff(const std::string& path, TiffFile& f) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a directory, not an image");
  const auto file_size = std::filesystem::file_size(path, ec);
  if (ec) throw FileError(path, "cannot open (missing or unreadable): " + ec.message());
  TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(options, &OnTiffError, &f);
  TIFFOpenOptionsSetWarningHandlerExtR(options, &OnTiffWarning, &f);
  TIFFOpenOptionsSetMaxSingleMemAlloc(options, 512 << 20);  // a net below ours: 25e6 RGBA pixels = 100 MB
  f.tif = TIFFOpenExt(path.c_str(), "r", options);
  TIFFOpenOptionsFree(options);
  if (!f.tif) throw FileError(path, "not a readable TIFF file" + Why(f));
  TiffLayout l;
  if (!TIFFGetField(f.tif, TIFFTAG_IMAGEWIDTH, &l.width) || !TIFFGetField(f.tif, TIFFTAG_IMAGELENGTH, &l.height))
    throw FileError(path, "corrupt TIFF header: no image size" + Why(f));
  TIFFGetFieldDefaulted(f.tif, TIFFTAG_SAMPLESPERPIXEL, &l.samples);
  TIFFGetFieldDefaulted(f.tif, TIFFTAG_BITSPERSAMPLE, &l.bits);
  TIFFGetFieldDefaulted(f.tif, TIFFTAG_SAMPLEFORMAT, &l.format);
  const std::string claim = std::to_string(l.width) + "x" + std::to_string(l.height);
  const double pixels = static_cast<double>(l.width) * l.height;
  if (pixels <= 0 || pixels > kMaxImagePixels)
    throw FileError(path, "TIFF header claims " + claim + " pixels, " +
                              (pixels <= 0 ? std::string("an empty image") : "over the limit of 25e6 pixels") +
                              " (refused before decoding)");
  const double raw_bytes = pixels * l.samples * l.bits / 8.0;
  if (raw_bytes > kMaxExpansion * static_cast<double>(file_size) + 4096)
    throw FileError(path, "TIFF header claims " + claim + " pixels (" + std::to_string(static_cast<long long>(raw_bytes)) +
                              " bytes) but the file has only " + std::to_string(file_size) +
                              " bytes: truncated, or the header lies");
  return l;
}

// Every row of a strip or tiled one-channel image into `image` (allocated by the caller).
void DecodeOneChannel(const std::string& path, TiffFile& f, cv::Mat& image) {
  if (!TIFFIsTiled(f.tif)) {
    if (TIFFScanlineSize(f.tif) != static_cast<tmsize_t>(image.cols * image.elemSize()))
      throw FileError(path, "unsupported TIFF layout (scanline size)" + Why(f));
    for (int r = 0; r < image.rows; ++r)
      if (TIFFReadScanline(f.tif, image.ptr(r), static_cast<std::uint32_t>(r), 0) != 1)
        throw FileError(path, "cannot decode TIFF (truncated or corrupt) at row " + std::to_string(r) + Why(f));
    return;
  }
  std::uint32_t tw = 0, th = 0;
  TIFFGetField(f.tif, TIFFTAG_TILEWIDTH, &tw);
  TIFFGetField(f.tif, TIFFTAG_TILELENGTH, &th);
  if (tw == 0 || th == 0 || static_cast<double>(tw) * th > kMaxImagePixels)
    throw FileError(path, "corrupt TIFF tile size " + std::to_string(tw) + "x" + std::to_string(th));
  cv::Mat tile(static_cast<int>(th), static_cast<int>(tw), image.type());
  for (int y = 0; y < image.rows; y += static_cast<int>(th))
    for (int x = 0; x < image.cols; x += static_cast<int>(tw)) {
      if (TIFFReadTile(f.tif, tile.data, static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), 0, 0) < 0)
        throw FileError(path, "cannot decode TIFF tile at " + std::to_string(x) + "," + std::to_string(y) + Why(f));
      const cv::Rect part(x, y, std::min<int>(tw, image.cols - x), std::min<int>(th, image.rows - y));
      tile(cv::Rect(0, 0, part.width, part.height)).copyTo(image(part));
    }
}

}  // namespace

cv::Mat ReadTiff(const std::string& path, bool color) {
  TiffFile f;
  const TiffLayout l = OpenTiff(path, f);
  std::uint16_t photometric = 0;
  TIFFGetFieldDefaulted(f.tif, TIFFTAG_PHOTOMETRIC, &photometric);
  if (l.samples == 1 && (l.bits == 8 || l.bits == 16) && l.format == SAMPLEFORMAT_UINT &&
      photometric == PHOTOMETRIC_MINISBLACK) {
    // Grey read directly: libtiff 4.5's RGBA reader gets the edge tiles of tiled 16-bit grey
    // images wrong (measured: 170 of 1961 pixels of a 53x37 image in 16x16 tiles).
    cv::Mat grey(static_cast<int>(l.height), static_cast<int>(l.width), l.bits == 8 ? CV_8UC1 : CV_16UC1);
    DecodeOneChannel(path, f, grey);
    if (l.bits == 16) {  // the high byte, as the PNG reader's png_set_strip_16
      cv::Mat high(grey.size(), CV_8UC1);
      for (int r = 0; r < grey.rows; ++r)
        for (int x = 0; x < grey.cols; ++x) high.at<std::uint8_t>(r, x) = grey.at<std::uint16_t>(r, x) >> 8;
      grey = high;
    }
    if (!color) return grey;
    cv::Mat bgr;
    cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }
  cv::Mat rgba(static_cast<int>(l.height), static_cast<int>(l.width), CV_8UC4);
  // libtiff's RGBA reader: any photometric, bit depth up to 16, strips or tiles; packed as
  // R, G, B, A bytes in memory order (TIFFGetR.. on a little-endian uint32 = bytes 0..3).
  if (!TIFFReadRGBAImageOriented(f.tif, l.width, l.height, reinterpret_cast<std::uint32_t*>(rgba.data),
                                 ORIENTATION_TOPLEFT, /*stop_on_error=*/1))
    throw FileError(path, "cannot decode TIFF (" + l.Name() + ")" + Why(f));
  if (color) {
    cv::Mat bgr(rgba.rows, rgba.cols, CV_8UC3);
    const int from_to[] = {0, 2, 1, 1, 2, 0};
    cv::mixChannels(&rgba, 1, &bgr, 1, from_to, 3);
    return bgr;
  }
  cv::Mat first;
  cv::extractChannel(rgba, first, 0);
  return first;
}

std::vector<std::uint16_t> ReadTiffU16(const std::string& path, int& width, int& height) {
  TiffFile f;
  const TiffLayout l = OpenTiff(path, f);
  if (l.samples != 1 || l.bits != 16 || l.format != SAMPLEFORMAT_UINT)
    throw FileError(path, "depth image must be 16-bit unsigned with one channel, got " + l.Name());
  cv::Mat image(static_cast<int>(l.height), static_cast<int>(l.width), CV_16UC1);
  DecodeOneChannel(path, f, image);
  width = image.cols;
  height = image.rows;
  return std::vector<std::uint16_t>(image.ptr<std::uint16_t>(0), image.ptr<std::uint16_t>(0) + image.total());
}

}  // namespace ironkit
