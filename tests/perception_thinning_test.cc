// ThinZhangSuen against OpenCV's cv::ximgproc::thinning (THINNING_ZHANGSUEN), which the
// perception used before: the same pixels on shapes, noise, grey levels and image borders.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>
#include <random>

#include "core/check.h"
#include "perception/thinning.h"

namespace {

cv::Mat OpenCvThinning(const cv::Mat& binary) {
  cv::Mat out;
  cv::ximgproc::thinning(binary, out, cv::ximgproc::THINNING_ZHANGSUEN);
  return out;
}

void ExpectSame(const cv::Mat& binary, const std::string& what) {
  const cv::Mat ours = ironkit::ThinZhangSuen(binary);
  const cv::Mat theirs = OpenCvThinning(binary);
  ASSERT_EQ(ours.type(), CV_8UC1);
  ASSERT_EQ(ours.size(), theirs.size());
  EXPECT_EQ(cv::countNonZero(ours != theirs), 0) << what << ": " << cv::countNonZero(ours) << " vs "
                                                 << cv::countNonZero(theirs) << " skeleton pixels";
}

TEST(Thinning, ThickBarBecomesAOnePixelLine) {
  cv::Mat bar = cv::Mat::zeros(40, 80, CV_8U);
  cv::rectangle(bar, cv::Rect(10, 15, 60, 9), cv::Scalar(255), cv::FILLED);
  const cv::Mat skel = ironkit::ThinZhangSuen(bar);
  // Every column inside the bar's middle keeps exactly one pixel, inside the bar.
  for (int c = 20; c < 60; ++c) {
    EXPECT_EQ(cv::countNonZero(skel.col(c)), 1) << "column " << c;
    EXPECT_EQ(cv::countNonZero(skel.col(c).rowRange(15, 24)), 1) << "column " << c;
  }
  EXPECT_EQ(cv::countNonZero(skel(cv::Rect(0, 0, 80, 15))), 0);
  ExpectSame(bar, "bar");
}

TEST(Thinning, SameAsOpenCvOnShapesAndNoise) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const int rows = 20 + static_cast<int>(rng() % 120), cols = 20 + static_cast<int>(rng() % 160);
    cv::Mat img = cv::Mat::zeros(rows, cols, CV_8U);
    const int shapes = 1 + static_cast<int>(rng() % 6);
    for (int s = 0; s < shapes; ++s) {
      const cv::Point c(static_cast<int>(rng() % cols), static_cast<int>(rng() % rows));
      const cv::Size axes(2 + static_cast<int>(rng() % (cols / 2)), 2 + static_cast<int>(rng() % (rows / 2)));
      cv::ellipse(img, c, axes, static_cast<double>(rng() % 180), 0, 360, cv::Scalar(255), cv::FILLED);
    }
    if (trial % 3 == 0) {  // speckle noise, holes and touching the image border
      for (int k = 0; k < rows * cols / 8; ++k)
        img.at<std::uint8_t>(static_cast<int>(rng() % rows), static_cast<int>(rng() % cols)) ^= 255;
    }
    ExpectSame(img, "trial " + std::to_string(trial));
  }
}

TEST(Thinning, EdgeCases) {
  ExpectSame(cv::Mat::zeros(10, 10, CV_8U), "empty");
  ExpectSame(cv::Mat(10, 12, CV_8U, cv::Scalar(255)), "full");
  cv::Mat grey(16, 16, CV_8U, cv::Scalar(0));
  cv::rectangle(grey, cv::Rect(2, 2, 10, 10), cv::Scalar(127), cv::FILLED);  // below 128: unset
  cv::rectangle(grey, cv::Rect(4, 4, 8, 8), cv::Scalar(128), cv::FILLED);    // 128: set
  ExpectSame(grey, "grey levels");
  EXPECT_THROW(ironkit::ThinZhangSuen(cv::Mat::zeros(4, 4, CV_32F)), ironkit::Error);
}

}  // namespace
