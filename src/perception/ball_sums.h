// Sums over the exact ball of every point on a BallGrid (neighbors.h): whole-chunk
// aggregates where a chunk is inside the ball, single-point tests (kLanes at a time) only in
// the chunks the sphere cuts. Compiled once per instruction set (simd_lanes.h).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/threads.h"
#include "perception/neighbors.h"
#include "perception/simd_lanes.h"

namespace ironkit::IRONKIT_SIMD_NS {

// Ball membership of the kLanes points at sorted positions j.. (all-ones lanes inside),
// with d = q - p kept for kernels that need it: lane by lane the same float operations, in
// the same order, as BallGrid::InBall (and so as FLANN), hence the same decisions. Lanes
// not in `valid` are cleared (their loads may read the next chunk or the padding).
struct BallLanes {
  VecF dx, dy, dz;
  VecI in;
};
inline BallLanes TestBall(const float* x, const float* y, const float* z, std::uint32_t j,
                          VecI valid, VecF qx, VecF qy, VecF qz, VecF r2) {
  BallLanes b;
  b.dx = qx - Load(x + j);
  b.dy = qy - Load(y + j);
  b.dz = qz - Load(z + j);
  VecF d2 = b.dx * b.dx;
  d2 = d2 + b.dy * b.dy;
  d2 = d2 + b.dz * b.dz;
  b.in = valid & (d2 < r2);
  return b;
}
inline BallLanes TestBall(const BallGrid& grid, std::uint32_t j, VecI valid, VecF qx, VecF qy,
                          VecF qz, VecF r2) {
  return TestBall(grid.x(), grid.y(), grid.z(), j, valid, qx, qy, qz, r2);
}

// The single points of the cut chunks (starts begin[0..n), sizes count[0..n)) against one
// query point q, into the float lane sums f (overwritten). Candidate coordinates come from
// the kernel (CandidateCoords: the grid's, or a copy with points it must skip at +inf). A
// helper with its own accumulator array: inlined into the query loop, GCC kept the
// accumulators in stack slots (a store-to-load chain per lane group, ~2x slower WiLD).
template <class Kernel>
[[gnu::noinline]] void AddChunks(const Kernel& kernel, VecF* f, const VecF* q, VecF r2,
                                 const std::uint32_t* begin, const std::uint32_t* count,
                                 std::uint32_t n) {
  constexpr int N = Kernel::kSums;
  constexpr int kSteps = static_cast<int>(BallGrid::kChunkPoints) / kLanes;
  const float* x = kernel.CandidateCoords(0);
  const float* y = kernel.CandidateCoords(1);
  const float* z = kernel.CandidateCoords(2);
  VecF acc[N];
  for (int k = 0; k < N; ++k) acc[k] = VecF{};
  for (std::uint32_t t = 0; t < n; ++t) {
    const std::uint32_t j0 = begin[t];
    const auto n_chunk = static_cast<std::int32_t>(count[t]);
    const VecI size = SplatI(n_chunk);
    // AVX-512: exactly one step. Narrower kernels stop after the chunk's last point (a
    // fixed 16 / kLanes steps made the AVX2 and SSE2 kernels slower than whole cells).
    for (int step = 0; step < kSteps && (step == 0 || step * kLanes < n_chunk); ++step) {
      const std::uint32_t j = j0 + static_cast<std::uint32_t>(step * kLanes);
      const VecI valid = SplatI(step * kLanes) + Iota() < size;
      kernel.Accumulate(acc, TestBall(x, y, z, j, valid, q[0], q[1], q[2], r2), j);
    }
  }
  for (int k = 0; k < N; ++k) f[k] = acc[k];
}

// BallGrid::Candidates(q) with the cells of CellRows classified kLanes at a time in float
// (the rounding, ~1e-7 relative, is far inside the 1e-5 margin of inside_take/inside_skip;
// the lists are the same up to cells within that margin, which stay exact either way).
// Measured: the scalar double version was 5-6 % of normals + WiLD at 2 cells per radius and
// the main cost of finer grids.
inline void SimdCandidates(const BallGrid& grid, std::size_t q, std::vector<std::uint32_t>* rows,
                           std::vector<std::uint32_t>* full, std::vector<std::uint32_t>* band) {
  grid.CellRows(q, rows);
  std::size_t total = 0;
  for (std::size_t r = 0; r < rows->size(); r += 2) total += (*rows)[r + 1] - (*rows)[r];
  full->resize(total + kLanes);
  band->resize(total + kLanes);
  const BallGrid::Cell& cq = grid.cell(q);
  VecF qlo[3], qhi[3];
  for (int a = 0; a < 3; ++a) {
    qlo[a] = Splat(cq.lo[a]);
    qhi[a] = Splat(cq.hi[a]);
  }
  const VecF take = Splat(static_cast<float>(grid.inside_take()));
  const VecF skip = Splat(static_cast<float>(grid.inside_skip()));
  const VecF zero{};
  std::uint32_t n_full = 0, n_band = 0;
  for (std::size_t r = 0; r < rows->size(); r += 2) {
    const std::uint32_t begin = (*rows)[r], end = (*rows)[r + 1];
    const VecI vend = SplatI(static_cast<std::int32_t>(end));
    for (std::uint32_t c = begin; c < end; c += kLanes) {
      VecF gap2 = zero, far2 = zero;
      for (int a = 0; a < 3; ++a) {
        const VecF lo = Load(grid.cell_box(a) + c), hi = Load(grid.cell_box(3 + a) + c);
        const VecF gap = Max(zero, Max(lo - qhi[a], qlo[a] - hi));
        const VecF far = Max(hi - qlo[a], qhi[a] - lo);
        gap2 = gap2 + gap * gap;
        far2 = far2 + far * far;
      }
      const VecI valid = SplatI(static_cast<std::int32_t>(c)) + Iota() < vend;
      const unsigned keep = MoveMask(valid & ~(gap2 > skip));
      const unsigned in = MoveMask(far2 < take) & keep;
      n_full += CompressIndices(in, c, full->data() + n_full);
      n_band += CompressIndices(keep & ~in, c, band->data() + n_band);
    }
  }
  full->resize(n_full);
  band->resize(n_band);
}

// Kernel (all const, thread-safe):
//   using Agg = ...;                       // value-initialised Agg is the zero sum
//   // The sum over chunk k (BallGrid::Chunk), relative to the origin of query cell q.
//   Agg ChunkAgg(uint32_t k, uint32_t q) const;
//   void Add(Agg* a, const Agg& b) const;
//   static constexpr int kSums = ...;      // running sums per single point
//   // Coordinates (axis 0-2, sorted order, padded like BallGrid::x()) of the single points
//   // tested: the grid's, or a copy where points the kernel skips lie at +inf.
//   const float* CandidateCoords(int axis) const;
//   // Adds the points at sorted positions j.. that TestBall found inside (b.in; b.d = q - p)
//   // to the kSums float lane sums `f`. Inlined into the chunk loop.
//   void Accumulate(VecF* f, const BallLanes& b, uint32_t j) const;
//   // a += the single points' sums (kSums, in the order of f) of the point (qx, qy, qz)
//   // of cell query_cell.
//   void AddSingles(Agg* a, const double* sums, float qx, float qy, float qz,
//                   uint32_t query_cell) const;
//   bool Wanted(uint32_t i) const;         // false: Finish is not called for i
//   void Finish(uint32_t i, const Agg& a); // i = sorted position; writes i's result only
// Each point's sum runs in a fixed order (full chunks, inside chunks, then the single
// points of the cut chunks, all in grid order), so the result is the same for any thread
// count.
//
// Per query point the unit of work is the chunk (<= 16 points, tight bounds; neighbors.h):
// the chunks of the cells near the query cell are classified 16 at a time, the inside and
// cut ones are compressed into two index lists without a branch per chunk, the inside
// ones are added as aggregates and each cut one is one straight-line 16-lane ball test.
// Measured on the 538k-point room scan (1 thread, AVX-512): the former per-cell loop (runs
// of 1-4 lane groups per cut cell, a data-dependent branch per band cell and per run)
// tested 349 points per normal ball and 957 per WiLD ball and spent most of its time in
// branch misses; see README "Speed (normals + WiLD)" for the figures after.
template <class Kernel>
void SumOverBalls(const BallGrid& grid, int threads, Kernel& kernel) {
  using Agg = typename Kernel::Agg;
  constexpr std::size_t W = kLanes;
  constexpr int kSteps = static_cast<int>(BallGrid::kChunkPoints) / kLanes;  // lane groups per chunk
  static_assert(kSteps >= 1 && kSteps * kLanes == static_cast<int>(BallGrid::kChunkPoints));
  struct alignas(64) Scratch {  // one per thread, on cache lines of its own
    std::vector<std::uint32_t> rows, full, band;
    std::vector<Agg> band_aggs;             // per band chunk, rebased to the query cell
    std::vector<std::uint32_t> begin, count;  // per band chunk
    std::vector<float> box;  // band chunk boxes, SoA in groups of kLanes: lo x,y,z, hi x,y,z
    std::vector<std::uint32_t> inside;             // per query point: inside band slots
    std::vector<std::uint32_t> cut_begin, cut_count;  // per query point: the cut chunks
  };
  std::vector<Scratch> scratch(static_cast<std::size_t>(ResolveThreads(threads)));
  ForEachCell(grid, threads, [&](int thread, std::size_t q) {
    Scratch& s = scratch[static_cast<std::size_t>(thread)];
    const BallGrid::Cell& cq = grid.cell(q);
    bool any = false;
    for (std::uint32_t i = cq.begin; i < cq.end && !any; ++i) any = kernel.Wanted(i);
    if (!any) return;
    const auto qc = static_cast<std::uint32_t>(q);
    SimdCandidates(grid, q, &s.rows, &s.full, &s.band);
    Agg shared{};
    for (std::uint32_t c : s.full) {
      for (std::uint32_t k = grid.cell(c).chunk_begin; k < grid.cell(c).chunk_end; ++k) {
        kernel.Add(&shared, kernel.ChunkAgg(k, qc));
      }
    }
    std::size_t nb = 0;
    for (std::uint32_t c : s.band) nb += grid.cell(c).chunk_end - grid.cell(c).chunk_begin;
    // Band chunk boxes in SoA groups of W (padding boxes at +inf are outside every ball),
    // so one point classifies W chunks at once, in float: the rounding (~1e-7 relative)
    // is far inside the 1e-5 margin of inside_take/inside_skip.
    const std::size_t groups = (nb + W - 1) / W;
    s.box.resize(groups * 6 * W);
    if (nb % W != 0) {  // +inf boxes in the last group's unused lanes
      float* last = &s.box[(groups - 1) * 6 * W];
      for (int a = 0; a < 6; ++a) {
        std::fill(last + W * a + nb % W, last + W * (a + 1), std::numeric_limits<float>::infinity());
      }
    }
    s.band_aggs.resize(nb);
    // Whole groups: the compressed stores write up to W slots past the last.
    s.begin.resize(groups * W);
    s.count.resize(groups * W);
    s.inside.resize(nb + W);
    s.cut_begin.resize(nb + W);
    s.cut_count.resize(nb + W);
    std::size_t slot = 0;
    for (std::uint32_t c : s.band) {
      for (std::uint32_t k = grid.cell(c).chunk_begin; k < grid.cell(c).chunk_end; ++k, ++slot) {
        const BallGrid::Chunk& chunk = grid.chunk(k);
        s.band_aggs[slot] = kernel.ChunkAgg(k, qc);
        s.begin[slot] = chunk.begin;
        s.count[slot] = chunk.count;
        float* g = &s.box[(slot / W) * 6 * W + slot % W];
        for (int a = 0; a < 3; ++a) {
          g[W * a] = chunk.lo[a];
          g[W * (a + 3)] = chunk.hi[a];
        }
      }
    }
    const VecF take = Splat(static_cast<float>(grid.inside_take()));
    const VecF skip = Splat(static_cast<float>(grid.inside_skip()));
    const VecF zero{};
    const VecF r2 = Splat(grid.radius_sq());
    const float* x = grid.x();
    const float* y = grid.y();
    const float* z = grid.z();
    for (std::uint32_t i = cq.begin; i < cq.end; ++i) {
      if (!kernel.Wanted(i)) continue;
      const float qx = x[i], qy = y[i], qz = z[i];
      const VecF p[3] = {Splat(qx), Splat(qy), Splat(qz)};
      std::uint32_t n_inside = 0, n_cut = 0;
      for (std::size_t g = 0; g < groups; ++g) {
        const float* box = &s.box[g * 6 * W];
        VecF gap2 = zero, far2 = zero;
        for (int a = 0; a < 3; ++a) {
          const VecF below = p[a] - Load(box + W * a);        // p - lo
          const VecF above = Load(box + W * (a + 3)) - p[a];  // hi - p
          // Since lo <= hi: the gap is max(0, -min(below, above)) and the far side is
          // max(below, above) (= max(|below|, |above|)); fewer operations, same values.
          const VecF gap = Max(zero, zero - Min(below, above));
          const VecF far = Max(below, above);
          gap2 = gap2 + gap * gap;
          far2 = far2 + far * far;
        }
        // Padding lanes (boxes at +inf) are outside: never inside, never cut.
        const unsigned inside = MoveMask(far2 < take);
        const unsigned cut = ~MoveMask(gap2 > skip) & ~inside & ((1u << W) - 1);
        const auto base = static_cast<std::uint32_t>(W * g);
        n_inside += CompressIndices(inside, base, s.inside.data() + n_inside);
        // The cut chunks' starts and sizes themselves (not their slots): one dependent
        // load less per chunk in AddChunks.
        CompressValues(cut, s.begin.data() + base, s.cut_begin.data() + n_cut);
        n_cut += CompressValues(cut, s.count.data() + base, s.cut_count.data() + n_cut);
      }
      Agg sum = shared;
      for (std::uint32_t t = 0; t < n_inside; ++t) kernel.Add(&sum, s.band_aggs[s.inside[t]]);
      // The cut chunks' points, one chunk (kSteps lane groups) per step; the float lane
      // sums go into the double lanes every W chunks, so no lane sums more than ~16 points
      // in float.
      VecD lanes[Kernel::kSums];
      for (int k = 0; k < Kernel::kSums; ++k) lanes[k] = VecD{};
      for (std::uint32_t t0 = 0; t0 < n_cut; t0 += static_cast<std::uint32_t>(W)) {
        const std::uint32_t t1 = std::min<std::uint32_t>(n_cut, t0 + static_cast<std::uint32_t>(W));
        VecF f[Kernel::kSums];
        AddChunks(kernel, f, p, r2, s.cut_begin.data() + t0, s.cut_count.data() + t0, t1 - t0);
        for (int k = 0; k < Kernel::kSums; ++k) lanes[k] += __builtin_convertvector(f[k], VecD);
      }
      double singles[Kernel::kSums];
      for (int k = 0; k < Kernel::kSums; ++k) singles[k] = SumLanes(lanes[k]);
      kernel.AddSingles(&sum, singles, qx, qy, qz, qc);
      kernel.Finish(i, sum);
    }
  });
}

}  // namespace ironkit::IRONKIT_SIMD_NS
