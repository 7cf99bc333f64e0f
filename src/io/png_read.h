// Reading PNG files through libpng with every check made before a pixel is allocated (issue 27):
// the file must be a regular file with a PNG signature; the header's size is checked against
// the pixel ceiling (kMaxImagePixels, the same as the top-view images) and against the file's
// size (deflate expands at most ~1032:1, so a 74-byte file cannot hold 640x480 pixels); the
// channel layout and bit depth against what the caller reads. libpng's errors and warnings go to
// our own handlers, never to stderr: a decoder error becomes one FileError naming the file.
// Part of ironkit_io (io_module_loader.cc sends .png reads here): no image module is loaded.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace ironkit {

// Images larger than this are refused before decoding (the top-view grid's limit, projection.cc).
inline constexpr double kMaxImagePixels = 25e6;

// The size a PNG header claims, read from its IHDR without decoding (no libpng needed).
// @throws FileError: not a PNG, truncated header.
void ReadPngHeaderSize(const std::string& path, int& width, int& height);

// CV_8UC1 (first channel: grey, or red of a colour image) or, with color, CV_8UC3 BGR (grey is
// replicated, palettes expanded, alpha dropped, 16-bit taken to 8-bit).
// @throws FileError naming the file (see above).
cv::Mat ReadPng(const std::string& path, bool color);

// A 16-bit grey PNG as row-major values. @throws FileError (other layouts included).
std::vector<std::uint16_t> ReadPngU16(const std::string& path, int& width, int& height);

}  // namespace ironkit
