// Synthetic datasets: a preset + seed -> scans (in memory) and the dataset.json recipe, so a
// bundled dataset can be regenerated and compared. Writing files is the CLI's job
// (ironkit synth); these functions only build data and text.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/scan_io.h"
#include "synth/scene.h"

namespace ironkit::synth {

struct DatasetOptions {
  std::string preset = "paper10";
  std::uint64_t seed = 1;
  int count = 0;            // 0 = the preset's default count
  int first = 0;            // first scene index
  std::size_t points = 0;   // > 0: dense sampled scenes of about this many points, no scanner
  double voxel = 0.0;       // > 0: TSDF voxel (m) instead of the preset's
  int threads = 0;          // 0 = default; results do not depend on it
  void Check() const;
  int ResolvedCount() const;
  ScannerOptions Scanner() const;  // the preset's scanner options with voxel/threads applied
};

struct GeneratedScan {
  std::string file;  // "<preset>_<index, 2 digits>.ply"
  int index = 0;
  Scene scene;
  Scan scan;         // scan frame, "label" and "garment"
  KinfuResult info;  // transforms and scanner statistics (info.scan is empty: moved to scan)
  double seconds = 0.0;
};

std::string ScanFileName(const std::string& preset, int index);
// Makes scene `index` of the dataset and scans it (or samples it densely).
GeneratedScan GenerateScan(const DatasetOptions& options, int index);

// x y z float, red green blue uchar, label uchar, garment uchar; no faces.
PlyMesh ToPlyMesh(const Scan& scan);

// dataset.json text for the generated scans (deterministic: no times, no host names).
std::string DatasetJson(const DatasetOptions& options, const std::vector<GeneratedScan>& scans);
// Reads the recipe (preset, seed, points, voxel) back from a dataset.json.
// @throws FileError when missing or malformed.
DatasetOptions ReadDatasetRecipe(const std::string& dataset_json_path);

}  // namespace ironkit::synth
