// "height": a wrinkle detector beyond the paper, designed from the failure modes of WiLD's
// min-max thresholds (issue 7): it measures what a person sees as a wrinkle, the cloth's
// height above the locally flat cloth, on an absolute (metric) scale that does not depend on
// the scan's extremes.
//   1. top-view height map (highest point per pixel), holes filled from their neighbours;
//   2. base surface = morphological opening with a disc wider than a wrinkle (the lower
//      envelope: ridges narrower than the disc vanish, the board's curvature and tilt stay),
//      then Gaussian-smoothed;
//   3. relief = height - base;
//   4. seeds: the crests of folds (perception/fold.h, issue 22: the cloth rises and falls
//      again on both sides, is peaked and elongated; a layer edge, a pocket or a waistband is a
//      step and seeds nothing); each crest pixel grows its own extent, the pixels within
//      extent_reach of it whose relief is >= extent_fraction x the relief at that crest pixel,
//      connected to the crest. Crossing creases of different heights are two wrinkles, each
//      with its own width. Flat cloth and noise seed nothing, so wrinkleness is exactly 0 on
//      flat garments.
//      fold_seeds = false: issue 7's rule, a blob exists where relief >= seed_height and its
//      extent is the connected region where relief >= extent_fraction x the blob's peak.
#pragma once

#include <opencv2/core.hpp>

#include "perception/fold.h"

namespace ironkit {

struct DetectorInfo;

struct HeightDetectorOptions {
  // Disc diameter of the opening: wider than the widest wrinkle expected (synthetic and real
  // shirt wrinkles are 2-6 cm wide), narrower than the garment.
  double base_diameter = 0.10;  // m
  double base_smoothing = 0.01;  // m, Gaussian sigma applied to the base
  double relief_smoothing = 0.004;  // m, Gaussian sigma on the relief (sensor noise)
  // m; a wrinkle must rise at least this much above the cloth. Tuned on datasets/tune
  // (sweep 0.003-0.006: 0.003 lets sensor noise seed blobs, 0.004-0.006 is a plateau; the
  // middle of the plateau is kept).
  double seed_height = 0.005;
  double extent_fraction = 0.4;  // of each blob's peak relief; tuned on datasets/tune (0.2-0.5 swept)
  // Seeds from the fold test (true, issue 22, the default) or from the relief alone (false,
  // issue 7; see RegionOptions::fold_gate for the figures).
  bool fold_seeds = true;
  // m: how far from its crest a fold's extent reaches (half the widest fold, 6 cm); a false
  // extent cannot creep over the garment through low relief.
  double extent_reach = 0.03;
  void Check() const;
};

// Relief image (CV_32F, m; NaN outside mask) of a height map (CV_32F, NaN where empty).
cv::Mat ReliefImage(const cv::Mat& height, const cv::Mat& mask, double pixel_size,
                    const HeightDetectorOptions& options);

// Robust noise of a relief image over mask (CV_8U): 1.4826 x the median absolute deviation
// from the median, in m. Wrinkles cover a minority of a garment, so this measures the flat
// cloth: sensor noise, fusion ripple, terry or knit texture. 0 when fewer than 50 pixels.
double ReliefNoise(const cv::Mat& relief, const cv::Mat& mask);

// Wrinkle region (CV_8U 0/255) of fold_seeds = false, from a relief image, inside inner_mask.
cv::Mat HysteresisRegion(const cv::Mat& relief, const cv::Mat& inner_mask, const HeightDetectorOptions& options);

// Wrinkle region (CV_8U 0/255) of fold_seeds = true: every crest pixel's own extent (see 4.
// above); crests and threshold from FindFoldCrests on the same grid.
cv::Mat FoldExtentRegion(const cv::Mat& relief, const cv::Mat& inner_mask, const FoldCrests& folds,
                         double pixel_size, const HeightDetectorOptions& options);

DetectorInfo HeightDetector();

}  // namespace ironkit
