// Normal options and the fast path's entry point; the kernel is normals_fast.cc.
#include <cmath>

#include "core/check.h"
#include "perception/normals.h"
#include "perception/simd_dispatch.h"

namespace ironkit {

void NormalOptions::Check() const {
  IRONKIT_CHECK_OPTION(std::isfinite(radius) && radius > 0.0, "NormalOptions.radius", radius,
                       "finite and > 0 (m)");
  IRONKIT_CHECK_OPTION(viewpoint.allFinite(), "NormalOptions.viewpoint",
                       viewpoint.transpose(), "finite");
  IRONKIT_CHECK_OPTION(threads >= 0, "NormalOptions.threads", threads, ">= 0 (0 = all cores)");
  IRONKIT_CHECK_OPTION(cells_per_radius >= 0, "NormalOptions.cells_per_radius",
                       cells_per_radius, ">= 0 (0 = automatic)");
}

NormalsResult EstimateNormals(const std::vector<Vec3f>& points, const NormalOptions& options) {
  options.Check();
#if defined(IRONKIT_HAVE_AVX2_KERNELS)
  if (ResolveSimd(options.simd) == SimdLevel::kAvx512) return avx512::EstimateNormalsFast(points, options);
  if (ResolveSimd(options.simd) == SimdLevel::kAvx2) return avx2::EstimateNormalsFast(points, options);
#else
  ResolveSimd(options.simd);  // rejects avx2 with a clear error
#endif
  return sse2::EstimateNormalsFast(points, options);
}

}  // namespace ironkit
