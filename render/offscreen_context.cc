// The one translation unit that knows how VTK reaches OpenGL without a display.
//
// Why this exists: Debian 12's VTK 9.1 (libvtk9-dev) is built with the X11 backend only
// (VTK_USE_X; no VTK_OPENGL_HAS_OSMESA / EGL), so a plain vtkRenderWindow needs an X display
// even with SetOffScreenRendering(1), and rebuilding VTK is not an option. We therefore:
//   1. create an OSMesa context ourselves (core profile 3.2; Mesa 22.3 answers 4.5 core,
//      llvmpipe) on a buffer we own, and hand it to vtkGenericOpenGLRenderWindow, VTK's window
//      class for application-owned contexts, answering its MakeCurrent/IsCurrent events;
//   2. interpose two symbols on Debian's GLEW 2.2, which is built for GLX:
//      - glXGetProcAddressARB / glXGetProcAddress: GLEW loads every entry point through them;
//        without a GLX context libGL returns dispatch stubs that do nothing, so we answer with
//        OSMesaGetProcAddress instead;
//      - glewInit: after loading the GL entry points, GLEW's glewInit goes on to initialise
//        GLX extensions, finds no X display and returns 4 (GLEW_ERROR_NO_GLX_DISPLAY), which
//        VTK reports as "GLEW could not be initialized". The GL part succeeded by then, so the
//        wrapper calls the real glewInit (dlsym RTLD_NEXT) and maps 4 to GLEW_OK.
//   These definitions live in the executable (render/CMakeLists.txt exports them with
//   --export-dynamic-symbol) so libGLEW, loaded later, binds to them. They are correct only
//   because nothing in ironkit uses GLX; a process that also wanted a real GLX window would
//   get OSMesa's entry points. Needed for: VTK 9.1.0 + GLEW 2.2.0 + Mesa 22.3 (Debian 12).
//   A VTK built with OSMesa or EGL would make all of this unnecessary.
// Tested with DISPLAY unset by tests/render_offscreen_test.cc.
#include "render/offscreen_context.h"

#include <GL/osmesa.h>  // includes GL/gl.h; GL/glew.h is not included (it hides gl.h)
#include <dlfcn.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkPointData.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkWindowToImageFilter.h>

#include <opencv2/imgproc.hpp>
#include <mutex>
#include <vector>

#include "core/check.h"

// From GL/glew.h 2.2 (not included here, see above).
constexpr GLenum kGlewOk = 0;              // GLEW_OK
constexpr GLenum kGlewNoGlVersion = 1;     // GLEW_ERROR_NO_GL_VERSION
constexpr GLenum kGlewNoGlxDisplay = 4;    // GLEW_ERROR_NO_GLX_DISPLAY (GLX builds)

extern "C" {

using IronkitGlProc = void (*)();

__attribute__((visibility("default"))) IronkitGlProc glXGetProcAddressARB(const GLubyte* name) {
  return reinterpret_cast<IronkitGlProc>(OSMesaGetProcAddress(reinterpret_cast<const char*>(name)));
}

__attribute__((visibility("default"))) IronkitGlProc glXGetProcAddress(const GLubyte* name) {
  return glXGetProcAddressARB(name);
}

__attribute__((visibility("default"))) GLenum glewInit(void) {
  using GlewInitFn = GLenum (*)();
  static const GlewInitFn real = reinterpret_cast<GlewInitFn>(dlsym(RTLD_NEXT, "glewInit"));
  if (real == nullptr) return kGlewNoGlVersion;
  const GLenum result = real();
  return result == kGlewNoGlxDisplay ? kGlewOk : result;
}

}  // extern "C"

namespace ironkit::render_internal {
namespace {
std::mutex& RenderMutex() {
  static std::mutex mutex;
  return mutex;
}

// One OSMesa context and VTK window per process, kept between figures of the same size
// (issue 25): a new context recompiled every shader on llvmpipe, which was most of the time
// of a small figure; `eval --figures` draws six per scan and detector. Each figure's
// renderers are removed when its OffscreenWindow ends, so figures do not see each other.
// The session is never destroyed (freed with the process): VTK's own statics may already be
// gone when a static destructor would run.
struct Session {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;  // RGBA, the context's default framebuffer
  int width = 0;
  int height = 0;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;

  void MakeCurrent() {
    IRONKIT_CHECK(OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, width, height),
                  "render: OSMesaMakeCurrent failed for a ", width, "x", height, " buffer");
  }
  void OnMakeCurrent(vtkObject*, unsigned long, void*) {
    if (OSMesaGetCurrentContext() != context) MakeCurrent();
  }
  void OnIsCurrent(vtkObject*, unsigned long, void* call_data) {
    *static_cast<bool*>(call_data) = OSMesaGetCurrentContext() == context;
  }
  void OnSupportsOpenGL(vtkObject*, unsigned long, void* call_data) {
    *static_cast<int*>(call_data) = 1;
  }
  void OnIsDirect(vtkObject*, unsigned long, void* call_data) {
    *static_cast<int*>(call_data) = 1;
  }

  Session(int w, int h) : width(w), height(h) {
    buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
    const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA,
                              OSMESA_DEPTH_BITS, 24,
                              OSMESA_STENCIL_BITS, 8,
                              OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION, 3,
                              OSMESA_CONTEXT_MINOR_VERSION, 2,
                              0};
    context = OSMesaCreateContextAttribs(attributes, nullptr);
    IRONKIT_CHECK(context != nullptr,
                  "render: OSMesa could not create an OpenGL 3.2 core-profile context");
    MakeCurrent();
    window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    window->AddObserver(vtkCommand::WindowMakeCurrentEvent, this, &Session::OnMakeCurrent);
    window->AddObserver(vtkCommand::WindowIsCurrentEvent, this, &Session::OnIsCurrent);
    window->AddObserver(vtkCommand::WindowSupportsOpenGLEvent, this, &Session::OnSupportsOpenGL);
    window->AddObserver(vtkCommand::WindowIsDirectEvent, this, &Session::OnIsDirect);
    window->SetSize(width, height);
    window->SetOffScreenRendering(1);
    window->SetMultiSamples(0);  // deterministic pixels; llvmpipe MSAA costs time
    window->SetReadyForRendering(true);
    window->SetIsCurrent(true);
    window->SetMapped(1);
  }
  ~Session() {
    if (window) {
      // VTK frees its GL objects on Finalize: the context must still be current then.
      if (OSMesaGetCurrentContext() != context) MakeCurrent();
      window->Finalize();
      window->RemoveAllObservers();
      window = nullptr;
    }
    if (context) OSMesaDestroyContext(context);
  }
};

Session*& CachedSession() {
  static Session* session = nullptr;
  return session;
}

}  // namespace

struct OffscreenWindow::Impl {
  std::unique_lock<std::mutex> lock{RenderMutex()};
  Session* session = nullptr;
};

OffscreenWindow::OffscreenWindow(int width, int height) : impl_(std::make_unique<Impl>()) {
  IRONKIT_CHECK(width > 0 && height > 0 && width <= 16384 && height <= 16384,
                "render: image size ", width, "x", height, " is invalid: must be in 1..16384");
  Session*& cached = CachedSession();
  if (cached && (cached->width != width || cached->height != height)) {
    delete cached;
    cached = nullptr;
  }
  if (!cached) cached = new Session(width, height);
  impl_->session = cached;
  cached->MakeCurrent();
}

OffscreenWindow::~OffscreenWindow() {
  // The figure's renderers go; the context, window and compiled shaders stay for the next.
  vtkRenderWindow* window = impl_->session->window;
  while (vtkRenderer* r = window->GetRenderers()->GetFirstRenderer()) window->RemoveRenderer(r);
}

vtkRenderWindow* OffscreenWindow::window() const { return impl_->session->window; }

cv::Mat OffscreenWindow::Capture() {
  Session& s = *impl_->session;
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(s.window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();  // renders the window, then reads its pixels
  vtkImageData* image = grab->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  IRONKIT_CHECK(dims[0] == s.width && dims[1] == s.height, "render: read back ", dims[0], "x",
                dims[1], " pixels, expected ", s.width, "x", s.height);
  const cv::Mat rgb_bottom_up(s.height, s.width, CV_8UC3, image->GetScalarPointer());
  cv::Mat bgr;
  cv::flip(rgb_bottom_up, bgr, 0);  // VTK's rows go bottom-up
  cv::cvtColor(bgr, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace ironkit::render_internal
