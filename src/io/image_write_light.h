// PNG and TIFF writers on libpng and libtiff (a handful of small libraries, mapped with
// the executable), for the common path: perceive's masks and value images, figures, depth
// frames. OpenImageIO (~260 libraries, ~0.4 s to load, io_modules.h) stays for the formats
// only it writes (JPEG, EXR, ...). The files carry the same pixels and types as
// OpenImageIO's (tests/io_image_write_test.cc reads them back through it).
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace ironkit {

// True when `path` names a format and `image` a type these writers handle: .png with 8- or
// 16-bit unsigned, .tif/.tiff with 8- or 16-bit unsigned or 32-bit float, 1 or 3 (BGR)
// channels each (4 channels: OpenImageIO, see the .cc). Extensions match in any case.
bool LightWriterHandles(const std::string& path, const cv::Mat& image);

// Writes `image` (as WriteImage: BGR in memory, RGB in the file).
// @throws FileError when the file cannot be written, or when !LightWriterHandles.
void WriteImageLight(const std::string& path, const cv::Mat& image);

}  // namespace ironkit
