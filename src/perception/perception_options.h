// All options of one perception run; every field's default is the paper's value (III-B)
// or, where the paper is silent, the authors' code's value (../shared/reference-code-notes.md).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "perception/detector_height.h"
#include "perception/fold.h"
#include "perception/normals.h"
#include "perception/plane.h"
#include "perception/rsd.h"
#include "perception/segmentation.h"
#include "perception/shape_index_options.h"
#include "perception/wild.h"

namespace ironkit {

struct ProjectionOptions {
  double pixel_size = 0.005;  // m; authors: 5 mm pixels
  // Paper: z-buffering (per pixel, the value of the highest point, so occluded cloth under a
  // fold does not mix in). Authors' code: the mean of the pixel's points.
  enum class Aggregate { kZBuffer, kMean } aggregate = Aggregate::kZBuffer;
  // Garment points lower than this board-frame height are not projected: cloth hanging over
  // the board's edge is garment (it counts for segmentation and wrinkleness) but not part of
  // the ironing surface, and its curvature would otherwise make the image's border a "wrinkle".
  double min_height = -0.01;  // m (the authors' board-frame crop)
  void Check() const;
};

struct RegionOptions {
  // Binary closing with erosion larger than dilation, elliptic elements, sizes in pixels
  // (diameters). Paper III-B: "erosion structuring element size = 11"; the dilation size is
  // not given: 7 is the authors' disc of radius 3. The authors' code eroded with a disc of
  // radius 11, i.e. size 23 (set erosion_size_px = 23 to compare).
  int dilation_size_px = 7;
  int erosion_size_px = 11;
  // Normalisation before the thresholds. kMinMax: (v - min) / (max - min) over the inner
  // mask (paper). kNone: thresholds on raw values.
  enum class Normalization { kMinMax, kNone } normalization = Normalization::kMinMax;
  // Authors: min over the mask, max over the whole image; paper/default: both over the inner mask.
  bool authors_min_max = false;
  // Not in the paper: min-max normalisation stretches any variation to [0,1], so a flat
  // garment's noise always "finds" wrinkles. With a floor on the span, the normalised value
  // is 1 - (max - v) / max(max - min, min_normalization_span): identical to min-max when the
  // garment varies more than the floor, and close to 1 (flat, above H_t) when it does not.
  // 0 = the paper's pure min-max. Applies to kMinMax only.
  double min_normalization_span = 0.05;
  double lower_threshold = 0.4;   // L_t; paper III-B
  double upper_threshold = 0.95;  // H_t; paper III-B
  // Blobs smaller than this area are sensor-noise specks, not wrinkles (not in the paper;
  // min-max normalisation alone always finds something). 4 cm^2 = 16 pixels of 5 mm.
  double min_blob_area_m2 = 4e-4;
  // The "no wrinkle" decision shared by every detector (not in the paper): a blob is kept only
  // if the cloth under it rises at least this much above the locally flat cloth (the relief of
  // detector "height", perception/detector_height.h). Flat garments have no such relief, so
  // their wrinkleness is exactly 0 whatever the descriptor's normalisation does; 4 mm is the
  // noise-safe seed height measured on datasets/tune. 0 = the paper's behaviour.
  double min_blob_relief = 0.004;  // m
  // Not in the paper: the no-wrinkle decisions adapt to the scan's own relief noise (sensor
  // noise, fusion ripple, terry texture; ReliefNoise over the inner mask). The relief gate
  // and the height detector's seed become max(their value, noise_factor x noise), so a noisy
  // single frame or a towel does not seed dozens of specks, while a KinectFusion scan
  // (noise well under 1 mm) keeps the fixed values. 0 = fixed thresholds.
  double noise_factor = 4.0;
  // Not in the paper: a blob lying along the garment's outline (at least max_edge_fraction of
  // its pixels within edge_band_m of the inner mask's border) is the hem, a rolled or draped
  // edge or the fold where the cloth turns down over the board, not a wrinkle to iron: a
  // wrinkle crosses the cloth and touches the outline at its ends only. Seen on flat
  // household garments (a 1-2 px line along one edge, 5-8 mm high) and on the hems of the
  // real uc3m towels. 0 = keep every blob (the paper).
  double edge_band_m = 0.015;
  double max_edge_fraction = 0.6;
  // Not in the paper (issue 22): a blob is kept only if it holds a fold crest
  // (perception/fold.h: the cloth rises and falls again on both sides, peaked, elongated), so
  // layer edges, pockets, waistbands, hems and sensor ripple are not wrinkles for any detector.
  // false = every blob that passed the other gates (the paper). On by default since the walkthrough's
  // simulated single depth frames stopped losing their garment (plane.min_inlier_fraction): on
  // (with height.fold_seeds) the real development frames' false area went from 456 to 223 cm²
  // a frame, the garments development seed 5's height JSI from 0.49 to 0.74 and paper10's from
  // 0.867 to 0.872 (household seed 2026: 0.879 vs 0.878).
  bool fold_gate = true;
  // Authors: only the largest blob, filled, is kept for the skeleton; the region used for
  // wrinkleness keeps all blobs either way.
  void Check() const;
};

struct PathOptions {
  // Paper: start = leaf closest to the garment contour, end = the furthest. Authors' code:
  // the opposite.
  bool authors_start_end = false;
  // Which blob(s) the path follows: the largest blob (authors) is the only option for now.
  void Check() const;
};

struct PerceptionOptions {
  std::string detector = "wild";  // "wild", "rsd", ... (see perception/detectors.h)
  PlaneOptions plane;
  SegmentationOptions segmentation;
  NormalOptions normals;
  WildOptions wild;
  RsdOptions rsd;
  HeightDetectorOptions height;  // detector "height" (beyond the paper)
  FoldOptions fold;  // the fold test: height's seeds and region.fold_gate (beyond the paper)
  ShapeIndexOptions shape_index;  // detector "shape_index" (Li et al. 2016)
  ProjectionOptions projection;
  RegionOptions region;
  PathOptions path;
  // Height above the board plane up to which points are garment candidates (wrinkles are
  // taller than the RANSAC threshold; anything higher is not cloth on the board).
  double max_garment_height = 0.10;
  // Not in the paper: top-view cells (1 cm) of the board's outline with anything between
  // max_garment_height and this height above them are not garment, nor are their neighbours:
  // an iron or a bottle standing on the board, a wall at its back edge, furniture reaching
  // over it. 2 m: a room's height above the board.
  double max_object_height = 2.0;
  // Not in the paper, off by default: an object's body below max_garment_height (an iron's
  // sole and sloping sides) is not garment either: cells whose highest point stands at least
  // this far above the board and that connect (8-neighbours, through such cells, at most 15 cm
  // away) to a cell under a compact tall object (<= 0.06 m^2, <= 0.4 m long) are excluded too.
  // Measured: on held-out household scans an iron left 2,800 points of its body in the garment
  // (garment IoU 0.913 -> 0.999 with 0.01 m), but on real uc3m frames the tall cells are the
  // top folds of a folded blanket pile and the rule took 20k-50k of its points: a garment
  // piled above max_garment_height cannot be told from an object by height alone, so the
  // default stays 0 (only the ring of neighbours around the tall cells).
  double object_skirt_height = 0.0;
  std::optional<Eigen::Isometry3d> robot_from_scan;
  int threads = 0;
  void Check() const;
};

}  // namespace ironkit
