#include "perception/thinning.h"

#include <cstdint>
#include <vector>

#include "core/check.h"

namespace ironkit {

namespace {

// One sub-iteration (0: south-east boundary, 1: north-west): marks from the image as it is at
// the start of the sub-iteration, then removes the marked pixels. Returns true when any
// pixel was removed.
bool ThinningSubIteration(std::vector<std::uint8_t>& img, int rows, int cols, int iter,
                          std::vector<int>& marked) {
  marked.clear();
  for (int i = 1; i < rows - 1; ++i) {
    const std::uint8_t* up = &img[static_cast<std::size_t>(i - 1) * cols];
    const std::uint8_t* mid = up + cols;
    const std::uint8_t* down = mid + cols;
    for (int j = 1; j < cols - 1; ++j) {
      if (!mid[j]) continue;  // a zero pixel is never marked (removing it changes nothing)
      const int p2 = up[j], p3 = up[j + 1], p4 = mid[j + 1], p5 = down[j + 1];
      const int p6 = down[j], p7 = down[j - 1], p8 = mid[j - 1], p9 = up[j - 1];
      const int a = (p2 == 0 && p3 == 1) + (p3 == 0 && p4 == 1) + (p4 == 0 && p5 == 1) +
                    (p5 == 0 && p6 == 1) + (p6 == 0 && p7 == 1) + (p7 == 0 && p8 == 1) +
                    (p8 == 0 && p9 == 1) + (p9 == 0 && p2 == 1);
      const int b = p2 + p3 + p4 + p5 + p6 + p7 + p8 + p9;
      const int m1 = iter == 0 ? (p2 * p4 * p6) : (p2 * p4 * p8);
      const int m2 = iter == 0 ? (p4 * p6 * p8) : (p2 * p6 * p8);
      if (a == 1 && b >= 2 && b <= 6 && m1 == 0 && m2 == 0) marked.push_back(i * cols + j);
    }
  }
  for (const int k : marked) img[k] = 0;
  return !marked.empty();
}

}  // namespace

cv::Mat ThinZhangSuen(const cv::Mat& binary) {
  IRONKIT_CHECK(binary.type() == CV_8UC1, "ThinZhangSuen: expected a CV_8UC1 image, got type ",
                binary.type());
  const int rows = binary.rows, cols = binary.cols;
  std::vector<std::uint8_t> img(static_cast<std::size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    const std::uint8_t* src = binary.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c) img[static_cast<std::size_t>(r) * cols + c] = src[c] >= 128 ? 1 : 0;
  }
  // OpenCV iterates until a full iteration (both sub-iterations) changes nothing.
  std::vector<int> marked;
  for (bool changed = true; changed;) {
    changed = ThinningSubIteration(img, rows, cols, 0, marked);
    changed = ThinningSubIteration(img, rows, cols, 1, marked) || changed;
  }
  cv::Mat out(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r) {
    std::uint8_t* dst = out.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c) dst[c] = img[static_cast<std::size_t>(r) * cols + c] ? 255 : 0;
  }
  return out;
}

}  // namespace ironkit
