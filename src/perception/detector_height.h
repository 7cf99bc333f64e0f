// "height": a wrinkle detector beyond the paper, designed from the failure modes of WiLD's
// min-max thresholds (issue 7): it measures what a person sees as a wrinkle, the cloth's
// height above the locally flat cloth, on an absolute (metric) scale that does not depend on
// the scan's extremes.
//   1. top-view height map (highest point per pixel), holes filled from their neighbours;
//   2. base surface = morphological opening with a disc wider than a wrinkle (the lower
//      envelope: ridges narrower than the disc vanish, the board's curvature and tilt stay),
//      then Gaussian-smoothed;
//   3. relief = height - base;
//   4. hysteresis per wrinkle: a blob exists where relief >= seed_height (absolute: flat cloth
//      and sensor noise never reach it, so wrinkleness is exactly 0 on flat garments); its
//      extent is the connected region where relief >= extent_fraction x the pixel's own peak
//      (the highest relief within peak_radius), which follows the visible wrinkle whatever its
//      height or width (narrow, wide, shallow, bent) and keeps crossing creases of different
//      heights as two wrinkles (issue 22).
#pragma once

#include <opencv2/core.hpp>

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
  double extent_fraction = 0.4;  // of each pixel's own peak relief; tuned on datasets/tune (0.2-0.5 swept)
  // m; a pixel's own peak is the highest relief within this distance (issue 22): about the
  // half width of a wide wrinkle (2-6 cm wide), so a flank sees its own crest while a taller
  // crease crossing or running beside it farther away does not raise its bar. For a Gaussian
  // cross-section of sigma s the extent ends exactly at the extent_fraction level while
  // peak_radius >= 1.35 s, at 0.3 of the peak for peak_radius = 0.8 s. 4 cm: on the real
  // CloPeMa frames 2 cm let flat cloth near creases join them (polo false area 430 vs 398
  // cm^2, flat trousers 395 vs 365 cm^2, scored against the a22lab blind traces).
  double peak_radius = 0.04;
  void Check() const;
};

// Relief image (CV_32F, m; NaN outside mask) of a height map (CV_32F, NaN where empty).
cv::Mat ReliefImage(const cv::Mat& height, const cv::Mat& mask, double pixel_size,
                    const HeightDetectorOptions& options);

// Robust noise of a relief image over mask (CV_8U): 1.4826 x the median absolute deviation
// from the median, in m. Wrinkles cover a minority of a garment, so this measures the flat
// cloth: sensor noise, fusion ripple, terry or knit texture. 0 when fewer than 50 pixels.
double ReliefNoise(const cv::Mat& relief, const cv::Mat& mask);

// Pixel noise of a top-view height map (CV_32F, m, NaN where empty) over mask: 1.4826 x the
// median absolute second difference along rows and columns, / sqrt(1.5) (white noise of sigma
// s has second differences of sigma 1.22 s). A smooth fold of sigma w and height h adds
// h p^2 / (2 w^2) at its crest only (p the pixel size), so on a creased garment this stays the
// sensor's noise. 0 when fewer than 50 triples.
double HeightNoise(const cv::Mat& height, const cv::Mat& mask);

// Wrinkle region (CV_8U 0/255) from a relief image (pixels of pixel_size m), inside
// inner_mask: the pixels whose relief is at least extent_fraction of their own peak (the
// highest relief within peak_radius) and at least extent_fraction x seed_height, in connected
// pieces that hold a seed (relief >= seed_height).
cv::Mat HysteresisRegion(const cv::Mat& relief, const cv::Mat& inner_mask, double pixel_size,
                         const HeightDetectorOptions& options);

DetectorInfo HeightDetector();

}  // namespace ironkit
