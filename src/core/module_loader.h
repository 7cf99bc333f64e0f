// Optional parts of ironkit that pull heavy libraries (OpenImageIO for image files, VTK +
// OSMesa for figures) are built as shared modules and opened with dlopen the first time a
// command needs them, so that commands which do not use them never map
// those libraries (issue 15: `ironkit --help` mapped ~350 libraries, ~1 s of dynamic loading).
// Modules are looked up in $IRONKIT_MODULE_DIR, else in the build's module directory
// (compiled in), else beside the running executable.
#pragma once

#include <string>

namespace ironkit {

// dlopen()s lib<name>.so once per process (thread-safe) and returns its handle.
// @throws Error naming the module, the places looked in and dlerror() when it cannot be loaded.
void* OpenModule(const std::string& name);

// dlsym() in a module opened by OpenModule. @throws Error when the symbol is missing.
void* ModuleSymbol(void* handle, const std::string& module, const char* symbol);

// State of the core facade (log level, progress lines, default threads) to copy into a
// module: a module carries its own copy of ironkit_core.
struct CoreState {
  int log_level = 0;
  bool progress = false;
  int default_threads = 0;
};
CoreState CurrentCoreState();
void ApplyCoreState(const CoreState& state);

}  // namespace ironkit
