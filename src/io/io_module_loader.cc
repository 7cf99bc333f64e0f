// WriteImage / ReadImage / ReadImageU16 of ironkit_io: forward to the image module
// (io_modules.h), opened on first use. Reading a .png is done here through libpng (png_read.h),
// a .tif/.tiff through libtiff (tiff_read.h): checked before allocating, errors as one
// FileError, and without loading the module.
#include <cctype>

#include "core/check.h"
#include "io/image_io.h"
#include "io/image_write_light.h"
#include "io/io_modules.h"
#include "io/png_read.h"
#include "io/tiff_read.h"

namespace ironkit {

namespace {

template <typename Api>
const Api& LoadApi(const char* module, const char* entry_symbol) {
  using Entry = const Api* (*)();
  void* handle = OpenModule(module);
  const Api* api = reinterpret_cast<Entry>(ModuleSymbol(handle, module, entry_symbol))();
  IRONKIT_CHECK(api->version == io_internal::kIoModuleVersion, "module lib", module, ".so has version ",
                api->version, ", expected ", io_internal::kIoModuleVersion, " (rebuild)");
  return *api;
}

const io_internal::ImageModuleApi& ImageModule() {
  static const io_internal::ImageModuleApi& api =
      LoadApi<io_internal::ImageModuleApi>("ironkit_image_module", "ironkit_image_module_api");
  api.apply_core_state(CurrentCoreState());
  return api;
}

// A module that cannot be loaded is an error about the file being read or written.
template <typename Api>
const Api& ModuleFor(const std::string& path, const Api& (*load)()) {
  try {
    return load();
  } catch (const FileError&) {
    throw;
  } catch (const Error& e) {
    throw FileError(path, e.what());
  }
}

bool HasExtension(const std::string& path, const std::string& ext) {
  if (path.size() < ext.size()) return false;
  std::string tail = path.substr(path.size() - ext.size());
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == ext;
}
bool IsPngPath(const std::string& path) { return HasExtension(path, ".png"); }
bool IsTiffPath(const std::string& path) { return HasExtension(path, ".tif") || HasExtension(path, ".tiff"); }

}  // namespace

void WriteImage(const std::string& path, const cv::Mat& image) {
  // PNG and TIFF without loading OpenImageIO (image_write_light.h); the rest through it.
  if (LightWriterHandles(path, image)) return WriteImageLight(path, image);
  ModuleFor(path, &ImageModule).write_image(path, image);
}

cv::Mat ReadImage(const std::string& path, bool color) {
  if (IsPngPath(path)) return ReadPng(path, color);
  if (IsTiffPath(path)) return ReadTiff(path, color);
  return ModuleFor(path, &ImageModule).read_image(path, color);
}

std::vector<std::uint16_t> ReadImageU16(const std::string& path, int& width, int& height) {
  if (IsPngPath(path)) return ReadPngU16(path, width, height);
  if (IsTiffPath(path)) return ReadTiffU16(path, width, height);
  return ModuleFor(path, &ImageModule).read_image_u16(path, width, height);
}

}  // namespace ironkit
