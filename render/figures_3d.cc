// The 3D figures: which points, which colours, which camera. Rendering is in scene3d.cc.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "render/figures.h"
#include "render/internal.h"

namespace ironkit::render {
namespace {

using render_internal::LegendEntry;
using render_internal::PointLayer;
using render_internal::Scene3d;

constexpr Rgb kGrey{170, 170, 170};       // points of a scan without colours
constexpr Rgb kPlaneHighlight{230, 110, 20};
constexpr Rgb kTruePositive{0, 158, 115};   // Okabe-Ito palette: readable by colour-blind
constexpr Rgb kFalsePositive{213, 94, 0};   // readers too
constexpr Rgb kFalseNegative{0, 114, 178};
constexpr Rgb kGarmentNegative{200, 200, 200};
constexpr Rgb kContext{228, 228, 228};

Rgb Mix(const Rgb& a, const Rgb& b, double t) {  // (1-t) a + t b
  Rgb out;
  for (int k = 0; k < 3; ++k)
    out[k] = static_cast<std::uint8_t>(std::lround((1.0 - t) * a[k] + t * b[k]));
  return out;
}

Rgb ColorOf(const Scan& scan, std::size_t i) { return scan.has_colors() ? scan.colors[i] : kGrey; }

// Every scan point in the board frame (the scan frame when no plane was found: then
// board_from_scan is the identity).
std::vector<Vec3f> BoardPoints(const Scan& scan, const PerceptionResult& result) {
  const Eigen::Isometry3f board_from_scan = result.grid.board_from_scan.cast<float>();
  std::vector<Vec3f> out(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) out[i] = board_from_scan * scan.points[i];
  return out;
}

void CheckSizes(const Scan& scan, const PerceptionResult& result) {
  IRONKIT_CHECK(!scan.points.empty(), "render: the scan has no points");
  IRONKIT_CHECK(!scan.has_colors() || scan.colors.size() == scan.size(), "render: scan has ",
                scan.colors.size(), " colours for ", scan.size(), " points");
  for (std::uint32_t i : result.plane_inliers)
    IRONKIT_CHECK(i < scan.size(), "render: plane inlier index ", i, " >= scan size ", scan.size());
  for (std::uint32_t i : result.garment)
    IRONKIT_CHECK(i < scan.size(), "render: garment index ", i, " >= scan size ", scan.size());
}

std::vector<std::uint8_t> Flags(std::size_t n, const std::vector<std::uint32_t>& indices) {
  std::vector<std::uint8_t> flag(n, 0);
  for (std::uint32_t i : indices) flag[i] = 1;
  return flag;
}

View Pick(View requested, View figure_default) {
  return requested == View::kAuto ? figure_default : requested;
}

std::string Title(const FigureOptions& options, const std::string& fallback) {
  return options.title.empty() ? fallback : options.title;
}

std::string Count(const std::string& what, std::size_t n) {
  return what + " (" + std::to_string(n) + ")";
}

}  // namespace

cv::Mat RenderScene(const Scan& scan, const PerceptionResult& result, const FigureOptions& options) {
  options.Check();
  CheckSizes(scan, result);
  Scene3d scene;
  scene.view = Pick(options.view, View::kOblique);
  PointLayer layer;
  layer.points = BoardPoints(scan, result);
  layer.colors.resize(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) layer.colors[i] = ColorOf(scan, i);
  scene.layers.push_back(std::move(layer));
  scene.title = Title(options, "Coloured scan: " + std::to_string(scan.size()) + " points");
  return render_internal::Render3d(scene, options);
}

cv::Mat RenderPlane(const Scan& scan, const PerceptionResult& result, const FigureOptions& options) {
  options.Check();
  CheckSizes(scan, result);
  const std::vector<Vec3f> board = BoardPoints(scan, result);
  const std::vector<std::uint8_t> inlier = Flags(scan.size(), result.plane_inliers);
  PointLayer rest, plane;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (inlier[i]) {
      plane.points.push_back(board[i]);
      plane.colors.push_back(Mix(ColorOf(scan, i), kPlaneHighlight, 0.7));
    } else {
      rest.points.push_back(board[i]);
      rest.colors.push_back(Mix(ColorOf(scan, i), kContext, 0.6));
    }
  }
  Scene3d scene;
  scene.view = Pick(options.view, View::kOblique);
  scene.legend = {{Count("board plane inliers", plane.points.size()), kPlaneHighlight},
                  {Count("other points", rest.points.size()), Mix(kGrey, kContext, 0.6)}};
  scene.layers.push_back(std::move(rest));
  scene.layers.push_back(std::move(plane));
  scene.title = Title(options, result.plane_inliers.empty() ? "Board plane: none found"
                                                            : "Board plane segmentation");
  return render_internal::Render3d(scene, options);
}

cv::Mat RenderGarment(const Scan& scan, const PerceptionResult& result,
                      const FigureOptions& options) {
  options.Check();
  CheckSizes(scan, result);
  const std::vector<Vec3f> board = BoardPoints(scan, result);
  const std::vector<std::uint8_t> garment = Flags(scan.size(), result.garment);
  PointLayer rest, cloth;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    PointLayer& layer = garment[i] ? cloth : rest;
    layer.points.push_back(board[i]);
    layer.colors.push_back(garment[i] ? ColorOf(scan, i) : Mix(ColorOf(scan, i), kContext, 0.8));
  }
  Scene3d scene;
  scene.view = Pick(options.view, View::kOblique);
  scene.frame_points = cloth.points;
  scene.legend = {{Count("garment points", cloth.points.size()), {120, 120, 120}},
                  {Count("rest of the scan", rest.points.size()), kContext}};
  rest.size_scale = 0.7;
  scene.layers.push_back(std::move(rest));
  scene.layers.push_back(std::move(cloth));
  scene.title = Title(options, result.garment.empty() ? "Segmented garment: none found"
                                                      : "Segmented garment");
  return render_internal::Render3d(scene, options);
}

cv::Mat RenderWild3d(const Scan& scan, const PerceptionResult& result, const FigureOptions& options) {
  options.Check();
  CheckSizes(scan, result);
  IRONKIT_CHECK(result.descriptor.size() == result.garment.size(), "render wild3d: ",
                result.descriptor.size(), " descriptor values for ", result.garment.size(),
                " garment points");
  double lo = options.value_min, hi = options.value_max;
  if (std::isnan(lo) || std::isnan(hi)) {
    double dmin = std::numeric_limits<double>::infinity(), dmax = -dmin;
    for (float v : result.descriptor) {
      if (!std::isfinite(v)) continue;
      dmin = std::min<double>(dmin, v);
      dmax = std::max<double>(dmax, v);
    }
    if (!(dmin < dmax)) dmin = 0.0, dmax = 1.0;
    if (std::isnan(lo)) lo = dmin;
    if (std::isnan(hi)) hi = dmax;
  }
  const std::vector<Vec3f> board = BoardPoints(scan, result);
  const std::vector<std::uint8_t> garment = Flags(scan.size(), result.garment);
  PointLayer rest, cloth;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (garment[i]) continue;
    rest.points.push_back(board[i]);
    rest.colors.push_back(kContext);
  }
  for (std::size_t k = 0; k < result.garment.size(); ++k) {
    cloth.points.push_back(board[result.garment[k]]);
    cloth.colors.push_back(render_internal::MapViridis(result.descriptor[k], lo, hi));
  }
  const std::string name = result.detector.empty() ? std::string("wild") : result.detector;
  std::string label = name == "wild" ? "WiLD" : name;
  Scene3d scene;
  scene.view = Pick(options.view, View::kTop);
  scene.frame_points = cloth.points.empty() ? board : cloth.points;
  rest.size_scale = 0.7;
  scene.layers.push_back(std::move(rest));
  scene.layers.push_back(std::move(cloth));
  scene.color_bar = {true, label, lo, hi};
  scene.title = Title(options, label + " descriptor on the garment");
  return render_internal::Render3d(scene, options);
}

cv::Mat RenderLabels(const Scan& scan, const PerceptionResult& result,
                     const std::vector<std::uint8_t>& truth_per_vertex, const FigureOptions& options) {
  options.Check();
  CheckSizes(scan, result);
  const std::size_t vertices = scan.input_vertex_count > 0 ? scan.input_vertex_count : scan.size();
  IRONKIT_CHECK(truth_per_vertex.size() == vertices, "render labels: ", truth_per_vertex.size(),
                " ground-truth labels for ", vertices, " input vertices");
  IRONKIT_CHECK(result.garment_wrinkle.size() == result.garment.size(), "render labels: ",
                result.garment_wrinkle.size(), " wrinkle flags for ", result.garment.size(),
                " garment points");
  std::vector<std::uint8_t> detected(scan.size(), 0);
  for (std::size_t k = 0; k < result.garment.size(); ++k)
    detected[result.garment[k]] = result.garment_wrinkle[k] ? 1 : 0;
  const std::vector<std::uint8_t> garment = Flags(scan.size(), result.garment);
  const std::vector<Vec3f> board = BoardPoints(scan, result);

  PointLayer context, negative, tp, fp, fn;
  std::vector<Vec3f> frame;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const std::size_t vertex = scan.input_index.empty() ? i : scan.input_index[i];
    IRONKIT_CHECK(vertex < vertices, "render labels: input index ", vertex, " >= ", vertices);
    const bool truth = truth_per_vertex[vertex] != 0;
    const bool found = detected[i] != 0;
    PointLayer* layer = &context;
    Rgb color = kContext;
    if (truth && found) layer = &tp, color = kTruePositive;
    else if (found) layer = &fp, color = kFalsePositive;
    else if (truth) layer = &fn, color = kFalseNegative;
    else if (garment[i]) layer = &negative, color = kGarmentNegative;
    layer->points.push_back(board[i]);
    layer->colors.push_back(color);
    if (garment[i] || truth) frame.push_back(board[i]);
  }
  Scene3d scene;
  scene.view = Pick(options.view, View::kTop);
  scene.frame_points = frame;
  scene.legend = {{Count("true positive", tp.points.size()), kTruePositive},
                  {Count("false positive", fp.points.size()), kFalsePositive},
                  {Count("false negative", fn.points.size()), kFalseNegative},
                  {Count("garment, not wrinkle", negative.points.size()), kGarmentNegative}};
  context.size_scale = 0.7;
  for (PointLayer* layer : {&context, &negative, &fn, &fp, &tp})
    scene.layers.push_back(std::move(*layer));
  scene.title = Title(options, "Detected wrinkle region vs ground truth");
  return render_internal::Render3d(scene, options);
}

}  // namespace ironkit::render
