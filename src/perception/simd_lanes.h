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
inline VecF Min(VecF a, VecF b) { return a < b ? a : b; }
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
// Writes base + l for every set bit l of mask, in increasing order, to out[0..) and returns
// how many; out must have kLanes writable slots. AVX-512: one register compress and a full
// store (no branch per bit; the memory form of vpcompressd is slow on AMD Zen 4/5).
inline unsigned CompressIndices(unsigned mask, std::uint32_t base, std::uint32_t* out) {
#if defined(__AVX512F__)
  const __m512i index = _mm512_add_epi32(
      _mm512_set1_epi32(static_cast<int>(base)),
      _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0));
  _mm512_storeu_si512(out, _mm512_maskz_compress_epi32(static_cast<__mmask16>(mask), index));
  return static_cast<unsigned>(__builtin_popcount(mask));
#else
  unsigned n = 0;
  for (; mask != 0; mask &= mask - 1) out[n++] = base + static_cast<std::uint32_t>(__builtin_ctz(mask));
  return n;
#endif
}

// Writes values[l] for every set bit l of mask, in increasing order, to out[0..) and returns
// how many; values has kLanes readable slots, out kLanes writable ones.
inline unsigned CompressValues(unsigned mask, const std::uint32_t* values, std::uint32_t* out) {
#if defined(__AVX512F__)
  const __m512i v = _mm512_loadu_si512(values);
  _mm512_storeu_si512(out, _mm512_maskz_compress_epi32(static_cast<__mmask16>(mask), v));
  return static_cast<unsigned>(__builtin_popcount(mask));
#else
  unsigned n = 0;
  for (; mask != 0; mask &= mask - 1) out[n++] = values[__builtin_ctz(mask)];
  return n;
#endif
}

// Sum of the lanes, pairwise in a fixed order: lane l += lane l + width for width = kLanes/2,
// kLanes/4, ..., 1, as whole half-vector adds (a scalar loop through the stack was ~5 % of
// the normals kernel).
// (Only the widths up to kLanes doubles are declared: wider vector types in a narrower
// instruction set trigger GCC's ABI warnings.)
using VecD2 = double __attribute__((vector_size(16)));
using VecD4 = double __attribute__((vector_size(32)));
template <class Half, class V>
inline Half AddHalves(V v) {  // lane l + lane l + width, as one vector add
  Half lo, hi;
  std::memcpy(&lo, &v, sizeof lo);
  std::memcpy(&hi, reinterpret_cast<const char*>(&v) + sizeof lo, sizeof hi);
  return lo + hi;
}
inline double PairwiseSum(VecD2 v) { return v[0] + v[1]; }
inline double PairwiseSum(VecD4 v) { return PairwiseSum(AddHalves<VecD2>(v)); }
#if defined(__AVX2__) || defined(__AVX512F__)
using VecD8 = double __attribute__((vector_size(64)));
inline double PairwiseSum(VecD8 v) { return PairwiseSum(AddHalves<VecD4>(v)); }
#endif
#if defined(__AVX512F__)
using VecD16 = double __attribute__((vector_size(128)));
inline double PairwiseSum(VecD16 v) { return PairwiseSum(AddHalves<VecD8>(v)); }
#endif
inline double SumLanes(VecD v) { return PairwiseSum(v); }

}  // namespace ironkit::IRONKIT_SIMD_NS
