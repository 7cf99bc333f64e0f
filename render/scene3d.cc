// VTK side of the 3D figures: point layers, a deterministic camera, title, legend, colour bar.
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "render/internal.h"
#include "render/offscreen_context.h"
#include "render/vtk_util.h"

namespace ironkit::render_internal {
namespace {

constexpr double kObliqueElevationDeg = 50.0;  // camera above the board plane
constexpr double kObliqueViewAngleDeg = 30.0;  // vertical field of view
constexpr double kFrameMargin = 1.08;          // data fills ~93 % of the viewport

struct Box {
  Eigen::Vector3d lo{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity())};
  Eigen::Vector3d hi{Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};
  void Add(const Vec3f& p) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  bool empty() const { return !(lo.x() <= hi.x()); }
  Eigen::Vector3d center() const { return 0.5 * (lo + hi); }
  Eigen::Vector3d extent() const { return (hi - lo).cwiseMax(1e-3); }
};

vtkSmartPointer<vtkActor> MakePointActor(const PointLayer& layer, double point_size) {
  const auto n = static_cast<vtkIdType>(layer.points.size());
  vtkNew<vtkFloatArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(n);
  float* xyz = coords->GetPointer(0);
  for (vtkIdType i = 0; i < n; ++i) std::memcpy(xyz + 3 * i, layer.points[i].data(), 3 * sizeof(float));
  vtkNew<vtkPoints> points;
  points->SetData(coords);

  vtkNew<vtkUnsignedCharArray> colors;
  colors->SetNumberOfComponents(3);
  colors->SetNumberOfTuples(n);
  std::memcpy(colors->GetPointer(0), layer.colors.data(), 3 * static_cast<std::size_t>(n));

  // One poly-vertex cell holding every point: the cheapest topology VTK draws as points.
  vtkNew<vtkIdTypeArray> offsets;
  offsets->InsertNextValue(0);
  offsets->InsertNextValue(n);
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfTuples(n);
  std::iota(connectivity->GetPointer(0), connectivity->GetPointer(0) + n, vtkIdType{0});
  vtkNew<vtkCellArray> verts;
  verts->SetData(offsets, connectivity);

  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetVerts(verts);
  poly->GetPointData()->SetScalars(colors);

  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetScalarModeToUsePointData();
  mapper->SetColorModeToDirectScalars();
  mapper->ScalarVisibilityOn();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  // Unlit: a point's colour is its data (scan RGB, colour-map value or class), not shading.
  actor->GetProperty()->LightingOff();
  actor->GetProperty()->SetPointSize(static_cast<float>(point_size));
  return actor;
}

}  // namespace

cv::Mat Render3d(const Scene3d& scene, const FigureOptions& options) {
  options.Check();
  OffscreenWindow offscreen(options.width, options.height);
  vtkRenderWindow* window = offscreen.window();
  window->SetNumberOfLayers(3);

  // Layer 0: a white background and the data viewport (below the title, left of the bar).
  const double vx1 = scene.color_bar.show ? 0.84 : 0.98;
  const double vy1 = scene.title.empty() ? 0.98 : 0.91;
  vtkNew<vtkRenderer> background;
  background->SetBackground(1, 1, 1);
  window->AddRenderer(background);
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(1, 1, 1);
  renderer->SetViewport(0.02, 0.02, vx1, vy1);
  window->AddRenderer(renderer);
  vtkNew<vtkRenderer> overlay;  // layer 1: title, colour bar, legend panel (does not clear)
  overlay->SetLayer(1);
  overlay->InteractiveOff();
  window->AddRenderer(overlay);
  vtkNew<vtkRenderer> legend_layer;  // layer 2: legend entries, over their panel
  legend_layer->SetLayer(2);
  legend_layer->InteractiveOff();
  window->AddRenderer(legend_layer);

  Box box;
  if (!scene.frame_points.empty()) {
    for (const Vec3f& p : scene.frame_points) box.Add(p);
  } else {
    for (const PointLayer& layer : scene.layers)
      for (const Vec3f& p : layer.points) box.Add(p);
  }
  if (box.empty()) box.Add(Vec3f::Zero());
  const Eigen::Vector3d c = box.center();
  const Eigen::Vector3d e = box.extent();
  const double view_w = (vx1 - 0.02) * options.width;
  const double view_h = (vy1 - 0.02) * options.height;
  const double aspect = view_w / view_h;

  vtkCamera* camera = renderer->GetActiveCamera();
  double pixels_per_metre = 1.0;
  const render::View view = scene.view == render::View::kAuto ? render::View::kTop : scene.view;
  if (view == render::View::kTop) {
    const double half_h = kFrameMargin * std::max(0.5 * e.y(), 0.5 * e.x() / aspect);
    camera->ParallelProjectionOn();
    camera->SetFocalPoint(c.x(), c.y(), c.z());
    camera->SetPosition(c.x(), c.y(), c.z() + 10.0 * e.maxCoeff() + 1.0);
    camera->SetViewUp(0, 1, 0);
    camera->SetParallelScale(half_h);
    pixels_per_metre = view_h / (2.0 * half_h);
  } else {
    const double el = kObliqueElevationDeg * M_PI / 180.0;
    const Eigen::Vector3d toward_camera(0.0, -std::cos(el), std::sin(el));
    const Eigen::Vector3d up(0.0, std::sin(el), std::cos(el));
    const Eigen::Vector3d right = up.cross(toward_camera);
    const double tan_v = std::tan(0.5 * kObliqueViewAngleDeg * M_PI / 180.0);
    const double tan_h = tan_v * aspect;
    // Nearest distance at which all eight box corners are inside the frustum (with margin).
    double distance = 0.0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner((k & 1) ? box.hi.x() : box.lo.x(),
                                   (k & 2) ? box.hi.y() : box.lo.y(),
                                   (k & 4) ? box.hi.z() : box.lo.z());
      const Eigen::Vector3d d = corner - c;
      const double depth = d.dot(toward_camera);
      distance = std::max(distance, depth + kFrameMargin * std::abs(d.dot(up)) / tan_v);
      distance = std::max(distance, depth + kFrameMargin * std::abs(d.dot(right)) / tan_h);
    }
    distance = std::max(distance, 1e-2);
    const Eigen::Vector3d eye = c + distance * toward_camera;
    camera->ParallelProjectionOff();
    camera->SetViewAngle(kObliqueViewAngleDeg);
    camera->SetFocalPoint(c.x(), c.y(), c.z());
    camera->SetPosition(eye.x(), eye.y(), eye.z());
    camera->SetViewUp(up.x(), up.y(), up.z());
    pixels_per_metre = view_h / (2.0 * distance * tan_v);
  }

  double base_size = options.point_size_px;
  if (base_size <= 0.0) {
    // Mean spacing of the points inside the framed box if they covered its xy area evenly,
    // times 2 so neighbouring squares overlap and a scan of uneven density looks closed.
    std::size_t inside = 0;
    for (const PointLayer& layer : scene.layers)
      for (const Vec3f& p : layer.points)
        inside += (p.x() >= box.lo.x() && p.x() <= box.hi.x() && p.y() >= box.lo.y() &&
                   p.y() <= box.hi.y()) ? 1 : 0;
    const double spacing = std::sqrt(e.x() * e.y() / static_cast<double>(std::max<std::size_t>(inside, 1)));
    base_size = std::clamp(std::round(2.0 * spacing * pixels_per_metre), 1.0, 48.0);
  }
  for (const PointLayer& layer : scene.layers) {
    if (layer.points.empty()) continue;
    const double size = std::max(1.0, std::round(base_size * layer.size_scale));
    renderer->AddActor(MakePointActor(layer, size));
  }
  renderer->ResetCameraClippingRange();

  if (!scene.title.empty()) overlay->AddActor2D(MakeTitle(scene.title, options));
  if (!scene.legend.empty()) {
    AddLegend(overlay, legend_layer, scene.legend, 0.02 * options.width, (1.0 - vy1) * options.height + 8,
              options);
  }
  if (scene.color_bar.show) {
    overlay->AddActor2D(MakeScalarBar(scene.color_bar.title, scene.color_bar.lo,
                                      scene.color_bar.hi, options, 0.86, 0.08, 0.78));
  }
  return offscreen.Capture();
}

}  // namespace ironkit::render_internal
