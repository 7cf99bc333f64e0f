// The "height" detector on analytic ridges of known width and height: narrow, wide, shallow,
// bent; flat cloth gives exactly no wrinkle.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "perception/detector_height.h"
#include "perception/pipeline.h"
#include "test_scenes.h"

namespace ironkit {
namespace {

constexpr double kPixel = 0.005;

// A 0.5 x 0.3 m height map with a Gaussian ridge along `centre_row(col)`, on a board that is
// tilted by 1 cm over its length (the base must follow it).
struct RidgeImage {
  cv::Mat height, mask, truth;
};

RidgeImage MakeRidgeImage(double peak, double sigma, double bend_amplitude = 0.0) {
  RidgeImage r;
  const int cols = 100, rows = 60;
  r.height = cv::Mat(rows, cols, CV_32F);
  r.mask = cv::Mat(rows, cols, CV_8U, cv::Scalar(255));
  r.truth = cv::Mat::zeros(rows, cols, CV_8U);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      const double xm = x * kPixel, ym = y * kPixel;
      const double centre = 0.15 + bend_amplitude * std::sin(2 * M_PI * xm / 0.5);
      const bool along = x >= 20 && x < 80;
      const double d = ym - centre;
      const double h = along ? peak * std::exp(-d * d / (2 * sigma * sigma)) : 0.0;
      r.height.at<float>(y, x) = static_cast<float>(0.003 + 0.02 * xm + h);
      if (along && h >= 0.3 * peak) r.truth.at<std::uint8_t>(y, x) = 255;
    }
  return r;
}

double Jaccard(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 1.0;
}

struct RidgeCase {
  const char* name;
  double peak, sigma, bend;
};

void PrintTo(const RidgeCase& c, std::ostream* os) { *os << c.name; }

class HeightRidge : public ::testing::TestWithParam<RidgeCase> {};

TEST_P(HeightRidge, RegionMatchesTheVisibleRidge) {
  const RidgeCase c = GetParam();
  const RidgeImage img = MakeRidgeImage(c.peak, c.sigma, c.bend);
  HeightDetectorOptions o;
  o.extent_fraction = 0.3;
  const cv::Mat relief = ReliefImage(img.height, img.mask, kPixel, o);
  // The relief at the crest recovers the ridge height (the tilt is removed by the base),
  // attenuated by the relief smoothing: a Gaussian cross-section of sigma s blurred by a
  // Gaussian of sigma g peaks at h s / sqrt(s^2 + g^2).
  double max_relief = 0;
  cv::minMaxLoc(relief, nullptr, &max_relief, nullptr, nullptr, img.mask);
  const double expected = c.peak * c.sigma / std::hypot(c.sigma, o.relief_smoothing);
  EXPECT_NEAR(max_relief, expected, 0.15 * expected) << c.name;
  const cv::Mat region = HysteresisRegion(relief, img.mask, o);
  EXPECT_GT(Jaccard(region, img.truth), 0.6) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Ridges, HeightRidge,
                         ::testing::Values(RidgeCase{"narrow", 0.012, 0.004, 0.0},
                                           RidgeCase{"wide", 0.015, 0.012, 0.0},
                                           RidgeCase{"shallow", 0.006, 0.008, 0.0},
                                           RidgeCase{"bent", 0.012, 0.007, 0.04}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(HeightDetector, FlatTiltedClothHasNoRegion) {
  const RidgeImage img = MakeRidgeImage(0.0, 0.01);
  cv::Mat noisy = img.height.clone();
  cv::Mat noise(noisy.size(), CV_32F);
  cv::randn(noise, 0.0, 0.0008);
  noisy += noise;
  const cv::Mat relief = ReliefImage(noisy, img.mask, kPixel, HeightDetectorOptions());
  EXPECT_EQ(cv::countNonZero(HysteresisRegion(relief, img.mask, HeightDetectorOptions())), 0);
}

TEST(HeightDetector, BelowTheSeedHeightIsNotAWrinkle) {
  const RidgeImage img = MakeRidgeImage(0.002, 0.008);  // 2 mm < seed 5 mm (the default seed_height)
  const cv::Mat relief = ReliefImage(img.height, img.mask, kPixel, HeightDetectorOptions());
  EXPECT_EQ(cv::countNonZero(HysteresisRegion(relief, img.mask, HeightDetectorOptions())), 0);
}

TEST(HeightDetector, OptionsAreChecked) {
  HeightDetectorOptions o;
  EXPECT_NO_THROW(o.Check());
  o.extent_fraction = 1.5;
  EXPECT_THROW(o.Check(), Error);
}

TEST(HeightDetector, PipelinePathOnRidgeAndFlatIsZero) {
  testing::RidgeSpec ridge;
  ridge.y = -0.04;
  PerceptionOptions o;
  o.detector = "height";
  const PerceptionResult r = RunPerception(testing::MakeBoardScene({ridge}, 0.003, 0.0005), o);
  ASSERT_EQ(r.status, PerceptionStatus::kOk) << r.message;
  for (const auto& p : r.path_scan) EXPECT_LT(std::abs(p.y() - ridge.y), 0.015);
  const PerceptionResult flat = RunPerception(testing::MakeBoardScene({}, 0.003, 0.0005), o);
  EXPECT_EQ(flat.status, PerceptionStatus::kNoWrinkles);
  EXPECT_EQ(flat.wrinkleness, 0.0);
}

}  // namespace
}  // namespace ironkit
