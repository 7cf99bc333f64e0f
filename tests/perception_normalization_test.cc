// Min-max normalisation where it is not the identity (issue 12 item 7): NormalizeOverMask
// with a real range, the span floor (min_normalization_span) and the authors' whole-image
// maximum (authors_min_max), each against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "perception/region.h"

namespace ironkit {
namespace {

// 1 x 4 image: values 2, 4, 6 inside the mask, 10 outside it.
struct Row {
  cv::Mat values = (cv::Mat_<float>(1, 4) << 2.f, 4.f, 6.f, 10.f);
  cv::Mat mask = (cv::Mat_<std::uint8_t>(1, 4) << 255, 255, 255, 0);
};

TEST(NormalizeOverMask, MinMaxOverTheMask) {
  Row r;
  RegionOptions o;
  o.min_normalization_span = 0.0;  // the paper's pure min-max
  const cv::Mat n = NormalizeOverMask(r.values, r.mask, o);
  EXPECT_FLOAT_EQ(n.at<float>(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(n.at<float>(0, 1), 0.5f);
  EXPECT_FLOAT_EQ(n.at<float>(0, 2), 1.0f);
  EXPECT_TRUE(std::isnan(n.at<float>(0, 3)));  // outside the mask
  // The default span floor (0.05) is below this span (4): the same values.
  const cv::Mat d = NormalizeOverMask(r.values, r.mask, RegionOptions{});
  EXPECT_FLOAT_EQ(d.at<float>(0, 1), 0.5f);
}

TEST(NormalizeOverMask, SpanFloorKeepsASmallRangeNearOne) {
  // Span 0.01 < floor 0.05: v' = 1 - (max - v) / 0.05.
  const cv::Mat values = (cv::Mat_<float>(1, 3) << 0.10f, 0.105f, 0.11f);
  const cv::Mat mask = (cv::Mat_<std::uint8_t>(1, 3) << 255, 255, 255);
  RegionOptions o;
  o.min_normalization_span = 0.05;
  const cv::Mat n = NormalizeOverMask(values, mask, o);
  EXPECT_NEAR(n.at<float>(0, 0), 1.0 - 0.01 / 0.05, 1e-5);  // 0.8
  EXPECT_NEAR(n.at<float>(0, 1), 1.0 - 0.005 / 0.05, 1e-5);  // 0.9
  EXPECT_NEAR(n.at<float>(0, 2), 1.0, 1e-6);
  // Pure min-max stretches the same noise to [0, 1].
  o.min_normalization_span = 0.0;
  EXPECT_NEAR(NormalizeOverMask(values, mask, o).at<float>(0, 0), 0.0, 1e-6);
}

TEST(NormalizeOverMask, AuthorsMaximumOverTheWholeImage) {
  Row r;
  RegionOptions o;
  o.min_normalization_span = 0.0;
  o.authors_min_max = true;  // min over the mask (2), max over the image (10)
  const cv::Mat n = NormalizeOverMask(r.values, r.mask, o);
  EXPECT_FLOAT_EQ(n.at<float>(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(n.at<float>(0, 1), 0.25f);
  EXPECT_FLOAT_EQ(n.at<float>(0, 2), 0.5f);
  EXPECT_TRUE(std::isnan(n.at<float>(0, 3)));
}

TEST(NormalizeOverMask, NoneKeepsRawValuesAndNanIsSkipped) {
  Row r;
  r.values.at<float>(0, 1) = std::nanf("");
  RegionOptions o;
  o.normalization = RegionOptions::Normalization::kNone;
  const cv::Mat n = NormalizeOverMask(r.values, r.mask, o);
  EXPECT_FLOAT_EQ(n.at<float>(0, 0), 2.0f);
  EXPECT_TRUE(std::isnan(n.at<float>(0, 1)));
  EXPECT_FLOAT_EQ(n.at<float>(0, 2), 6.0f);
  // A NaN does not poison min-max: 2 -> 0, 6 -> 1.
  o.normalization = RegionOptions::Normalization::kMinMax;
  o.min_normalization_span = 0.0;
  const cv::Mat m = NormalizeOverMask(r.values, r.mask, o);
  EXPECT_FLOAT_EQ(m.at<float>(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(m.at<float>(0, 2), 1.0f);
}

}  // namespace
}  // namespace ironkit
