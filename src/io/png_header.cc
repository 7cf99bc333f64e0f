// ReadPngHeaderSize (png_read.h): the IHDR size without libpng, so that a depth frame's size
// can be compared with its intrinsics before anything is decoded.
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/check.h"
#include "io/png_read.h"

namespace ironkit {

void ReadPngHeaderSize(const std::string& path, int& width, int& height) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a directory, not an image");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open (missing or unreadable)");
  unsigned char b[24] = {};
  in.read(reinterpret_cast<char*>(b), sizeof b);
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() < 8 || std::memcmp(b, kSignature, 8) != 0) throw FileError(path, "not a PNG file (no PNG signature)");
  if (in.gcount() < 24 || std::memcmp(b + 12, "IHDR", 4) != 0)
    throw FileError(path, "truncated PNG: no image header (IHDR)");
  const auto be32 = [&](int o) {
    return (std::uint32_t{b[o]} << 24) | (std::uint32_t{b[o + 1]} << 16) | (std::uint32_t{b[o + 2]} << 8) | b[o + 3];
  };
  const std::uint32_t w = be32(16), h = be32(20);
  if (w == 0 || h == 0 || w > 0x7fffffffu || h > 0x7fffffffu)
    throw FileError(path, "PNG header gives an invalid size " + std::to_string(w) + "x" + std::to_string(h));
  width = static_cast<int>(w);
  height = static_cast<int>(h);
}

}  // namespace ironkit
