#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/check.h"
#include "io/scan_io.h"

namespace ironkit {

Scan ReadScan(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (!std::filesystem::exists(path)) throw FileError(path, "no such file");
  if (ext == ".ply") return ReadPly(path);
  if (ext == ".pcd") return ReadPcd(path);
  throw FileError(path, "unsupported extension '" + ext + "' (expected .ply or .pcd)");
}

}  // namespace ironkit
