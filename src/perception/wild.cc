// WiLD options and the fast path's entry point; the kernel is wild_fast.cc.
#include <cmath>

#include "core/check.h"
#include "perception/simd_dispatch.h"
#include "perception/wild.h"

namespace ironkit {

void WildOptions::Check() const {
  IRONKIT_CHECK_OPTION(std::isfinite(radius) && radius > 0.0, "WildOptions.radius", radius,
                       "finite and > 0 (m)");
  IRONKIT_CHECK_OPTION(threads >= 0, "WildOptions.threads", threads, ">= 0 (0 = all cores)");
  IRONKIT_CHECK_OPTION(cells_per_radius >= 0, "WildOptions.cells_per_radius", cells_per_radius,
                       ">= 0 (0 = automatic)");
}

std::vector<float> ComputeWild(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                               const WildOptions& options, std::vector<int>* neighbor_counts) {
  options.Check();
  IRONKIT_CHECK(points.size() == normals.size(), "ComputeWild: ", points.size(), " points but ",
                normals.size(), " normals (must be one per point)");
#if defined(IRONKIT_HAVE_AVX2_KERNELS)
  if (ResolveSimd(options.simd) == SimdLevel::kAvx512) return avx512::ComputeWildFast(points, normals, options, neighbor_counts);
  if (ResolveSimd(options.simd) == SimdLevel::kAvx2) {
    return avx2::ComputeWildFast(points, normals, options, neighbor_counts);
  }
#else
  ResolveSimd(options.simd);  // rejects avx2 with a clear error
#endif
  return sse2::ComputeWildFast(points, normals, options, neighbor_counts);
}

}  // namespace ironkit
