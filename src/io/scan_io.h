// Reading scans (PLY ascii/binary, PCD incl. binary_compressed) into the typed Scan, and
// writing PLY with extra per-vertex scalars. Every failure throws ironkit::FileError whose
// message is one line: "FILE: problem".
#pragma once

#include <string>
#include <vector>

#include "core/scan.h"

namespace ironkit {

// Dispatches on the extension (.ply, .pcd; case-insensitive).
// @throws FileError: missing/unreadable file, malformed or truncated data, no vertices,
//         no finite vertex.
Scan ReadScan(const std::string& path);
Scan ReadPly(const std::string& path);
Scan ReadPcd(const std::string& path);

// A per-vertex scalar to write: its PLY type and one value per vertex.
struct PlyProperty {
  enum class Type { kUChar, kInt, kUInt, kFloat, kDouble };
  std::string name;
  Type type = Type::kFloat;
  std::vector<double> values;
};

struct PlyMesh {
  std::vector<Vec3f> points;
  std::vector<Rgb> colors;    // empty or one per point
  std::vector<Vec3f> normals;  // empty or one per point
  std::vector<PlyProperty> properties;
  std::vector<std::array<std::uint32_t, 3>> faces;
};

// @throws FileError when the file cannot be written or sizes disagree.
void WritePly(const std::string& path, const PlyMesh& mesh, bool binary = true);

}  // namespace ironkit
