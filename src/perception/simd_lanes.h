// Fixed-width float lanes for the ball kernels, written once with GCC vector extensions and
// compiled once per instruction set (src/perception/CMakeLists.txt builds the kernels as
// an SSE2 object library and an AVX2 one; simd_dispatch.h picks one at run time). Why not
// only the SSE2 baseline: the single-point ball tests are about half of normals + WiLD, and
// 8 lanes made them measurably faster on the build machine (see the issue-6 closing note).
//
// Everything here lives in namespace ironkit::IRONKIT_SIMD_NS (sse2, avx2): the same inline
// functions compiled with different instruction sets must not be merged by the linker.
//
// Exactness: the ball test uses only IEEE float sub/mul/add/compare, lane by lane in
// FLANN's order; the kernel object libraries are compiled with -ffp-contract=off so no
// multiply-add is ever fused, whatever the instruction set.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#ifndef IRONKIT_SIMD_NS
#error "IRONKIT_SIMD_NS must name the instruction-set namespace (set by CMake)"
#endif

namespace ironkit::IRONKIT_SIMD_NS {

#if defined(__AVX512F__)
constexpr int kLanes = 16;
#elif defined(__AVX2__)
constexpr int kLanes = 8;
#else
constexpr int kLanes = 4;
#endif

using VecF = float __attribute__((vector_size(4 * kLanes)));
using VecI = std::int32_t __attribute__((vector_size(4 * kLanes)));  // masks: -1 or 0
using VecD = double __attribute__((vector_size(8 * kLanes)));        // kLanes doubles

inline VecF Load(const float* p) {
  VecF v;
  std::memcpy(&v, p, sizeof v);  // unaligned load
  return v;
}
inline VecF Splat(float x) { return VecF{} + x; }
inline VecI SplatI(std::int32_t x) { return VecI{} + x; }
inline VecI Iota() {
  VecI v{};
  for (int l = 0; l < kLanes; ++l) v[l] = l;
  return v;
}
// v where the mask is set, +0 elsewhere.
inline VecF Keep(VecI mask, VecF v) { return reinterpret_cast<VecF>(reinterpret_cast<VecI>(v) & mask); }
inline VecF Abs(VecF v) {
  return reinterpret_cast<VecF>(reinterpret_cast<VecI>(v) & SplatI(0x7fffffff));
}
inline VecF Max(VecF a, VecF b) { return a > b ? a : b; }
// Bit l set when lane l of the mask is set.
inline unsigned MoveMask(VecI mask) {
#if defined(__AVX512F__)
  return static_cast<unsigned>(
      _mm512_cmpneq_epi32_mask(reinterpret_cast<__m512i>(mask), _mm512_setzero_si512()));
#elif defined(__AVX2__)
  return static_cast<unsigned>(_mm256_movemask_ps(reinterpret_cast<__m256>(mask)));
#elif defined(__SSE2__)
  return static_cast<unsigned>(_mm_movemask_ps(reinterpret_cast<__m128>(mask)));
#else
  unsigned bits = 0;
  for (int l = 0; l < kLanes; ++l) bits |= (mask[l] != 0 ? 1u : 0u) << l;
  return bits;
#endif
}
// Sum of the lanes, pairwise in a fixed order.
inline double SumLanes(VecD v) {
  double s[kLanes];
  for (int l = 0; l < kLanes; ++l) s[l] = v[l];
  for (int width = kLanes / 2; width > 0; width /= 2) {
    for (int l = 0; l < width; ++l) s[l] += s[l + width];
  }
  return s[0];
}

// N running sums per lane: float for the inner loops, spilled into double lanes every few
// points so float rounding stays bounded (a horizontal sum per spill cost as much as the
// ball tests themselves).
template <int N>
struct LaneSums {
  VecF f[N];
  VecD d[N];
  void Spill() {
    for (int k = 0; k < N; ++k) {
      d[k] += __builtin_convertvector(f[k], VecD);
      f[k] = VecF{};
    }
  }
};

}  // namespace ironkit::IRONKIT_SIMD_NS
