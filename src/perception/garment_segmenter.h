// The garment segmentation stage as one interface over its three segmenters (issue 24 item 2):
//   paper_kmeans           the paper's k-means on (x, y, z, h, s, v), cluster by centroid
//                          (SegmentationOptions::features = kPaper);
//   colour_proud_of_cover  colour clusters (HSV cone + height) labelled garment where they
//                          stand proud of the cover (ironkit's default for scans with colour);
//   depth_only             the cells standing proud of the board's lower surface (scans without
//                          colour; and the colour segmenter's fallback when no colour cluster
//                          stands proud, SegmentationOptions::height_fallback).
// The choice is made once, here, from the evidence (colour present, the options, what stood
// proud) and recorded (result.json "segmenter"); "found by height" (which grows the overhang by
// geometry) is decided here only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/scan.h"
#include "perception/board_outline.h"
#include "perception/segmentation.h"

namespace ironkit {

enum class Segmenter { kPaperKMeans, kColourProudOfCover, kDepthOnly };
const char* SegmenterName(Segmenter segmenter);  // "paper_kmeans", ...

struct SceneSegmentation {
  SegmentationResult segmentation;
  Segmenter segmenter = Segmenter::kColourProudOfCover;  // the one whose garment was kept
  bool fallback = false;  // depth_only after colour found no cluster standing proud
};

// The garment among candidates (indices into points_board, board frame) of a scan with colors
// (empty = no colour). max_garment_height (m): the overhang grown by geometry stops below
// taller things (PerceptionOptions::max_garment_height).
SceneSegmentation SegmentScene(const std::vector<Vec3f>& points_board, const std::vector<Rgb>& colors,
                               const Outline& outline, const std::vector<std::uint32_t>& candidates,
                               const SegmentationOptions& options, double max_garment_height);

}  // namespace ironkit
