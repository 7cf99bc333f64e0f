// Internal to render/: an off-screen VTK render window that needs no X display.
// Debian's VTK 9.1 is built for X11 only; this window renders on an OSMesa context owned by
// the application (see offscreen_context.cc for why and how).
#pragma once

#include <memory>
#include <opencv2/core.hpp>

class vtkRenderWindow;

namespace ironkit::render_internal {

class OffscreenWindow {
 public:
  // An OSMesa core-profile context and a vtkGenericOpenGLRenderWindow of this size bound to
  // it, kept for the next window of the same size (shaders compiled once per process); the
  // renderers added to window() are removed when this object ends. Only one OffscreenWindow
  // exists at a time per process (a mutex is held for its lifetime): VTK rendering is not
  // thread-safe.
  // @throws Error when OSMesa cannot create or bind the context.
  OffscreenWindow(int width, int height);
  ~OffscreenWindow();
  OffscreenWindow(const OffscreenWindow&) = delete;
  OffscreenWindow& operator=(const OffscreenWindow&) = delete;

  vtkRenderWindow* window() const;
  // Renders and reads the window back: CV_8UC3 BGR, row 0 at the top.
  cv::Mat Capture();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ironkit::render_internal
