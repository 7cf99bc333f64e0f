#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/check.h"
#include "io/depth_frame.h"
#include "io/scan_io.h"

namespace ironkit {

Scan ReadScan(const std::string& path) { return ReadScan(path, DepthFrameOptions{}); }

Scan ReadScan(const std::string& path, const DepthFrameOptions& frame) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);  // no throw (symlink loops, permissions)
  if (ec && ec == std::errc::no_such_file_or_directory) throw FileError(path, "no such file");
  if (ec) throw FileError(path, "cannot open file: " + ec.message());
  if (std::filesystem::is_directory(st)) throw FileError(path, "is a directory, not a scan file");
  if (ext == ".ply") return ReadPly(path);
  if (ext == ".pcd") return ReadPcd(path);
  if (IsDepthFramePath(path)) return ReadDepthFrame(path, frame);
  throw FileError(path, "unsupported extension '" + ext +
                            "' (expected .ply, .pcd, or a depth frame NAME.depth.png/.tif or NAME.intrinsics.json)");
}

}  // namespace ironkit
