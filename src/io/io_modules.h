// Entry point of the image module libironkit_image_module.so (image_io.cc on OpenImageIO,
// ~260 libraries, ~0.5 s to load), opened on first use by io_module_loader.cc so that a
// command that reads and writes no image file (PNG figures, depth frames) never maps it.
// Internal to src/io: both sides are built from this tree, so the table is checked by its
// version only.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "core/module_loader.h"
#include "core/scan.h"

namespace ironkit::io_internal {

inline constexpr int kIoModuleVersion = 1;

struct ImageModuleApi {
  int version = kIoModuleVersion;
  void (*apply_core_state)(const CoreState&) = nullptr;
  void (*write_image)(const std::string& path, const cv::Mat& image) = nullptr;
  cv::Mat (*read_image)(const std::string& path, bool color) = nullptr;
  std::vector<std::uint16_t> (*read_image_u16)(const std::string& path, int& width, int& height) = nullptr;
};

}  // namespace ironkit::io_internal
