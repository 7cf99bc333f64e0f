// render/figures.h for the ironkit executable: every function forwards to the figures module
// (module_api.h), opened on the first call; FigureOptions::Check, the figure names and the chart
// checks are figure_options.cc, linked here too, so that they never open the module. The executable also exports the three OpenGL
// entry points that offscreen_context.cc interposes on GLEW (see there): GLEW, loaded with the
// module, binds to the executable's definitions first, which forward to the module's.
#include <mutex>

#include "core/check.h"
#include "render/module_api.h"

namespace ironkit::render {

namespace {

const render_internal::RenderModuleApi& LoadedModule() {
  static const render_internal::RenderModuleApi* api = [] {
    using Entry = const render_internal::RenderModuleApi* (*)();
    void* handle = OpenModule(render_internal::kRenderModuleName);
    const render_internal::RenderModuleApi* a = reinterpret_cast<Entry>(
        ModuleSymbol(handle, render_internal::kRenderModuleName, "ironkit_render_module_api"))();
    IRONKIT_CHECK(a->version == render_internal::kRenderModuleVersion, "module lib",
                  render_internal::kRenderModuleName, ".so has version ", a->version, ", expected ",
                  render_internal::kRenderModuleVersion, " (rebuild)");
    return a;
  }();
  return *api;
}

const render_internal::RenderModuleApi& Module() {
  const render_internal::RenderModuleApi& api = LoadedModule();
  api.apply_core_state(CurrentCoreState());
  return api;
}

}  // namespace

cv::Mat RenderScene(const Scan& scan, const PerceptionResult& result, const FigureOptions& options) {
  return Module().render_scene(scan, result, options);
}
cv::Mat RenderPlane(const Scan& scan, const PerceptionResult& result, const FigureOptions& options) {
  return Module().render_plane(scan, result, options);
}
cv::Mat RenderGarment(const Scan& scan, const PerceptionResult& result, const FigureOptions& options) {
  return Module().render_garment(scan, result, options);
}
cv::Mat RenderWild3d(const Scan& scan, const PerceptionResult& result, const FigureOptions& options) {
  return Module().render_wild3d(scan, result, options);
}
cv::Mat RenderLabels(const Scan& scan, const PerceptionResult& result,
                     const std::vector<std::uint8_t>& truth_per_vertex, const FigureOptions& options) {
  return Module().render_labels(scan, result, truth_per_vertex, options);
}
cv::Mat RenderWild2d(const PerceptionResult& result, const FigureOptions& options) {
  return Module().render_wild2d(result, options);
}
cv::Point2d Wild2dFigurePixel(const ImageGrid& grid, int panel, int col, int row, const FigureOptions& options) {
  return Module().wild2d_figure_pixel(grid, panel, col, row, options);
}
cv::Mat RenderLineChart(const LineChart& chart, const FigureOptions& options) {
  return Module().render_line_chart(chart, options);
}
cv::Mat RenderBarChart(const BarChart& chart, const FigureOptions& options) {
  return Module().render_bar_chart(chart, options);
}
void WriteFigure(const std::string& path, const cv::Mat& image) { Module().write_figure(path, image); }
ImageDifference CompareImageFiles(const std::string& path_a, const std::string& path_b, double threshold) {
  return Module().compare_image_files(path_a, path_b, threshold);
}
cv::Mat RenderScanFigure(const std::string& name, const Scan& scan, const PerceptionResult& result,
                         const std::vector<std::uint8_t>* truth_per_vertex, const FigureOptions& options) {
  return Module().render_scan_figure(name, scan, result, truth_per_vertex, options);
}
std::vector<std::pair<std::string, std::string>> WriteScanFigures(
    const Scan& scan, const PerceptionResult& result, const std::vector<std::uint8_t>* truth_per_vertex,
    const std::string& directory, const std::string& prefix, const FigureOptions& options,
    const std::vector<std::string>& names) {
  return Module().write_scan_figures(scan, result, truth_per_vertex, directory, prefix, options, names);
}

}  // namespace ironkit::render

extern "C" {

using IronkitGlProc = void (*)();
using IronkitGetProc = IronkitGlProc (*)(const unsigned char*);
using IronkitGlewInit = unsigned int (*)();

__attribute__((visibility("default"))) IronkitGlProc glXGetProcAddressARB(const unsigned char* name) {
  return reinterpret_cast<IronkitGetProc>(ironkit::render::LoadedModule().gl_get_proc_address_arb)(name);
}

__attribute__((visibility("default"))) IronkitGlProc glXGetProcAddress(const unsigned char* name) {
  return reinterpret_cast<IronkitGetProc>(ironkit::render::LoadedModule().gl_get_proc_address)(name);
}

__attribute__((visibility("default"))) unsigned int glewInit(void) {
  return reinterpret_cast<IronkitGlewInit>(ironkit::render::LoadedModule().glew_init)();
}

}  // extern "C"
