// Hand labels for a scan (`ironkit label`): the top view of the garment in the board frame on
// the same grid as eval's PNG-mask labels (datasets/README.md), and a self-contained HTML page
// (inline JS/CSS, images as data URIs; no server, no network) to paint the wrinkle mask.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "core/scan.h"
#include "perception/grid.h"

namespace ironkit::eval {

struct TopViewOptions {
  // The points drawn are those eval labels from a mask: board-frame height in [min, max].
  double min_height = -0.02;  // m (LabelOptions::png_min_height)
  double max_height = 0.10;   // m (LabelOptions::png_max_height)
  double relief_gain = 40.0;  // shading: slope gain of the hill-shaded relief image
  void Check() const;
};

struct TopView {
  cv::Mat color;   // CV_8UC3 BGR, the highest point's colour per pixel (relief when colourless)
  cv::Mat relief;  // CV_8UC3 BGR, hill-shaded height (light from the top left), black = empty
  cv::Mat height;  // CV_32F m, highest board-frame z per pixel, NaN where empty
  int filled_pixels = 0;
  bool from_colors = false;  // color comes from the scan's colours
};

// Orthographic z-buffer of the scan's points (scan frame, through grid.board_from_scan).
TopView MakeTopView(const Scan& scan, const ImageGrid& grid, const TopViewOptions& options = {});

struct LabelPageInput {
  std::string name;            // scan NAME: the page saves NAME.labels.png
  std::string scan;            // scan path (shown)
  std::string top_png;         // file names of the layers (PNG), embedded as data URIs
  std::string relief_png;
  std::string detection_png;   // 0/255 mask, grid size: an overlay, off at start
  std::string detector;        // the detector that made it (shown)
  // Blind by default (issue 23): the mask starts empty and the detection is an overlay the
  // labeller may switch on. true = the old behaviour, the mask starts as the detection.
  bool start_from_detection = false;
  int cols = 0, rows = 0;
  double pixel_size = 0.005;   // m (shown; sets the brush size in cm)
};

// The page: paint/erase with a brush of adjustable size, toggle the mask overlay and the
// detection overlay (off at start), zoom, undo, reset to the starting mask, clear, and save the
// mask as NAME.labels.png (8-bit grey, 0/255, cols x rows: what eval reads, the same format as
// perceive's mask.png). The PNG records how the labels were made in its text chunk
// "ironkit:label-start": "empty" or "detection:DETECTOR" (the starting mask), then
// "; detection overlay never shown" or "; detection overlay shown" (LabelStartText).
// @throws FileError when a layer cannot be read.
std::string LabelPageHtml(const LabelPageInput& input);

// The provenance text the page writes (for tests and `label --import`).
std::string LabelStartText(bool start_from_detection, const std::string& detector, bool overlay_shown);

// Base64 of a file's bytes (for data URIs). @throws FileError.
std::string Base64File(const std::string& path);

}  // namespace ironkit::eval
