#include "core/log.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <mutex>

namespace ironkit::log {
namespace {
// IRONKIT_LOG_LEVEL=debug shows per-stage detail (e.g. the segmentation's cluster levels)
// without a flag on every command.
int InitialLevel() {
  const char* env = std::getenv("IRONKIT_LOG_LEVEL");
  return static_cast<int>(env && std::string(env) == "debug" ? Level::kDebug : Level::kInfo);
}
std::atomic<int> g_level{InitialLevel()};
std::atomic<int> g_progress{-1};  // -1: decide from isatty
std::mutex g_mutex;
void Emit(Level level, const char* tag, const std::string& msg) {
  if (static_cast<int>(level) < g_level.load()) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "%s%s\n", tag, msg.c_str());
}
}  // namespace

void SetLevel(Level level) { g_level = static_cast<int>(level); }
Level GetLevel() { return static_cast<Level>(g_level.load()); }
void Debug(const std::string& msg) { Emit(Level::kDebug, "debug: ", msg); }
void Info(const std::string& msg) { Emit(Level::kInfo, "", msg); }
void Warning(const std::string& msg) { Emit(Level::kWarning, "warning: ", msg); }
void Error(const std::string& msg) { Emit(Level::kError, "error: ", msg); }
void SetProgress(bool on) { g_progress = on ? 1 : 0; }
bool ProgressEnabled() {
  int p = g_progress.load();
  if (p < 0) return isatty(STDERR_FILENO) == 1;
  return p == 1 && GetLevel() != Level::kQuiet;
}
void Progress(const std::string& msg) {
  if (!ProgressEnabled()) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "%s\n", msg.c_str());
}

}  // namespace ironkit::log
