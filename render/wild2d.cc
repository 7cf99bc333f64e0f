// Paper Fig. 3 as one figure: three stacked panels of the descriptor image (wrinkle region,
// skeleton, ironing path). The panels are rasterised with OpenCV at an exact, documented
// scale (so markers land on known pixels); VTK draws the image 1:1 and adds the title,
// captions and the colour bar.
#include <vtkCamera.h>
#include <vtkImageActor.h>
#include <vtkImageData.h>
#include <vtkImageMapper3D.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "render/figures.h"
#include "render/internal.h"
#include "render/offscreen_context.h"
#include "render/vtk_util.h"

namespace ironkit::render {
namespace {

using render_internal::FontSize;

const cv::Scalar kBackground(250, 250, 250);
const cv::Vec3b kNoPointBgr(235, 235, 235);
const cv::Scalar kSkeletonBgr(40, 20, 220);  // red: absent from viridis
const cv::Scalar kPathBgr(40, 20, 220);
const cv::Scalar kContourBgr(90, 90, 90);
constexpr double kDimOutsideRegion = 0.6;  // mix toward white of garment pixels not in the region

struct Layout {
  int title_h, right_w, left, bottom, caption_h, gap;
  double panel_h;
  // Image placement of each panel: top-left corner and scale (figure px per grid px).
  double scale = 0.0;
  double x0 = 0.0;
  double y0[3] = {0.0, 0.0, 0.0};
  double caption_y[3] = {0.0, 0.0, 0.0};
};

Layout MakeLayout(int cols, int rows, const FigureOptions& o) {
  Layout l;
  l.title_h = static_cast<int>(std::lround(0.07 * o.height));
  l.right_w = static_cast<int>(std::lround(0.16 * o.width));
  l.left = static_cast<int>(std::lround(0.02 * o.width));
  l.bottom = static_cast<int>(std::lround(0.015 * o.height));
  l.caption_h = static_cast<int>(std::lround(0.04 * o.height));
  l.gap = static_cast<int>(std::lround(0.01 * o.height));
  l.panel_h = (o.height - l.title_h - l.bottom) / 3.0;
  const double area_w = o.width - l.right_w - l.left;
  const double area_h = l.panel_h - l.caption_h - l.gap;
  if (cols > 0 && rows > 0) l.scale = std::min(area_w / cols, area_h / rows);
  l.x0 = l.left + 0.5 * (area_w - l.scale * cols);
  for (int p = 0; p < 3; ++p) {
    const double top = l.title_h + p * l.panel_h;
    l.caption_y[p] = top;
    l.y0[p] = top + l.caption_h + 0.5 * (area_h - l.scale * rows);
  }
  return l;
}

cv::Point2d Center(const Layout& l, int panel, double col, double row) {
  return {l.x0 + (col + 0.5) * l.scale, l.y0[panel] + (row + 0.5) * l.scale};
}

// OpenCV draws with sub-pixel precision through fixed-point coordinates.
constexpr int kShift = 4;
cv::Point Fixed(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x * (1 << kShift))),
          static_cast<int>(std::lround(p.y * (1 << kShift)))};
}

bool NonEmpty(const cv::Mat& m, int rows, int cols) {
  return !m.empty() && m.rows == rows && m.cols == cols;
}

}  // namespace

cv::Point2d Wild2dFigurePixel(const ImageGrid& grid, int panel, int col, int row,
                              const FigureOptions& options) {
  IRONKIT_CHECK(panel >= 0 && panel < 3, "Wild2dFigurePixel: panel ", panel, " not in 0..2");
  return Center(MakeLayout(grid.cols, grid.rows, options), panel, col, row);
}

cv::Mat RenderWild2d(const PerceptionResult& result, const FigureOptions& options) {
  options.Check();
  const int cols = result.grid.cols, rows = result.grid.rows;
  const bool have_image = cols > 0 && rows > 0 && NonEmpty(result.descriptor_image, rows, cols);
  const Layout l = MakeLayout(cols, rows, options);

  // Values and colour range: the normalised image the thresholds saw, else the raw one.
  const bool normalized = have_image && NonEmpty(result.normalized_image, rows, cols);
  cv::Mat values = normalized ? result.normalized_image : result.descriptor_image;
  double lo = options.value_min, hi = options.value_max;
  if (std::isnan(lo) || std::isnan(hi)) {
    double dmin = 0.0, dmax = 1.0;
    if (have_image && !normalized) {
      dmin = std::numeric_limits<double>::infinity(), dmax = -dmin;
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
          const float v = values.at<float>(r, c);
          if (std::isfinite(v)) dmin = std::min<double>(dmin, v), dmax = std::max<double>(dmax, v);
        }
      if (!(dmin < dmax)) dmin = 0.0, dmax = 1.0;
    }
    if (std::isnan(lo)) lo = dmin;
    if (std::isnan(hi)) hi = dmax;
  }
  const std::string name = result.detector.empty() || result.detector == "wild"
                               ? std::string("WiLD") : result.detector;

  cv::Mat canvas(options.height, options.width, CV_8UC3, kBackground);
  if (have_image) {
    const cv::Mat empty;
    const cv::Mat& mask = NonEmpty(result.mask, rows, cols) ? result.mask : empty;
    const cv::Mat& region = NonEmpty(result.wrinkle_region, rows, cols) ? result.wrinkle_region : empty;
    cv::Mat base(rows, cols, CV_8UC3);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const float v = values.at<float>(r, c);
        const bool garment = mask.empty() ? std::isfinite(v) : mask.at<std::uint8_t>(r, c) != 0;
        cv::Vec3b bgr = kNoPointBgr;
        if (garment) {
          const Rgb rgb = render_internal::MapViridis(v, lo, hi);
          bgr = {rgb[2], rgb[1], rgb[0]};
          if (region.empty() || region.at<std::uint8_t>(r, c) == 0)
            for (int k = 0; k < 3; ++k)
              bgr[k] = static_cast<std::uint8_t>(
                  std::lround((1 - kDimOutsideRegion) * bgr[k] + kDimOutsideRegion * 255));
        }
        base.at<cv::Vec3b>(r, c) = bgr;
      }
    const int out_w = std::max(1, static_cast<int>(std::lround(l.scale * cols)));
    const int out_h = std::max(1, static_cast<int>(std::lround(l.scale * rows)));
    cv::Mat scaled;
    cv::resize(base, scaled, cv::Size(out_w, out_h), 0, 0, cv::INTER_NEAREST);
    // Region outline, traced on the region upscaled the same way.
    std::vector<std::vector<cv::Point>> outline;
    if (!region.empty()) {
      cv::Mat region_scaled;
      cv::resize(region, region_scaled, cv::Size(out_w, out_h), 0, 0, cv::INTER_NEAREST);
      cv::findContours(region_scaled, outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    }
    const int line = std::max(1, static_cast<int>(std::lround(options.height / 480.0)));
    for (int p = 0; p < 3; ++p) {
      const int x = static_cast<int>(std::lround(l.x0));
      const int y = static_cast<int>(std::lround(l.y0[p]));
      cv::Mat roi = canvas(cv::Rect(x, y, out_w, out_h) & cv::Rect(0, 0, canvas.cols, canvas.rows));
      scaled(cv::Rect(0, 0, roi.cols, roi.rows)).copyTo(roi);
      cv::drawContours(roi, outline, -1, cv::Scalar(0, 0, 0), line, cv::LINE_8);
      if (!result.contour.empty()) {
        std::vector<cv::Point> garment_contour;
        for (const cv::Point& q : result.contour) garment_contour.push_back(Fixed(Center(l, p, q.x, q.y)));
        cv::polylines(canvas, garment_contour, true, kContourBgr, line, cv::LINE_AA, kShift);
      }
    }
    // Panel 1: the skeleton, one filled square per skeleton pixel.
    if (NonEmpty(result.skeleton, rows, cols)) {
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
          if (!result.skeleton.at<std::uint8_t>(r, c)) continue;
          const cv::Point2d a = Center(l, 1, c - 0.5, r - 0.5);
          const cv::Point2d b = Center(l, 1, c + 0.5, r + 0.5);
          cv::rectangle(canvas, Fixed(a), Fixed(b), kSkeletonBgr, cv::FILLED, cv::LINE_8, kShift);
        }
    }
    // Panel 2: the path through pixel centres, start (blue) and end (green) on top.
    if (!result.path_pixels.empty()) {
      std::vector<cv::Point> path;
      for (const Eigen::Vector2i& q : result.path_pixels) path.push_back(Fixed(Center(l, 2, q.x(), q.y())));
      const int thick = std::max(2, static_cast<int>(std::lround(0.5 * l.scale)));
      if (path.size() > 1) cv::polylines(canvas, path, false, kPathBgr, thick, cv::LINE_AA, kShift);
      const int radius = static_cast<int>(std::lround(std::max(6.0, 1.4 * l.scale) * (1 << kShift)));
      const int ring = std::max(2, line);
      const cv::Scalar white(255, 255, 255);
      const cv::Vec3b start = kPathStartBgr, end = kPathEndBgr;
      cv::circle(canvas, path.back(), radius + ring * (1 << kShift), white, cv::FILLED, cv::LINE_AA, kShift);
      cv::circle(canvas, path.back(), radius, cv::Scalar(end[0], end[1], end[2]), cv::FILLED, cv::LINE_AA, kShift);
      cv::circle(canvas, path.front(), radius + ring * (1 << kShift), white, cv::FILLED, cv::LINE_AA, kShift);
      cv::circle(canvas, path.front(), radius, cv::Scalar(start[0], start[1], start[2]), cv::FILLED, cv::LINE_AA, kShift);
    }
  }

  // VTK: the canvas 1:1 (pixel centres on pixel centres), then text and the colour bar.
  render_internal::OffscreenWindow offscreen(options.width, options.height);
  vtkRenderWindow* window = offscreen.window();
  cv::Mat rgb;
  cv::cvtColor(canvas, rgb, cv::COLOR_BGR2RGB);
  cv::flip(rgb, rgb, 0);  // VTK images start at the bottom row
  vtkNew<vtkImageData> image;
  image->SetDimensions(options.width, options.height, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  std::memcpy(image->GetScalarPointer(), rgb.data, rgb.total() * 3);
  vtkNew<vtkImageActor> actor;
  actor->GetMapper()->SetInputData(image);
  actor->InterpolateOff();
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(1, 1, 1);
  renderer->AddActor(actor);
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->ParallelProjectionOn();
  const double cx = 0.5 * (options.width - 1), cy = 0.5 * (options.height - 1);
  camera->SetFocalPoint(cx, cy, 0.0);
  camera->SetPosition(cx, cy, 100.0);
  camera->SetViewUp(0, 1, 0);
  camera->SetParallelScale(0.5 * options.height);
  camera->SetClippingRange(1.0, 1000.0);
  window->AddRenderer(renderer);

  const std::string title = options.title.empty()
                                ? name + " image: wrinkle region, skeleton and ironing path"
                                : options.title;
  renderer->AddActor2D(render_internal::MakeTitle(title, options));
  if (have_image) {
    const char* captions[3] = {"(a) wrinkle region selection",
                               "(b) skeleton of the selected region",
                               "(c) ironing path: start (blue), end (green)"};
    for (int p = 0; p < 3; ++p)
      renderer->AddActor2D(
          render_internal::MakeCaption(captions[p], l.left, l.caption_y[p] + 0.15 * l.caption_h, 18, options));
    const double bar_x = (options.width - l.right_w) / static_cast<double>(options.width) + 0.015;
    renderer->AddActor2D(render_internal::MakeScalarBar(normalized ? "normalised " + name : name,
                                                        lo, hi, options, bar_x, 0.12, 0.72));
  } else {
    renderer->AddActor2D(render_internal::MakeCaption(
        std::string("no descriptor image (status: ") + ToString(result.status) + ")", l.left,
        0.45 * options.height, 24, options));
  }
  return offscreen.Capture();
}

}  // namespace ironkit::render
