// From the descriptor image to the wrinkle region (paper II-A, eq. 6): closing of the mask
// with a larger erosion, contour, normalisation, L_t < v < H_t, minimum blob area.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "perception/perception_options.h"

namespace ironkit {

struct Region {
  cv::Mat inner_mask;        // CV_8U 0/255
  std::vector<cv::Point> contour;  // largest external contour of inner_mask
  cv::Mat normalized;        // CV_32F (NaN outside inner mask / where no value)
  cv::Mat region;            // CV_8U 0/255: thresholded, specks removed, all blobs
  cv::Mat largest_blob;      // CV_8U 0/255: the largest blob, holes filled (path source)
  int blobs = 0;
};

cv::Mat InnerMask(const cv::Mat& mask, const RegionOptions& options);

// Normalised image over the inner mask (or raw values for kNone).
cv::Mat NormalizeOverMask(const cv::Mat& values, const cv::Mat& inner_mask, const RegionOptions& options);

// Pixels of inner_mask with L < v < H, blobs below the minimum area removed.
cv::Mat ThresholdRegion(const cv::Mat& normalized, const cv::Mat& inner_mask, double lower, double upper,
                        int min_blob_pixels, int* blobs = nullptr);

// Inner mask, its contour and the normalised image (the region stage's inputs; region empty).
Region PrepareRegion(const cv::Mat& values, const cv::Mat& mask, const RegionOptions& options);

// PrepareRegion, then L_t < v < H_t and the minimum blob area (no other gate).
Region ExtractWrinkleRegion(const cv::Mat& values, const cv::Mat& mask, double pixel_size,
                            const RegionOptions& options);

// Removes the blobs of `region` (CV_8U 0/255, in place) whose highest relief (CV_32F, m, NaN
// allowed) is below min_relief; returns the number of blobs kept. See
// RegionOptions::min_blob_relief.
int ApplyReliefGate(cv::Mat& region, const cv::Mat& relief, double min_relief);

// Removes the blobs of `region` (in place) with at least max_fraction of their pixels within
// band_px of inner_mask's border; returns the blobs kept. See RegionOptions::edge_band_m.
int ApplyEdgeBandGate(cv::Mat& region, const cv::Mat& inner_mask, double band_px, double max_fraction);

// The one region stage of every detector, used by RunPerception and by the threshold sweep
// (eval/sweep.h) so both make the same region: pixels of inner_mask with lower < v < upper,
// blobs below options.min_blob_area_m2 removed, then the shared no-wrinkle decision (blobs
// whose relief peak is below options.min_blob_relief dropped; skipped when it is 0 or relief
// is empty), then the edge-band gate (blobs along the garment's outline dropped; skipped when
// options.edge_band_m is 0), then the fold gate (blobs without a fold crest of fold_crests
// dropped, perception/fold.h; skipped when options.fold_gate is false or fold_crests is empty).
// Returns CV_8U 0/255; *blobs = the blobs kept.
cv::Mat WrinkleRegion(const cv::Mat& values, const cv::Mat& inner_mask, double lower, double upper,
                      const cv::Mat& relief, double pixel_size, const RegionOptions& options,
                      int* blobs = nullptr, const cv::Mat& fold_crests = cv::Mat());

// The same gates for a region a detector made itself (CV_8U 0/255, no band): its pixels in
// inner_mask, blobs below the minimum area removed, then the relief, edge-band and fold gates.
cv::Mat GateBlobs(const cv::Mat& region, const cv::Mat& inner_mask, const cv::Mat& relief, double pixel_size,
                  const RegionOptions& options, int* blobs = nullptr, const cv::Mat& fold_crests = cv::Mat());

// Filled largest 8-connected blob of a binary image (empty image if none).
cv::Mat LargestBlobFilled(const cv::Mat& binary);

}  // namespace ironkit
