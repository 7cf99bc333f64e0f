#include "core/threads.h"

#include <algorithm>
#include <atomic>
#include <string>
#include <thread>

#include "core/log.h"

namespace ironkit {
namespace {
// Requests above max(64, 8 x cores) are capped with one warning: 100000 threads exhaust the
// process (libgomp "Thread creation failed", then a crash), and past a few per core they only
// add overhead.
constexpr int kThreadsPerCoreCap = 8;
constexpr int kMinThreadCap = 64;
std::atomic<int> g_default{0};
std::atomic<bool> g_warned{false};

int Cores() {
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}
int MaxThreads() { return std::max(kMinThreadCap, kThreadsPerCoreCap * Cores()); }

int CapThreads(int requested) {
  const int cap = MaxThreads();
  if (requested <= cap) return requested;
  if (!g_warned.exchange(true))
    log::Warning("threads = " + std::to_string(requested) + " capped at " + std::to_string(cap) + " (" +
                 std::to_string(kThreadsPerCoreCap) + " x " + std::to_string(Cores()) + " cores, at least " +
                 std::to_string(kMinThreadCap) + ")");
  return cap;
}
}  // namespace

void SetDefaultThreads(int threads) { g_default = threads > 0 ? CapThreads(threads) : threads; }
int DefaultThreads() {
  int d = g_default.load();
  if (d > 0) return d;
  return Cores();
}
int ResolveThreads(int requested) { return requested > 0 ? CapThreads(requested) : DefaultThreads(); }
}  // namespace ironkit
