// Issue 22: the shared no-wrinkle decision tells a fold of cloth from a garment's structure,
// on analytic height maps: a layer step, a seam along a step, a band of layers (collar,
// placket, waistband) and a rolled edge are not wrinkles; a fold and a crease reaching the
// outline are.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "perception/detector_height.h"
#include "perception/region.h"

namespace ironkit {
namespace {

constexpr double kPixel = 0.005;
constexpr int kCols = 120, kRows = 80, kMargin = 10;  // 0.6 x 0.4 m garment in a 5 cm border

// Height map of a garment (3 mm above the board, tilted 1 cm over its length) plus the
// structure `extra(x_m, y_m)` in metres; garment coordinates start at the mask's corner.
struct Garment {
  cv::Mat height, mask;
};

Garment MakeGarment(const std::function<double(double, double)>& extra) {
  Garment g;
  g.height = cv::Mat(kRows + 2 * kMargin, kCols + 2 * kMargin, CV_32F,
                     cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  g.mask = cv::Mat::zeros(g.height.size(), CV_8U);
  for (int y = 0; y < kRows; ++y)
    for (int x = 0; x < kCols; ++x) {
      const double xm = (x + 0.5) * kPixel, ym = (y + 0.5) * kPixel;
      g.height.at<float>(y + kMargin, x + kMargin) = static_cast<float>(0.003 + 0.016 * xm + extra(xm, ym));
      g.mask.at<std::uint8_t>(y + kMargin, x + kMargin) = 255;
    }
  return g;
}

// The height detector's region after the shared region stage (relief gate, edge band,
// structure gate), as RunPerception makes it.
cv::Mat WrinklesOf(const Garment& g, const RegionOptions& region = RegionOptions()) {
  const HeightDetectorOptions height;
  const cv::Mat relief = ReliefImage(g.height, g.mask, kPixel, height);
  const cv::Mat own = HysteresisRegion(relief, g.mask, kPixel, height);
  cv::Mat values;
  own.convertTo(values, CV_32F, 1.0 / 255.0);
  const cv::Mat structure = StructureMask(relief, g.mask, kPixel, region, height);
  return WrinkleRegion(values, g.mask, 0.5, 2.0, relief, kPixel, region, nullptr, structure);
}

double RaisedCosine(double d, double width) {
  return std::abs(d) < 0.5 * width ? 0.5 * (1 + std::cos(2 * M_PI * d / width)) : 0.0;
}

// A band of layers with edges that are steps smoothed over about 1 mm (stitched edges).
double Band(double d, double width, double thickness) {
  const double s = 0.001;
  return thickness * 0.5 * (std::tanh((d + 0.5 * width) / s) - std::tanh((d - 0.5 * width) / s));
}

TEST(Structure, LayerStepOfTwoMillimetresIsNotAWrinkle) {
  const Garment g = MakeGarment([](double x, double) { return x > 0.3 ? 0.002 : 0.0; });
  EXPECT_EQ(cv::countNonZero(WrinklesOf(g)), 0);
}

TEST(Structure, SeamRidgeAlongAStepIsNotAWrinkle) {
  // A flat-felled seam: 2 mm step (one more layer) with a 2 mm ridge of 3 mm sigma on it.
  const Garment g = MakeGarment([](double x, double) {
    const double d = x - 0.3;
    return (d > 0 ? 0.002 : 0.0) + 0.002 * std::exp(-d * d / (2 * 0.003 * 0.003));
  });
  EXPECT_EQ(cv::countNonZero(WrinklesOf(g)), 0);
}

TEST(Structure, FoldOfGivenHeightAndWidthIsFound) {
  // A fold 3 cm wide and 8 mm high across the garment: found along its whole length, about
  // its visible width (relief >= 0.4 x peak: 0.56 x 3 cm ~ 1.7 cm ~ 3-4 px).
  const Garment g = MakeGarment([](double, double y) { return 0.008 * RaisedCosine(y - 0.2, 0.03); });
  const cv::Mat w = WrinklesOf(g);
  const int pixels = cv::countNonZero(w);
  EXPECT_GE(pixels, 3 * kCols);
  EXPECT_LE(pixels, 6 * kCols);
}

TEST(Structure, BandOfLayersIsNotAWrinkle) {
  // A placket: 3 cm wide, 4 layers (6 mm), across the middle of the garment. Without the
  // structure gate the height detector finds it (that is today's behaviour).
  const Garment g = MakeGarment([](double, double y) { return Band(y - 0.2, 0.03, 0.006); });
  RegionOptions off;
  off.max_top_fraction = 1;
  off.outline_reach = 0;
  EXPECT_GT(cv::countNonZero(WrinklesOf(g, off)), 2 * kCols);
  EXPECT_EQ(cv::countNonZero(WrinklesOf(g)), 0);
}

TEST(Structure, FoldBesideABandIsFound) {
  // A collar band and, 10 cm away, a fold: only the fold is a wrinkle.
  const Garment g = MakeGarment([](double, double y) {
    return Band(y - 0.08, 0.04, 0.008) + 0.010 * RaisedCosine(y - 0.25, 0.03);
  });
  const cv::Mat w = WrinklesOf(g);
  int on_band = 0, on_fold = 0;
  for (int y = 0; y < w.rows; ++y)
    for (int x = 0; x < w.cols; ++x) {
      if (!w.at<std::uint8_t>(y, x)) continue;
      const double ym = (y - kMargin + 0.5) * kPixel;
      if (std::abs(ym - 0.08) < 0.04) ++on_band;
      if (std::abs(ym - 0.25) < 0.03) ++on_fold;
    }
  EXPECT_EQ(on_band, 0);
  EXPECT_GE(on_fold, 3 * kCols);
}

TEST(Structure, RolledEdgeAlongTheOutlineIsNotAWrinkle) {
  // A hem rolled over along one long edge: a rounded ridge 3 cm wide, 10 mm high, its crest
  // 1.5 cm inside the outline. Today's 1.5 cm edge band kept it (less than 60 % inside).
  const Garment g = MakeGarment([](double, double y) { return 0.010 * RaisedCosine(y - 0.015, 0.06); });
  RegionOptions off;
  off.outline_reach = 0;
  EXPECT_GT(cv::countNonZero(WrinklesOf(g, off)), 0);
  EXPECT_EQ(cv::countNonZero(WrinklesOf(g)), 0);
}

TEST(Structure, CreaseReachingTheOutlineIsFound) {
  // A crease across the short side, from outline to outline: it touches the outline at its
  // ends only.
  const Garment g = MakeGarment([](double x, double) { return 0.010 * RaisedCosine(x - 0.3, 0.03); });
  EXPECT_GE(cv::countNonZero(WrinklesOf(g)), 3 * (kRows - 12));
}

TEST(Structure, OptionsAreChecked) {
  RegionOptions o;
  EXPECT_NO_THROW(o.Check());
  o.max_top_fraction = 0;
  EXPECT_THROW(o.Check(), Error);
  o = RegionOptions();
  o.outline_reach = -0.01;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace ironkit
