#include "perception/simd_dispatch.h"

#include "core/check.h"

namespace ironkit {
namespace {

bool CpuHasAvx2() {
#if defined(IRONKIT_HAVE_AVX2_KERNELS)
  return __builtin_cpu_supports("avx2");
#else
  return false;  // the AVX2 variant is built only for x86-64
#endif
}

#if defined(IRONKIT_HAVE_AVX2_KERNELS)
constexpr const char* kNoAvx2Reason = "this CPU has no AVX2";
constexpr const char* kNoAvx512Reason = "this CPU has no AVX-512F";
#else
constexpr const char* kNoAvx2Reason = "this build has no AVX2 kernels (not x86-64)";
constexpr const char* kNoAvx512Reason = "this build has no AVX-512 kernels (not x86-64)";
#endif

bool CpuHasAvx512() {
#if defined(IRONKIT_HAVE_AVX2_KERNELS)
  return __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}

}  // namespace

SimdLevel ResolveSimd(SimdLevel requested) {
  switch (requested) {
    case SimdLevel::kAuto:
      if (CpuHasAvx512()) return SimdLevel::kAvx512;
      return CpuHasAvx2() ? SimdLevel::kAvx2 : SimdLevel::kSse2;
    case SimdLevel::kSse2:
      return requested;
    case SimdLevel::kAvx2:
      IRONKIT_CHECK(CpuHasAvx2(), "simd = avx2 is not available: ", kNoAvx2Reason,
                    " (use auto or sse2)");
      return requested;
    case SimdLevel::kAvx512:
      IRONKIT_CHECK(CpuHasAvx512(), "simd = avx512 is not available: ", kNoAvx512Reason,
                    " (use auto or sse2)");
      return requested;
  }
  return SimdLevel::kSse2;
}

const char* SimdName(SimdLevel level) {
  switch (level) {
    case SimdLevel::kAuto:
      return "auto";
    case SimdLevel::kSse2:
      return "sse2";
    case SimdLevel::kAvx2:
      return "avx2";
    case SimdLevel::kAvx512:
      return "avx512";
  }
  return "?";
}

SimdLevel ParseSimd(const std::string& name) {
  for (SimdLevel level : {SimdLevel::kAuto, SimdLevel::kSse2, SimdLevel::kAvx2, SimdLevel::kAvx512}) {
    if (name == SimdName(level)) return level;
  }
  throw Error("simd = '" + name + "' is invalid: must be auto, sse2, avx2 or avx512");
}

std::vector<SimdLevel> AvailableSimdLevels() {
  std::vector<SimdLevel> levels{SimdLevel::kSse2};
  if (CpuHasAvx2()) levels.push_back(SimdLevel::kAvx2);
  if (CpuHasAvx512()) levels.push_back(SimdLevel::kAvx512);
  return levels;
}

}  // namespace ironkit
