#include "perception/projection.h"

#include <cmath>
#include <limits>

#include "core/check.h"

namespace ironkit {
namespace {
// Largest top-view image MakeGrid builds (5000 x 5000; about 0.5 GB over all stage images).
constexpr double kMaxGridPixels = 25e6;
}  // namespace

void ProjectionOptions::Check() const {
  IRONKIT_CHECK_OPTION(pixel_size > 0 && pixel_size < 1, "projection.pixel_size", pixel_size, "in (0, 1) m");
}

ImageGrid MakeGrid(const std::vector<Vec3f>& points_board, double pixel_size) {
  ImageGrid grid;
  grid.pixel_size = pixel_size;
  if (points_board.empty()) return grid;
  float xmin = std::numeric_limits<float>::max(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const Vec3f& p : points_board) {
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  grid.origin_x = xmin - pixel_size;
  grid.origin_y = ymax + pixel_size;
  // Sizes in double first: a cast of an out-of-range double to int is undefined.
  const double cols = std::floor((xmax - grid.origin_x) / pixel_size) + 2;
  const double rows = std::floor((grid.origin_y - ymin) / pixel_size) + 2;
  IRONKIT_CHECK(cols * rows <= kMaxGridPixels, "top-view image of ", cols, " x ", rows, " pixels (extent ",
                xmax - xmin, " x ", ymax - ymin, " m at projection.pixel_size = ", pixel_size,
                " m) is over the limit of ", kMaxGridPixels, " pixels: use a larger pixel size");
  grid.cols = static_cast<int>(cols);
  grid.rows = static_cast<int>(rows);
  return grid;
}

Projection ProjectToImage(const std::vector<Vec3f>& points_board, const std::vector<float>& values,
                          const ImageGrid& grid, const ProjectionOptions& options) {
  options.Check();
  IRONKIT_CHECK(values.size() == points_board.size(), "projection: ", values.size(), " values for ",
                points_board.size(), " points");
  IRONKIT_CHECK(grid.cols > 0 && grid.rows > 0 && static_cast<long long>(grid.cols) * grid.rows < 400000000LL,
                "projection: grid ", grid.cols, "x", grid.rows, " is empty or too large");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Projection out;
  out.grid = grid;
  out.values = cv::Mat(grid.rows, grid.cols, CV_32F, cv::Scalar(nan));
  out.height = cv::Mat(grid.rows, grid.cols, CV_32F, cv::Scalar(nan));
  out.mask = cv::Mat::zeros(grid.rows, grid.cols, CV_8U);
  cv::Mat top_value_height(grid.rows, grid.cols, CV_32F, cv::Scalar(-std::numeric_limits<float>::infinity()));
  cv::Mat sum = cv::Mat::zeros(grid.rows, grid.cols, CV_64F);
  cv::Mat count = cv::Mat::zeros(grid.rows, grid.cols, CV_32S);
  out.pixel_of.assign(points_board.size(), -1);
  for (std::size_t i = 0; i < points_board.size(); ++i) {
    const Vec3f& p = points_board[i];
    if (p.z() < options.min_height) continue;
    const Eigen::Vector2i px = grid.PixelOf(p.x(), p.y());
    if (!grid.Contains(px.x(), px.y())) continue;
    out.pixel_of[i] = px.y() * grid.cols + px.x();
    out.mask.at<std::uint8_t>(px.y(), px.x()) = 255;
    float& h = out.height.at<float>(px.y(), px.x());
    if (std::isnan(h) || p.z() > h) h = p.z();
    const float v = values[i];
    if (!std::isfinite(v)) continue;
    if (options.aggregate == ProjectionOptions::Aggregate::kZBuffer) {
      float& top = top_value_height.at<float>(px.y(), px.x());
      if (p.z() > top) {
        top = p.z();
        out.values.at<float>(px.y(), px.x()) = v;
      }
    } else {
      sum.at<double>(px.y(), px.x()) += v;
      ++count.at<int>(px.y(), px.x());
    }
  }
  if (options.aggregate == ProjectionOptions::Aggregate::kMean) {
    for (int r = 0; r < grid.rows; ++r)
      for (int c = 0; c < grid.cols; ++c)
        if (count.at<int>(r, c) > 0)
          out.values.at<float>(r, c) = static_cast<float>(sum.at<double>(r, c) / count.at<int>(r, c));
  }
  return out;
}

}  // namespace ironkit
