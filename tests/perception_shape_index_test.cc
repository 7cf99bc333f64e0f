// Shape index of analytic height maps: ridge 0.5, cap 1, saddle 0, cup -1 (Koenderink).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "core/check.h"
#include "perception/detector_shape_index.h"
#include "perception/detectors.h"
#include "perception/options_json.h"

namespace ironkit {
namespace {

constexpr double kPixel = 0.005;  // m
constexpr int kSize = 41;

// Height map h(x, y) with x along columns and y up along rows (row 0 = largest y).
cv::Mat HeightMap(const std::function<double(double, double)>& h) {
  cv::Mat m(kSize, kSize, CV_32F);
  for (int r = 0; r < kSize; ++r)
    for (int c = 0; c < kSize; ++c) {
      const double x = (c - kSize / 2) * kPixel, y = (kSize / 2 - r) * kPixel;
      m.at<float>(r, c) = static_cast<float>(h(x, y));
    }
  return m;
}

double CentreSi(const cv::Mat& height) {
  const cv::Mat mask(kSize, kSize, CV_8U, cv::Scalar(255));
  const cv::Mat shown = ShapeIndexImage(height, mask, kPixel, ShapeIndexOptions{});
  return 2.0 * shown.at<float>(kSize / 2, kSize / 2) - 1.0;  // back from (SI + 1) / 2
}

TEST(ShapeIndex, AnalyticSurfaces) {
  const double R = 0.05;  // curvature 20 /m, well above the 5 /m curvedness floor
  EXPECT_NEAR(CentreSi(HeightMap([&](double x, double) { return -x * x / (2 * R); })), 0.5, 1e-3);
  EXPECT_NEAR(CentreSi(HeightMap([&](double, double y) { return -y * y / (2 * R); })), 0.5, 1e-3);
  EXPECT_NEAR(CentreSi(HeightMap([&](double x, double y) { return -(x * x + y * y) / (2 * R); })), 1.0, 1e-3);
  EXPECT_NEAR(CentreSi(HeightMap([&](double x, double y) { return (x * x - y * y) / (2 * R); })), 0.0, 1e-3);
  EXPECT_NEAR(CentreSi(HeightMap([&](double x, double y) { return (x * x + y * y) / (2 * R); })), -1.0, 1e-3);
  // A rotated ridge (along the diagonal) is still a ridge: the mixed derivative matters.
  EXPECT_NEAR(CentreSi(HeightMap([&](double x, double y) {
                const double u = (x - y) / std::sqrt(2.0);
                return -u * u / (2 * R);
              })),
              0.5, 1e-3);
}

TEST(ShapeIndex, FlatAndMaskedPixelsHaveNoValue) {
  const cv::Mat flat = HeightMap([](double, double) { return 0.003; });
  cv::Mat mask(kSize, kSize, CV_8U, cv::Scalar(255));
  EXPECT_TRUE(std::isnan(ShapeIndexImage(flat, mask, kPixel, {}).at<float>(kSize / 2, kSize / 2)));
  const cv::Mat ridge = HeightMap([](double x, double) { return -x * x / 0.1; });
  mask.at<std::uint8_t>(kSize / 2, kSize / 2) = 0;
  EXPECT_TRUE(std::isnan(ShapeIndexImage(ridge, mask, kPixel, {}).at<float>(kSize / 2, kSize / 2)));
}

TEST(ShapeIndex, HolesAreBridgedByNormalisedConvolution) {
  cv::Mat ridge = HeightMap([](double x, double) { return -x * x / 0.1; });
  for (int r = kSize / 2 - 1; r <= kSize / 2 + 1; ++r) ridge.at<float>(r, kSize / 2) = NAN;
  const cv::Mat mask(kSize, kSize, CV_8U, cv::Scalar(255));
  const float v = ShapeIndexImage(ridge, mask, kPixel, {}).at<float>(kSize / 2, kSize / 2);
  // Zero-order normalised convolution is not exact on a quadratic with missing samples
  // (measured 0.465 here), but the pixel stays a ridge, far from a cap (1) or a saddle (0).
  EXPECT_NEAR(2.0 * v - 1.0, 0.5, 0.05);
}

TEST(ShapeIndex, OptionsAndRegistry) {
  EXPECT_NO_THROW(ShapeIndexOptions{}.Check());
  ShapeIndexOptions bad;
  bad.sigma = 0;
  EXPECT_THROW(bad.Check(), Error);
  const DetectorInfo* d = FindDetector("shape_index");
  ASSERT_NE(d, nullptr);
  EXPECT_TRUE(d->IsTopView());
  // Li et al.'s band is the detector's literature value; the registry holds the band chosen
  // on datasets/tune, with its provenance (issue 12 item 6).
  EXPECT_NEAR(ShapeIndexDetector().lower_threshold, 0.4375, 1e-12);  // SI -0.125
  EXPECT_NEAR(ShapeIndexDetector().upper_threshold, 0.8125, 1e-12);  // SI 0.625
  EXPECT_EQ(d->tuned_split, "datasets/tune");
}

// Issue 12 item 11: the options are part of PerceptionOptions (--print-options, --set).
TEST(ShapeIndex, OptionsArePrintedAndSettable) {
  const nlohmann::json j = ToJson(PerceptionOptions{});
  ASSERT_TRUE(j.contains("shape_index")) << j.dump();
  EXPECT_DOUBLE_EQ(j["shape_index"]["sigma"].get<double>(), ShapeIndexOptions{}.sigma);
  const PerceptionOptions o = ApplySetting("shape_index.min_curvedness=7.5", PerceptionOptions{});
  EXPECT_DOUBLE_EQ(o.shape_index.min_curvedness, 7.5);
  EXPECT_THROW(ApplySetting("shape_index.sigma=0", PerceptionOptions{}).Check(), Error);
}

}  // namespace
}  // namespace ironkit
