// Images through OpenImageIO (format by extension: png, jpg, tif, exr). cv::Mat in/out:
// CV_8UC1, CV_8UC3 (BGR, as OpenCV), CV_8UC4, CV_32FC1.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace ironkit {

// @throws FileError
void WriteImage(const std::string& path, const cv::Mat& image);
// Reads the first channel as CV_8UC1 (masks) or all as CV_8UC3 BGR when color = true.
// @throws FileError
cv::Mat ReadImage(const std::string& path, bool color = false);
// A 16-bit unsigned one-channel image (depth frames) as row-major values.
// @throws FileError (not 16-bit unsigned with one channel, unreadable).
std::vector<std::uint16_t> ReadImageU16(const std::string& path, int& width, int& height);

}  // namespace ironkit
