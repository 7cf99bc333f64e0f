// Internal to render/: the shared pieces of the figures (colour map, 3D scene description,
// text sizes). No VTK types here; the VTK side lives in scene3d.cc / charts.cc / wild2d.cc.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/scan.h"
#include "render/figures.h"

namespace ironkit::render_internal {

using render::FigureOptions;

// 256-entry viridis table (RGB), taken from OpenCV's COLORMAP_VIRIDIS.
const std::array<Rgb, 256>& Viridis();
// v in [lo, hi] -> viridis colour (clamped); NaN -> kNoValue.
Rgb MapViridis(double v, double lo, double hi);
inline constexpr Rgb kNoValue{150, 150, 150};

// Font size in points scaled with the image height (designed at 960 px).
int FontSize(const FigureOptions& options, double size_at_960);

struct PointLayer {
  std::vector<Vec3f> points;  // display frame (board frame)
  std::vector<Rgb> colors;    // one per point
  double size_scale = 1.0;    // relative to the automatic point size
};

struct LegendEntry {
  std::string text;
  Rgb color;
};

struct ColorBar {
  bool show = false;
  std::string title;
  double lo = 0.0;
  double hi = 1.0;
};

struct Scene3d {
  std::vector<PointLayer> layers;  // drawn in order
  // Bounding box the camera frames (display frame); empty = all points of all layers.
  std::vector<Vec3f> frame_points;
  render::View view = render::View::kTop;
  std::string title;
  std::vector<LegendEntry> legend;
  ColorBar color_bar;
};

cv::Mat Render3d(const Scene3d& scene, const FigureOptions& options);

}  // namespace ironkit::render_internal
