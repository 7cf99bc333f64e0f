// PNG reading through libpng with our own error handlers (png_read.h). libpng reports errors by
// longjmp; the functions that call libpng after a setjmp hold only plain data (no destructors are
// skipped), and every C++ allocation happens between them.
#include "io/png_read.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <filesystem>

#include "core/check.h"

namespace ironkit {
namespace {

// Deflate's largest expansion is ~1032:1 (258-byte matches in 2-bit codes); a little slack for
// the row filter bytes of tiny images.
constexpr double kMaxInflateRatio = 1032.0;

struct PngFile {
  std::FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  char message[256] = {};
  ~PngFile() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    if (file) std::fclose(file);
  }
};

void OnPngError(png_structp png, png_const_charp message) {
  auto* f = static_cast<PngFile*>(png_get_error_ptr(png));
  std::snprintf(f->message, sizeof f->message, "%s", message ? message : "unknown libpng error");
  longjmp(png_jmpbuf(png), 1);
}

// Warnings (bad ancillary chunks, an sRGB profile libpng dislikes) do not affect the pixels.
void OnPngWarning(png_structp, png_const_charp) {}

// Opens the file and reads up to the header; transforms are set by the caller afterwards.
// Returns false with f.message set on a libpng error.
bool ReadPngInfo(PngFile& f) {
  if (setjmp(png_jmpbuf(f.png))) return false;
  png_init_io(f.png, f.file);
  png_read_info(f.png, f.info);
  return true;
}

bool UpdatePngInfo(PngFile& f) {
  if (setjmp(png_jmpbuf(f.png))) return false;
  png_read_update_info(f.png, f.info);
  return true;
}

bool ReadPngRows(PngFile& f, png_bytepp rows) {
  if (setjmp(png_jmpbuf(f.png))) return false;
  png_read_image(f.png, rows);
  return true;
}

// Opens `path` and reads its header, checking the claimed size against the ceiling and the
// file's size. Returns width, height, bit depth and colour type of the file as stored.
void OpenPng(const std::string& path, PngFile& f, png_uint_32& width, png_uint_32& height, int& bit_depth, int& color_type) {
  int w = 0, h = 0;
  ReadPngHeaderSize(path, w, h);  // signature, IHDR, directory: one clear message each
  std::error_code ec;
  const auto file_size = std::filesystem::file_size(path, ec);
  if (ec) throw FileError(path, "cannot read its size: " + ec.message());
  f.file = std::fopen(path.c_str(), "rb");
  if (!f.file) throw FileError(path, "cannot open (missing or unreadable)");
  f.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &f, &OnPngError, &OnPngWarning);
  if (f.png) f.info = png_create_info_struct(f.png);
  if (!f.png || !f.info) throw FileError(path, "libpng could not start");
  // libpng's own limits above ours so that ours give the message.
  png_set_user_limits(f.png, 0x7fffffff, 0x7fffffff);
  if (!ReadPngInfo(f)) throw FileError(path, std::string("corrupt PNG header: ") + f.message);
  int interlace = 0;
  png_get_IHDR(f.png, f.info, &width, &height, &bit_depth, &color_type, &interlace, nullptr, nullptr);
  const double pixels = static_cast<double>(width) * height;
  if (pixels > kMaxImagePixels)
    throw FileError(path, "PNG header claims " + std::to_string(width) + "x" + std::to_string(height) +
                              " pixels, over the limit of 25e6 pixels (refused before decoding)");
  const double raw_bytes = (static_cast<double>(png_get_rowbytes(f.png, f.info)) + 1) * height;
  if (raw_bytes > kMaxInflateRatio * static_cast<double>(file_size) + 4096)
    throw FileError(path, "PNG header claims " + std::to_string(width) + "x" + std::to_string(height) + " pixels (" +
                              std::to_string(static_cast<long long>(raw_bytes)) + " bytes) but the file has only " +
                              std::to_string(file_size) + " bytes: truncated, or the header lies");
}

std::string LayoutName(int bit_depth, int color_type) {
  const char* kind = color_type == PNG_COLOR_TYPE_GRAY         ? "grey"
                     : color_type == PNG_COLOR_TYPE_GRAY_ALPHA ? "grey+alpha"
                     : color_type == PNG_COLOR_TYPE_PALETTE    ? "palette"
                     : color_type == PNG_COLOR_TYPE_RGB        ? "RGB"
                     : color_type == PNG_COLOR_TYPE_RGB_ALPHA  ? "RGBA"
                                                               : "unknown";
  return std::to_string(bit_depth) + "-bit " + kind;
}

// Decodes every row into `image` (allocated by the caller to the transformed size).
void DecodeInto(const std::string& path, PngFile& f, cv::Mat& image) {
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int r = 0; r < image.rows; ++r) rows[r] = image.ptr<png_byte>(r);
  if (!ReadPngRows(f, rows.data()))
    throw FileError(path, std::string("cannot decode PNG (truncated or corrupt): ") + f.message);
}

}  // namespace

cv::Mat ReadPng(const std::string& path, bool color) {
  PngFile f;
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
  OpenPng(path, f, width, height, bit_depth, color_type);
  png_set_expand(f.png);  // palette -> RGB, grey < 8 bits -> 8 bits, tRNS -> alpha
  png_set_strip_16(f.png);
  if (color) {
    png_set_strip_alpha(f.png);
    png_set_gray_to_rgb(f.png);
    png_set_bgr(f.png);
  }
  png_set_interlace_handling(f.png);
  if (!UpdatePngInfo(f)) throw FileError(path, std::string("corrupt PNG: ") + f.message);
  const int channels = png_get_channels(f.png, f.info);
  if (channels < 1 || channels > 4 || png_get_bit_depth(f.png, f.info) != 8 || (color && channels != 3))
    throw FileError(path, "unsupported PNG layout " + LayoutName(bit_depth, color_type));
  cv::Mat all(static_cast<int>(height), static_cast<int>(width), CV_8UC(channels));
  DecodeInto(path, f, all);
  if (color || channels == 1) return all;
  cv::Mat first;
  cv::extractChannel(all, first, 0);
  return first;
}

std::vector<std::uint16_t> ReadPngU16(const std::string& path, int& width, int& height) {
  PngFile f;
  png_uint_32 w = 0, h = 0;
  int bit_depth = 0, color_type = 0;
  OpenPng(path, f, w, h, bit_depth, color_type);
  if (bit_depth != 16 || color_type != PNG_COLOR_TYPE_GRAY)
    throw FileError(path, "depth image must be 16-bit unsigned with one channel, got " + LayoutName(bit_depth, color_type));
  png_set_swap(f.png);  // PNG stores 16-bit samples big-endian
  png_set_interlace_handling(f.png);
  if (!UpdatePngInfo(f)) throw FileError(path, std::string("corrupt PNG: ") + f.message);
  cv::Mat image(static_cast<int>(h), static_cast<int>(w), CV_16UC1);
  DecodeInto(path, f, image);
  width = static_cast<int>(w);
  height = static_cast<int>(h);
  return std::vector<std::uint16_t>(image.ptr<std::uint16_t>(0), image.ptr<std::uint16_t>(0) + image.total());
}

}  // namespace ironkit
