// The entry point of the figures module (libironkit_render_module.so: render/*.cc on VTK +
// OSMesa), opened by figures_client.cc the first time a command renders. The client defines
// every function of figures.h as a forwarder through this table, so commands call render::*
// as before and only a process that renders maps VTK, OSMesa and LLVM. Option checks, figure
// names and chart data checks are not in the table: figure_options.cc is built into both sides. Both sides are built
// from this tree: the table is checked by its version only.
#pragma once

#include "core/module_loader.h"
#include "render/figures.h"

namespace ironkit::render_internal {

inline constexpr int kRenderModuleVersion = 2;
inline constexpr const char* kRenderModuleName = "ironkit_render_module";

struct RenderModuleApi {
  int version = kRenderModuleVersion;
  void (*apply_core_state)(const CoreState&) = nullptr;
  decltype(&render::RenderScene) render_scene = nullptr;
  decltype(&render::RenderPlane) render_plane = nullptr;
  decltype(&render::RenderGarment) render_garment = nullptr;
  decltype(&render::RenderWild3d) render_wild3d = nullptr;
  decltype(&render::RenderLabels) render_labels = nullptr;
  decltype(&render::RenderWild2d) render_wild2d = nullptr;
  decltype(&render::Wild2dFigurePixel) wild2d_figure_pixel = nullptr;
  decltype(&render::RenderLineChart) render_line_chart = nullptr;
  decltype(&render::RenderBarChart) render_bar_chart = nullptr;
  decltype(&render::WriteFigure) write_figure = nullptr;
  decltype(&render::CompareImageFiles) compare_image_files = nullptr;
  decltype(&render::RenderScanFigure) render_scan_figure = nullptr;
  decltype(&render::WriteScanFigures) write_scan_figures = nullptr;
  // The OpenGL entry points that offscreen_context.cc interposes (see there); the client's
  // executable exports forwarders to these.
  void* gl_get_proc_address_arb = nullptr;
  void* gl_get_proc_address = nullptr;
  void* glew_init = nullptr;
};

}  // namespace ironkit::render_internal
