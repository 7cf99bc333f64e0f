// Reading TIFF files through libtiff with every check made before a pixel is allocated (issue 27,
// as png_read.h for PNG): a regular file; the header's size against the pixel ceiling
// (kMaxImagePixels) and against the file's size (no codec a depth or mask TIFF uses expands more
// than ~2730:1, LZW's 12-bit codes of 4096-byte strings); the sample layout against what the
// caller reads. libtiff's errors and warnings go to handlers of this file (TIFFOpenExt), never
// to stderr: a decoder error becomes one FileError naming the file. Part of ironkit_io
// (io_module_loader.cc sends .tif/.tiff reads here): reading a TIFF frame loads no image module
// (with OpenImageIO's module a 640x480 depth TIFF peaked at 168-192 MB, over the corpus ceiling).
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace ironkit {

// CV_8UC1 (first channel: grey, or red of a colour image) or, with color, CV_8UC3 BGR; any
// layout libtiff's RGBA reader takes (1-16 bit grey, palette, RGB(A), YCbCr; strips or tiles).
// @throws FileError naming the file.
cv::Mat ReadTiff(const std::string& path, bool color);

// A 16-bit unsigned one-channel TIFF (strips or tiles) as row-major values.
// @throws FileError (other layouts included).
std::vector<std::uint16_t> ReadTiffU16(const std::string& path, int& width, int& height);

}  // namespace ironkit
