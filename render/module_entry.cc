// Compiled into libironkit_render_module.so only (with ironkit_render), see module_api.h.
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <link.h>

#include <cstring>
#include <string>

#include "render/module_api.h"

extern "C" {
using IronkitGlProc = void (*)();
IronkitGlProc glXGetProcAddressARB(const GLubyte* name);
IronkitGlProc glXGetProcAddress(const GLubyte* name);
}

namespace {
// offscreen_context.cc's glewInit wrapper finds the real one with dlsym(RTLD_NEXT), which
// works when it is linked into the executable but not from a dlopen'ed module (RTLD_NEXT
// then searches the executable's scope). Here: GLEW's own glewInit, looked up in the loaded
// libGLEW, with the same mapping of GLEW_ERROR_NO_GLX_DISPLAY (4) to GLEW_OK (0).
GLenum ModuleGlewInit() {
  using GlewInitFn = GLenum (*)();
  static const GlewInitFn real = [] {
    std::string glew;
    dl_iterate_phdr(
        [](dl_phdr_info* info, size_t, void* data) {
          if (info->dlpi_name && std::strstr(info->dlpi_name, "libGLEW")) {
            *static_cast<std::string*>(data) = info->dlpi_name;
            return 1;
          }
          return 0;
        },
        &glew);
    void* handle = glew.empty() ? nullptr : dlopen(glew.c_str(), RTLD_NOW | RTLD_NOLOAD);
    return handle ? reinterpret_cast<GlewInitFn>(dlsym(handle, "glewInit")) : nullptr;
  }();
  if (real == nullptr) return 1;  // GLEW_ERROR_NO_GL_VERSION
  const GLenum result = real();
  return result == 4 ? 0 : result;
}
}  // namespace

extern "C" __attribute__((visibility("default"))) const ironkit::render_internal::RenderModuleApi*
ironkit_render_module_api() {
  namespace r = ironkit::render;
  static const ironkit::render_internal::RenderModuleApi api = [] {
    ironkit::render_internal::RenderModuleApi a;
    a.apply_core_state = &ironkit::ApplyCoreState;
    a.render_scene = &r::RenderScene;
    a.render_plane = &r::RenderPlane;
    a.render_garment = &r::RenderGarment;
    a.render_wild3d = &r::RenderWild3d;
    a.render_labels = &r::RenderLabels;
    a.render_wild2d = &r::RenderWild2d;
    a.wild2d_figure_pixel = &r::Wild2dFigurePixel;
    a.render_line_chart = &r::RenderLineChart;
    a.render_bar_chart = &r::RenderBarChart;
    a.write_figure = &r::WriteFigure;
    a.compare_image_files = &r::CompareImageFiles;
    a.render_scan_figure = &r::RenderScanFigure;
    a.write_scan_figures = &r::WriteScanFigures;
    a.gl_get_proc_address_arb = reinterpret_cast<void*>(&glXGetProcAddressARB);
    a.gl_get_proc_address = reinterpret_cast<void*>(&glXGetProcAddress);
    a.glew_init = reinterpret_cast<void*>(&ModuleGlewInit);
    return a;
  }();
  return &api;
}
