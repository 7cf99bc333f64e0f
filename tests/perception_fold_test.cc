// The fold test (perception/fold.h) on analytic height maps: a fold rises and falls again on
// both sides; a step, a flat-topped band and noise are not folds; crossing folds of different
// heights are two wrinkles, each with its own extent.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "core/check.h"
#include "perception/detector_height.h"
#include "perception/fold.h"
#include "perception/region.h"

namespace ironkit {
namespace {

constexpr double kPixel = 0.005;
constexpr int kSize = 120;  // 0.6 x 0.6 m garment

// Raised-cosine fold of full base width `width` and height `height` at distance d from its
// centre line (the synthetic generator's cross-section).
double Fold(double d, double height, double width) {
  return std::abs(d) < width / 2 ? height * 0.5 * (1 + std::cos(2 * M_PI * d / width)) : 0.0;
}

cv::Mat Flat() { return cv::Mat(kSize, kSize, CV_32F, cv::Scalar(0.003f)); }
cv::Mat FullMask() { return cv::Mat(kSize, kSize, CV_8U, cv::Scalar(255)); }

// Adds a horizontal (row = const) or vertical fold through the image centre.
void AddFold(cv::Mat& h, bool horizontal, double height, double width) {
  for (int y = 0; y < h.rows; ++y)
    for (int x = 0; x < h.cols; ++x) {
      const double d = ((horizontal ? y : x) - kSize / 2) * kPixel;
      h.at<float>(y, x) += static_cast<float>(Fold(d, height, width));
    }
}

FoldCrests Crests(const cv::Mat& h, const FoldOptions& o = FoldOptions()) {
  return FindFoldCrests(h, FullMask(), FullMask(), kPixel, o);
}

cv::Mat HeightRegion(const cv::Mat& h) {
  const HeightDetectorOptions o;
  const cv::Mat relief = ReliefImage(h, FullMask(), kPixel, o);
  return FoldExtentRegion(relief, FullMask(), Crests(h), kPixel, o);
}

// Pixels of region in the columns (or rows) farther than `clear` from the image centre, on
// the band of the fold that runs along them.
int PixelsAway(const cv::Mat& region, bool along_rows, double clear) {
  int n = 0;
  for (int y = 0; y < region.rows; ++y)
    for (int x = 0; x < region.cols; ++x) {
      const int along = along_rows ? x : y, across = along_rows ? y : x;
      if (std::abs(along - kSize / 2) * kPixel > clear && std::abs(across - kSize / 2) * kPixel < 0.03 &&
          region.at<std::uint8_t>(y, x))
        ++n;
    }
  return n;
}

TEST(FoldTest, AFoldHasACrestAlongItsLength) {
  cv::Mat h = Flat();
  AddFold(h, true, 0.008, 0.04);
  const FoldCrests f = Crests(h);
  EXPECT_EQ(f.threshold, FoldOptions().min_prominence);  // noise-free: the floor
  // The crest follows the centre row across the whole garment (both flanks on the cloth).
  int on_centre = 0;
  for (int x = 0; x < kSize; ++x) on_centre += f.crests.at<std::uint8_t>(kSize / 2, x) != 0;
  EXPECT_GE(on_centre, kSize - 2 * static_cast<int>(std::ceil(0.02 / kPixel)) - 2);
  // Prominence at the crest = the fold's height minus what its flanks keep at 2 cm (0 for a
  // 4 cm fold), lowered by the 4 mm smoothing of the height map (measured 13 %).
  const double expected = 0.008 - Fold(0.02, 0.008, 0.04);
  EXPECT_LT(f.prominence.at<float>(kSize / 2, kSize / 2), expected);
  EXPECT_GT(f.prominence.at<float>(kSize / 2, kSize / 2), 0.8 * expected);
}

TEST(FoldTest, AStepIsNotAFold) {
  // A layer edge: a 12 cm pocket 4 mm thick, rising and staying.
  cv::Mat h = Flat();
  for (int y = 0; y < kSize; ++y)
    for (int x = kSize / 2; x < kSize; ++x) h.at<float>(y, x) += 0.004f;
  EXPECT_EQ(cv::countNonZero(Crests(h).crests), 0);
}

TEST(FoldTest, AFlatToppedBandIsNotAFold) {
  // A placket or collar band: a 3 cm flat top, 8 mm thick, 5 mm ramps (3.5-4 cm across).
  cv::Mat h = Flat();
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double d = std::abs((x - kSize / 2) * kPixel);
      h.at<float>(y, x) += static_cast<float>(d < 0.015 ? 0.008 : d < 0.02 ? 0.008 * (0.02 - d) / 0.005 : 0.0);
    }
  // The default per-piece test (min_crest_peak_ratio) rejects it, as does the per-pixel one.
  EXPECT_EQ(cv::countNonZero(Crests(h).crests), 0);
  FoldOptions per_pixel;
  per_pixel.min_crest_peak_ratio = 0;
  per_pixel.min_peak_ratio = 0.15;
  EXPECT_EQ(cv::countNonZero(Crests(h, per_pixel).crests), 0);
  // With both peak tests off the band is a "fold": the tests are what reject it.
  FoldOptions off;
  off.min_crest_peak_ratio = 0;
  EXPECT_GT(cv::countNonZero(Crests(h, off).crests), 0);
}

TEST(FoldTest, AWideRoundFoldIsPeakedAsAPiece) {
  // A 6 cm wide fold (the widest the far distance sees): its crest pieces pass the per-piece
  // peak test, although its flanks' pixels are barely peaked at 1 cm.
  cv::Mat h = Flat();
  AddFold(h, true, 0.008, 0.06);
  FoldOptions off;
  off.min_crest_peak_ratio = 0;
  const int without = cv::countNonZero(Crests(h, off).crests);
  ASSERT_GT(without, 0);
  EXPECT_EQ(cv::countNonZero(Crests(h).crests), without);
}

TEST(FoldTest, TheRoundedEdgeOfAFoldedOverLayerIsNotAFold) {
  // A blanket folded over: the top layer stands 6 mm higher and its turned edge bulges 5 mm
  // above it (a Gaussian of sigma 6 mm at the edge): it rises, falls a little and stays.
  cv::Mat h = Flat();
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double d = (x - kSize / 2) * kPixel;
      h.at<float>(y, x) += static_cast<float>((d >= 0 ? 0.006 : 0.006 * std::exp(-d * d / (2 * 0.003 * 0.003))) +
                                              0.005 * std::exp(-d * d / (2 * 0.006 * 0.006)));
    }
  EXPECT_EQ(cv::countNonZero(Crests(h).crests), 0);
  FoldOptions o;
  o.max_side_step_ratio = 0;  // without the side test the bulge is a "fold"
  EXPECT_GT(cv::countNonZero(Crests(h, o).crests), 0);
}

TEST(FoldTest, NoiseRaisesTheThresholdAndSeedsNothing) {
  cv::Mat h = Flat(), noise(kSize, kSize, CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.005);  // a noisy single depth frame
  h += noise;
  const FoldCrests f = Crests(h);
  EXPECT_GT(f.threshold, FoldOptions().min_prominence);
  EXPECT_NEAR(f.threshold, FoldOptions().noise_factor * f.noise, 1e-9);
  EXPECT_EQ(cv::countNonZero(f.crests), 0);
}

TEST(FoldTest, ShortBumpsAreNotCreases) {
  // A button-sized bump (1.5 cm across) rises and falls but is not elongated.
  cv::Mat h = Flat();
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double d = std::hypot((x - kSize / 2) * kPixel, (y - kSize / 2) * kPixel);
      h.at<float>(y, x) += static_cast<float>(Fold(d, 0.008, 0.015));
    }
  EXPECT_EQ(cv::countNonZero(Crests(h).crests), 0);
}

TEST(FoldTest, CrossingFoldsOfDifferentHeightsAreBothFound) {
  // 15 mm and 6 mm, 5 cm wide, crossing at the centre (issue 22's 15 and 6 mm, sigma 8 mm,
  // have about this width).
  cv::Mat low_alone = Flat(), crossing = Flat();
  AddFold(low_alone, false, 0.006, 0.05);
  AddFold(crossing, true, 0.015, 0.05);
  AddFold(crossing, false, 0.006, 0.05);
  cv::Mat high_alone = Flat();
  AddFold(high_alone, true, 0.015, 0.05);
  const int low_ref = PixelsAway(HeightRegion(low_alone), false, 0.06);
  const int high_ref = PixelsAway(HeightRegion(high_alone), true, 0.06);
  ASSERT_GT(low_ref, 100);
  ASSERT_GT(high_ref, 100);
  const cv::Mat both = HeightRegion(crossing);
  EXPECT_NEAR(PixelsAway(both, false, 0.06), low_ref, 0.1 * low_ref);
  EXPECT_NEAR(PixelsAway(both, true, 0.06), high_ref, 0.1 * high_ref);
  // The whole-component rule of issue 7 judged the low fold against the tall one's peak.
  HeightDetectorOptions old;
  old.fold_seeds = false;
  const cv::Mat relief = ReliefImage(crossing, FullMask(), kPixel, old);
  EXPECT_LT(PixelsAway(HysteresisRegion(relief, FullMask(), old), false, 0.06), 0.5 * low_ref);
}

TEST(FoldTest, TheGateKeepsBlobsWithACrestOnly) {
  cv::Mat region = cv::Mat::zeros(kSize, kSize, CV_8U), crests = cv::Mat::zeros(kSize, kSize, CV_8U);
  region(cv::Rect(10, 10, 20, 5)).setTo(255);
  region(cv::Rect(60, 60, 20, 5)).setTo(255);
  crests.at<std::uint8_t>(12, 15) = 255;
  EXPECT_EQ(ApplyFoldGate(region, crests), 1);
  EXPECT_EQ(cv::countNonZero(region), 100);
  EXPECT_EQ(region.at<std::uint8_t>(62, 70), 0);
}

TEST(FoldTest, OptionsAreChecked) {
  FoldOptions o;
  EXPECT_NO_THROW(o.Check());
  o.far_distance = o.near_distance;
  EXPECT_THROW(o.Check(), Error);
  o = FoldOptions();
  o.min_prominence = 0;
  EXPECT_THROW(o.Check(), Error);
  o = FoldOptions();
  o.min_crest_peak_ratio = 1.5;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace ironkit
