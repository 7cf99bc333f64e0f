#include "perception/garment_segmenter.h"

#include <algorithm>

#include "perception/overhang.h"

namespace ironkit {

const char* SegmenterName(Segmenter segmenter) {
  switch (segmenter) {
    case Segmenter::kPaperKMeans: return "paper_kmeans";
    case Segmenter::kColourProudOfCover: return "colour_proud_of_cover";
    case Segmenter::kDepthOnly: return "depth_only";
  }
  return "?";
}

namespace {

// Segmentation by height alone: every point one grey, two clusters (more would slice the
// cover's own noise into height levels), and no overhang, which is grown by colour: without
// colour every point below the board would match (household held-out 01, depth only: garment
// IoU 0.44 -> 0.53 but height JSI 0.85 -> 0.05).
SegmentationResult SegmentByHeight(const std::vector<Vec3f>& points_board, const std::vector<std::uint32_t>& candidates,
                                   const SegmentationOptions& options) {
  SegmentationOptions o = options;
  o.clusters = 2;
  o.include_overhang = false;
  return SegmentGarment(points_board, std::vector<Rgb>(points_board.size(), Rgb{128, 128, 128}), candidates, o);
}

// Cloth lies flat: most of it within a centimetre of the board, and it covers a real share of
// the candidates. What stands proud of a bare table is the foot of a mug or a carton (PCL's
// table clouds: 1,351 and 2,186 points, cm high), not a garment.
bool ClothLike(const std::vector<Vec3f>& points_board, const SegmentationResult& seg, std::size_t candidates,
               const SegmentationOptions& options) {
  if (seg.garment.empty()) return false;
  std::vector<float> heights;
  for (std::uint32_t i : seg.garment) heights.push_back(points_board[i].z());
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  return heights[heights.size() / 2] <= 0.01f &&
         static_cast<double>(seg.garment.size()) >= options.min_cluster_share * static_cast<double>(candidates);
}

}  // namespace

SceneSegmentation SegmentScene(const std::vector<Vec3f>& points_board, const std::vector<Rgb>& colors,
                               const Outline& outline, const std::vector<std::uint32_t>& candidates,
                               const SegmentationOptions& options, double max_garment_height) {
  const bool paper = options.features == SegmentationOptions::Features::kPaper;
  SceneSegmentation out;
  if (colors.empty()) {
    out.segmentation = SegmentByHeight(points_board, candidates, options);
    out.segmenter = paper ? Segmenter::kPaperKMeans : Segmenter::kDepthOnly;
  } else {
    out.segmentation = SegmentGarment(points_board, colors, candidates, options);
    out.segmenter = paper ? Segmenter::kPaperKMeans : Segmenter::kColourProudOfCover;
    if (out.segmentation.nothing_proud && options.height_fallback && !paper &&
        options.rule == SegmentationOptions::GarmentRule::kProudOfCover) {
      SegmentationResult geometric = SegmentByHeight(points_board, candidates, options);
      if (!geometric.nothing_proud && ClothLike(points_board, geometric, candidates.size(), options)) {
        geometric.warnings.push_back(
            "segmentation: no colour cluster stands proud of the cover (a patterned garment on a patterned cover?); "
            "the garment was found by its height alone (segmentation.height_fallback)");
        geometric.colour_separation = out.segmentation.colour_separation;
        geometric.colour_distance = out.segmentation.colour_distance;
        geometric.by_height = true;
        out.segmentation = std::move(geometric);
        out.segmenter = Segmenter::kDepthOnly;
        out.fallback = true;
      }
    }
  }
  // The cloth hanging over the board's edge, by geometry, where colour could not grow it: the
  // depth-only segmenter's garment, and a colour garment whose mixed clusters were split by
  // height (split_mixed_clusters: its colour clusters no longer describe it). On every scan it
  // helped the household tuning split (seed 1: IoU >= 0.9 on 11 -> 12 of 12) but added the
  // board's side to paper10's garments (garment IoU 99.77 -> 97.33 %).
  SegmentationResult& seg = out.segmentation;
  const bool found_by_height = out.segmenter == Segmenter::kDepthOnly || seg.by_height;
  if (found_by_height && !paper && options.overhang_by_geometry && !seg.garment.empty()) {
    GeometricOverhangOptions overhang;
    overhang.depth = options.overhang_depth;
    overhang.tall_height = max_garment_height;
    overhang.tolerance = std::max(seg.cluster_tolerance, options.cluster_tolerance);
    overhang.min_cluster_size = options.min_cluster_size;
    seg.garment = GrowOverhangByGeometry(points_board, outline, seg.garment, overhang);
  }
  return out;
}

}  // namespace ironkit
