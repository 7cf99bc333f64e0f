#include "core/module_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

#include "core/check.h"
#include "core/log.h"
#include "core/threads.h"

#ifndef IRONKIT_MODULE_DIR
#define IRONKIT_MODULE_DIR ""
#endif

namespace ironkit {

namespace {

std::string ExecutableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

}  // namespace

void* OpenModule(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, void*> handles;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = handles.find(name); it != handles.end()) return it->second;
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("IRONKIT_MODULE_DIR"); env && *env) dirs.push_back(env);
  if (*IRONKIT_MODULE_DIR) dirs.push_back(IRONKIT_MODULE_DIR);
  if (const std::string exe_dir = ExecutableDir(); !exe_dir.empty()) dirs.push_back(exe_dir);
  const std::string file = "lib" + name + ".so";
  std::string tried, last_error;
  for (const std::string& dir : dirs) {
    const std::string path = (std::filesystem::path(dir) / file).string();
    tried += (tried.empty() ? "" : ", ") + path;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) continue;
    if (void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      handles[name] = handle;
      return handle;
    }
    const char* err = dlerror();
    last_error = err ? err : "unknown dlopen error";
  }
  throw Error("cannot load the module " + file + " (looked for " + tried + ")" +
              (last_error.empty() ? std::string(": not found; set IRONKIT_MODULE_DIR") : ": " + last_error));
}

void* ModuleSymbol(void* handle, const std::string& module, const char* symbol) {
  dlerror();
  void* p = dlsym(handle, symbol);
  if (p == nullptr) throw Error("module lib" + module + ".so has no symbol " + symbol);
  return p;
}

CoreState CurrentCoreState() {
  CoreState s;
  s.log_level = static_cast<int>(log::GetLevel());
  s.progress = log::ProgressEnabled();
  s.default_threads = DefaultThreads();
  return s;
}

void ApplyCoreState(const CoreState& state) {
  log::SetLevel(static_cast<log::Level>(state.log_level));
  log::SetProgress(state.progress);
  SetDefaultThreads(state.default_threads);
}

}  // namespace ironkit
