// The fold test shared by every detector (issue 22, beyond the paper): a wrinkle is a fold of
// the cloth, it rises and falls again within its width and is elongated; a layer edge, a
// pocket, a waistband or a folded-over corner is a step, it rises and stays.
//
// Measured on the top-view height map (highest point per pixel, board frame):
//   prominence(p, d) = h(p) - max(h(p - d u), h(p + d u)), maximised over directions u:
//   how far p stands above BOTH sides at distance d. On a step one side stays at p's height,
//   so the prominence is ~0 whatever the step's height; at a fold's crest it is the fold's
//   height (minus what the flanks keep at d).
// A crest pixel has prominence >= threshold at far_distance, and (min_peak_ratio > 0) is peaked
// rather than flat-topped: its prominence at near_distance is at least min_peak_ratio of the far
// one (the flat top of a collar band or a placket wider than 2 x near_distance gives ~0). Crest
// pieces shorter than min_crest_length are texture or noise, not creases.
// The threshold is max(min_prominence, noise_factor x the scan's own prominence noise): the
// one-sided spread (1.4826 x median distance below the median) of the far prominence over
// the garment, which flanks and flat cloth dominate even on a garment covered in creases.
#pragma once

#include <opencv2/core.hpp>

namespace ironkit {

struct FoldOptions {
  double near_distance = 0.01;  // m: flat-top test (bands wider than 2 cm have no near prominence)
  double far_distance = 0.02;   // m: the crest's height above both flanks (folds up to ~6 cm wide)
  int directions = 8;           // orientations over 180 degrees
  double smoothing = 0.004;     // m, Gaussian sigma on the height map (sensor noise)
  // m: the lowest fold that counts on a clean scan (KinectFusion-like meshes: prominence noise
  // 0.2 mm). 2.5 mm: compression creases of the garments preset stand 3-5 mm above both
  // flanks at 2 cm (5 mm found 8 of 14 on the development seed 5, 2.5 mm 14 of 14).
  double min_prominence = 0.0025;
  // x the prominence noise: real single depth frames (CloPeMa, uc3m: noise 1.7-2.7 mm,
  // quantisation stripes, terry) raise the threshold to 6-10 mm.
  double noise_factor = 3.5;
  // Near / far prominence at a crest (peaked, not flat-topped). Off by default (0): at 0.15
  // the test fragmented the crests of paper10's wide folds (height JSI 0.867 -> 0.746, 0.05:
  // 0.831, 0: 0.872) for little gain on the real development frames (false area 173 vs 204
  // cm² a frame); 0.15 rejects a collar band's or placket's flat top (tests/perception_fold_test.cc).
  double min_peak_ratio = 0.0;
  // A crest's two sides (in its best direction) may differ by at most this x its prominence: the
  // rounded edge of a folded-over layer (a blanket's fold, a leg on the other) bulges a little
  // above the top layer, but its sides are the table and the layer, a step of the cloth's
  // thickness; a crease stands above two sides of about the same height. 0 = no side test.
  // 0.7, measured: on the real development frames (datasets/real-dev) a lower ratio removes
  // more layer edges (mean false area a frame 204 cm² at 1.0, 192 at 0.7, 157 at 0.3; flat
  // trousers 142, 140, 100), but below 0.7 the tuning split (datasets/tune) picks a WiLD band
  // that fails paper10's floors (0.4, 0.3: WiLD tuned 0.54 -> 0.37; 0.5: one RSD scan floor).
  double max_side_step_ratio = 0.7;
  // A crest piece is peaked as a whole: the 90th percentile over its pixels of near / far
  // prominence, both along the fold's across direction (the far prominence's best one), is at
  // least this. A collar band's, a placket's or a waistband's flat top keeps ~0 near prominence
  // across its whole width; a crease's centre line is peaked even where its flanks are not (the
  // per-pixel min_peak_ratio cut paper10's wide folds at their off-centre pixels). 0.1, set on
  // development sets (height detector): real-dev false area 223 -> 214 cm² a frame (15/29
  // creases kept), garments seed 6 JSI 0.601 -> 0.638, seed 5, household seed 2026 and paper10
  // unchanged. 0.25 did more (real-dev 189 cm², garments 5 0.755, 6 0.663) but cut a wrinkle
  // of household_04 (seed 2026: mean 0.878 -> 0.839); 0.15 cut it too. 0 = off.
  double min_crest_peak_ratio = 0.1;
  double min_crest_length = 0.03;  // m: a crease is elongated (label rule: about 3 cm or longer)
  // A crest piece with more than max_outline_fraction of its pixels within outline_reach of
  // the garment's outline is a hem, a rolled edge or the turn of a folded-over layer, not a
  // crease (a crease crosses the cloth and meets the outline at its ends only). Seen on the
  // hems of the real uc3m towels. outline_reach 0 = no outline test, the default: with 2 cm
  // the development household seed 2026 lost 2 of its 9 labelled wrinkles (height JSI 0.789
  // -> 0.715: creases that run out over the board's edge), and the blob edge-band gate
  // (region.edge_band_m) already drops blobs lying along the outline.
  double outline_reach = 0.0;  // m
  double max_outline_fraction = 0.5;
  void Check() const;
};

struct FoldCrests {
  cv::Mat crests;          // CV_8U 0/255: crest pixels of folds (inside the inner mask)
  cv::Mat prominence;      // CV_32F m: far prominence (NaN where undefined)
  double noise = 0.0;      // m: prominence noise of the scan
  double threshold = 0.0;  // m: the far-prominence threshold used
};

// Prominence image (CV_32F, m, NaN where no direction has both sides on the garment) of a
// height map (CV_32F, NaN where empty) over mask (CV_8U) at distance d (m).
// Where the two sides of the best direction differ by more than side_step_ratio x the
// prominence, the prominence is at most 0 (<= 0: no side test).
cv::Mat FoldProminence(const cv::Mat& height, const cv::Mat& mask, double pixel_size, double distance,
                       const FoldOptions& options, double side_step_ratio = 0.0);

// One-sided robust spread of a prominence image over mask (m); 0 with fewer than 50 pixels.
double FoldNoise(const cv::Mat& prominence, const cv::Mat& mask);

// Crest pixels of the folds of a height map (garment mask: mask), inside inner_mask.
// other_noise (m, > 0): a second robust noise estimate of the same flat cloth (the relief's,
// ReliefNoise); the smaller one sets the threshold. Each overestimates in its own case: the
// relief's spread grows with the area creases cover (a crumpled real polo: 5.2 mm vs 2.35),
// the prominence's with per-pixel spikes of a sparse single-frame top view (simulated Kinect
// frames: 3-4 mm vs <= 1 mm, every 8-18 mm wrinkle lost).
FoldCrests FindFoldCrests(const cv::Mat& height, const cv::Mat& mask, const cv::Mat& inner_mask,
                          double pixel_size, const FoldOptions& options, double other_noise = 0.0);

// Keeps the blobs of region (CV_8U 0/255, in place) that contain at least one crest pixel;
// returns the blobs kept. The shared "is it a fold" decision of every detector.
int ApplyFoldGate(cv::Mat& region, const cv::Mat& crests);

}  // namespace ironkit
