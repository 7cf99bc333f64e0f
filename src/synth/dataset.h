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
  // Export variations: "plan" = the scene's own plan (household scans mix them; the other
  // presets record the up axis and colour), "record" / "omit" and "yes" / "no" force them.
  std::string up_axis = "plan";  // up axis + frames in dataset.json: plan, record, omit
  std::string color = "plan";    // colour in the files: plan, yes, no
  // dataset.json "role" (eval/dataset.h): "development", "tuning" or "held-out"; "" = from the
  // preset ("tuning" for the tune preset, else "development"). A held-out set is made once with
  // an explicit --role held-out and a seed that is recorded and never used for choices.
  std::string role;
  std::string ResolvedRole() const;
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
  bool up_recorded = true;  // dataset.json records its up axis and frames
  bool has_color = true;    // colour written (else scan.colors is empty)
};

// One simulated RGB-D frame of scene `index` (the scan frame's camera), for the frame export.
struct GeneratedFrame {
  std::string name;  // "<preset>_<index, 2 digits>": files NAME.depth.png, NAME.color.png, ...
  int index = 0;
  Scene scene;
  RgbdFrame frame;
  bool up_recorded = true;
  bool has_color = true;
  double seconds = 0.0;
};
GeneratedFrame GenerateFrame(const DatasetOptions& options, int index);
// Organised camera-frame cloud of a frame: vertex v*width+u is pixel (u, v), NaN where there
// is no reading; colour (when has_color), label / garment / surface as in the masks.
PlyMesh FrameToPlyMesh(const GeneratedFrame& frame);
// The per-pixel masks written beside a frame (0 / 255, only where the depth has a reading):
// wrinkle pixels (label > 0 on the garment) and garment pixels.
std::vector<std::uint8_t> FrameWrinkleMask(const RgbdFrame& frame);
std::vector<std::uint8_t> FrameGarmentMask(const RgbdFrame& frame);
// NAME.intrinsics.json text in the agreed frame format (depth_scale 0.001).
std::string FrameIntrinsicsJson(const RgbdFrame& frame);
// dataset.json for a folder of generated frames (entries "file": NAME.depth.png).
std::string FramesDatasetJson(const DatasetOptions& options, const std::vector<GeneratedFrame>& frames);

std::string ScanFileName(const std::string& preset, int index);
// Makes scene `index` of the dataset and scans it (or samples it densely).
GeneratedScan GenerateScan(const DatasetOptions& options, int index);

// x y z float, [nx ny nz float,] red green blue uchar, label uchar, garment uchar[, surface
// uchar][, structure uchar]; no faces. Normals and surface only when the scan has them
// (household scans), structure only for garments with structure (StructureKind codes).
PlyMesh ToPlyMesh(const Scan& scan);

// dataset.json text for the generated scans (deterministic: no times, no host names).
std::string DatasetJson(const DatasetOptions& options, const std::vector<GeneratedScan>& scans);
// Reads the recipe (preset, seed, points, voxel) back from a dataset.json.
// @throws FileError when missing or malformed.
DatasetOptions ReadDatasetRecipe(const std::string& dataset_json_path);

}  // namespace ironkit::synth
