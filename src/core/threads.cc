#include "core/threads.h"

#include <atomic>
#include <thread>

namespace ironkit {
namespace {
std::atomic<int> g_default{0};
}
void SetDefaultThreads(int threads) { g_default = threads; }
int DefaultThreads() {
  int d = g_default.load();
  if (d > 0) return d;
  unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}
int ResolveThreads(int requested) { return requested > 0 ? requested : DefaultThreads(); }
}  // namespace ironkit
