// Datasets for `ironkit eval` (format documented in datasets/README.md): a folder of scans
// (*.ply, *.pcd), ground truth per input vertex from a vertex property, a sidecar
// NAME.labels.txt, or a PNG mask drawn over perceive's top-view image (grid in
// NAME.result.json); an optional dataset.json with per-scan metadata and dataset options.
#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/scan.h"
#include "io/depth_frame.h"

namespace ironkit::eval {

struct DatasetScan {
  std::string name;  // file stem ("shirt_01" for shirt_01.ply)
  std::string path;  // full path of the scan file
  std::string metadata_json = "{}";  // this scan's entry of dataset.json ("{}" if none)
  // This scan's frames: its entry's "up_axis"/"up" and "robot_from_scan", else the dataset's.
  std::optional<Eigen::Vector3d> up;
  std::optional<Eigen::Isometry3d> robot_from_scan;
  // How a depth frame is read: its entry's "intrinsics"/"depth_scale", else the dataset's.
  DepthFrameOptions frame;
  // Where its label files (NAME.labels.txt, ...) are: the scan's folder, or the dataset folder
  // for a scan referenced from dataset.json ("frame": a file outside the project).
  std::string label_dir;
  bool external = false;  // referenced by dataset.json "frame" (not a file of the folder)
};

struct Dataset {
  std::string root;  // the folder (or the file's folder when a single scan was given)
  std::string name;  // folder name
  std::vector<DatasetScan> scans;  // sorted by file name
  bool has_manifest = false;       // dataset.json present
  std::string manifest_json = "{}";  // dataset.json without its per-scan list
  std::optional<Eigen::Vector3d> up;  // scan-frame up axis (dataset.json "up" / "up_axis")
  std::optional<Eigen::Isometry3d> robot_from_scan;  // dataset.json "robot_from_scan"
  std::optional<std::string> label_field;            // dataset.json "label_field"
  DepthFrameOptions frame;  // dataset.json "intrinsics" (file or "default"), "depth_scale"
  // dataset.json "role" (issue 23 item 9): "development" (changes are judged on it),
  // "tuning" (thresholds are chosen on it) or "held-out" (made once by a recorded command and
  // seed, never used to choose anything). "" when dataset.json does not say.
  std::string role;
};

// "development", "tuning", "held-out".
const std::vector<std::string>& DatasetRoles();
// The role for a report's first lines: "development", ..., or "not stated (no role in
// dataset.json)".
std::string DatasetRoleLine(const Dataset& dataset);

// A folder of scans (*.ply, *.pcd, depth frames NAME.depth.png/.tif), or one scan file (also
// a frame's .png/.tif/.intrinsics.json). dataset.json keys read: "intrinsics", "depth_scale", "up" or "up_axis" ([x,y,z] or
// "+z", "-y", ...), "robot_from_scan" (4x4 row-major, nested or flat), "label_field",
// "scans" (array of objects with "file" or "name", or an object keyed by file name/stem;
// an entry's own "up_axis"/"robot_from_scan" override the dataset's for that scan).
// A "scans" entry with "frame" references a scan that lives OUTSIDE the folder (e.g. real
// frames in ../shared that the project may not hold): the file is "frames_root"/"frame"
// ("frames_root" relative to the folder, default "."), its name the entry's "name" (else the
// frame's stem), its labels in the dataset folder.
// @throws FileError: missing path, no scans, malformed dataset.json, or a referenced frame
// that is absent (naming the frame and the folder it was looked for in).
Dataset ReadDataset(const std::string& path);

struct LabelOptions {
  std::string field = "label";  // vertex property holding the labels (any numeric type)
  // PNG masks label the vertices projecting into a drawn pixel whose board-frame height is
  // within [min, max]: the cloth and its wrinkles, not the floor seen under the board.
  double png_min_height = -0.02;  // m
  double png_max_height = 0.10;   // m; as PerceptionOptions::max_garment_height
  void Check() const;
};

enum class LabelStatus {
  kOk,
  kNoLabels,      // no sidecar, no mask, no such vertex property
  kWrongLength,   // sidecar/mask does not match the scan
  kUnreadable,    // sidecar/mask/grid present but malformed
};
const char* ToString(LabelStatus status);  // "ok", "no_labels", "labels_wrong_length", ...

struct Labels {
  LabelStatus status = LabelStatus::kNoLabels;
  std::string source;   // "property:label", "file:NAME.labels.txt", "png:NAME.labels.png"
  std::string message;  // one line, naming the file and the problem, for non-ok statuses
  std::vector<std::uint8_t> per_vertex;  // per INPUT vertex, 1 = wrinkle (empty unless ok)
  // Per INPUT vertex, the labelled region it belongs to (0 = none), when the source names
  // regions (a vertex label image: one id per traced crease, so crossing creases stay two);
  // empty otherwise (regions are then the connected components of the labels: eval/metrics.h).
  std::vector<std::uint16_t> region_ids;
  // How the labels were made, when the source says (e.g. "empty: blind, the detection an
  // overlay switched off at start" or "detection:height"): a PNG's "ironkit:label-start" text,
  // a labels.txt "# label-start:" comment, or dataset.json "label_provenance"; "" = unknown.
  std::string provenance;
  std::size_t count() const;
};

// Order: NAME.labels.txt, then NAME.vertex_labels.png (per input vertex as an image: W x H =
// the vertex count, pixel (u, v) = vertex v*W+u, value = region id, 0 = none; for organised
// frames that is the frame's own pixel grid), then NAME.labels.png (+ NAME.result.json: a
// top-view mask; beside a depth frame without NAME.result.json: the frame's per-pixel mask, as
// `synth --export frames` writes it), then the vertex property `options.field`. Never throws
// for a bad label file: that is a status.
Labels LoadLabels(const Scan& scan, const DatasetScan& entry, const LabelOptions& options);
// LoadLabels without dataset.json's "label_provenance" fallback.
Labels LoadLabelsFrom(const Scan& scan, const DatasetScan& entry, const LabelOptions& options);

// A PNG mask over the top-view grid recorded in grid_json (a result.json, or any JSON with a
// "grid" object): the vertices projecting into a nonzero pixel within the height window.
// Never throws for a bad file: a wrong-size mask is kWrongLength, a missing/malformed one
// kUnreadable, with a one-line message naming the file.
Labels LabelsFromMask(const Scan& scan, const std::string& png, const std::string& grid_json,
                      const LabelOptions& options);

// Per-vertex labels from a vertex label image (see LoadLabels). Never throws: a wrong size is
// kWrongLength, an unreadable file kUnreadable, with a one-line message naming the file.
Labels LabelsFromVertexImage(const Scan& scan, const std::string& png);

// The text of a PNG's tEXt chunk `keyword` ("" when absent or not a PNG). For label provenance.
std::string PngText(const std::string& png, const std::string& keyword);

// A JSON file. @throws FileError naming the file: cannot open, malformed.
nlohmann::json ReadJsonFile(const std::string& path);

// Sidecar text: one integer per input vertex (whitespace separated, '#' comments allowed).
// @throws FileError when unreadable or not integers.
std::vector<std::int64_t> ReadLabelsText(const std::string& path);

}  // namespace ironkit::eval
