// Which compiled variant of the ball kernels (normals, WiLD, RSD) runs: the same exact
// neighbourhoods and float tests in every variant; only the lane count and so the order of
// the float partial sums differ (values agree to ~1e-6, see the agreement tests).
#pragma once

#include <string>
#include <vector>

#include "core/scan.h"

namespace ironkit {

enum class SimdLevel {
  kAuto,  // the widest the CPU supports
  kSse2,  // 4 lanes (the x86-64 baseline; plain vector code elsewhere)
  kAvx2,  // 8 lanes, when built for x86-64 and the CPU has AVX2
  kAvx512,  // 16 lanes, when built for x86-64 and the CPU has AVX-512F (the fastest measured
            // on the build machine; auto prefers it)
};

// kAuto -> the widest supported level. @throws Error when `requested` is not supported by
// this build or CPU.
SimdLevel ResolveSimd(SimdLevel requested);
const char* SimdName(SimdLevel level);  // "auto", "sse2", "avx2"
// @throws Error naming the accepted values.
SimdLevel ParseSimd(const std::string& name);
// The levels this build and CPU can run, narrowest first (sse2 always).
std::vector<SimdLevel> AvailableSimdLevels();

struct NormalOptions;
struct NormalsResult;
struct WildOptions;
struct RsdOptions;

// The per-variant entry points (normals_fast.cc, wild_fast.cc compiled once per level);
// callers use EstimateNormals / ComputeWild, which dispatch on the options' simd field.
#define IRONKIT_DECLARE_BALL_KERNELS(level)                                                   \
  namespace level {                                                                          \
  NormalsResult EstimateNormalsFast(const std::vector<Vec3f>& points,                        \
                                    const NormalOptions& options);                           \
  std::vector<float> ComputeWildFast(const std::vector<Vec3f>& points,                       \
                                     const std::vector<Vec3f>& normals,                      \
                                     const WildOptions& options,                             \
                                     std::vector<int>* neighbor_counts);                     \
  /* RSD of points that all have finite normals (rsd_fast.cc; ComputeRsd filters). */       \
  void ComputeRsdFastKept(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,\
                          const RsdOptions& options, std::vector<float>* r_min,              \
                          std::vector<float>* r_max);                                        \
  bool RsdFastSupports(int subdivisions);                                                    \
  }
IRONKIT_DECLARE_BALL_KERNELS(sse2)
IRONKIT_DECLARE_BALL_KERNELS(avx2)
IRONKIT_DECLARE_BALL_KERNELS(avx512)
#undef IRONKIT_DECLARE_BALL_KERNELS

}  // namespace ironkit
