// Compiled into libironkit_image_module.so only (with image_io.cc), see io_modules.h.
#include "io/image_io.h"
#include "io/io_modules.h"

extern "C" __attribute__((visibility("default"))) const ironkit::io_internal::ImageModuleApi*
ironkit_image_module_api() {
  static const ironkit::io_internal::ImageModuleApi api = [] {
    ironkit::io_internal::ImageModuleApi a;
    a.apply_core_state = &ironkit::ApplyCoreState;
    a.write_image = &ironkit::WriteImage;
    a.read_image = &ironkit::ReadImage;
    a.read_image_u16 = &ironkit::ReadImageU16;
    return a;
  }();
  return &api;
}
