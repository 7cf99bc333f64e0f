// Sums over the exact ball of every point on a BallGrid (neighbors.h): whole-cell
// aggregates where a cell is inside the ball, single-point tests (kLanes at a time) only in
// the cells the sphere cuts. Compiled once per instruction set (simd_lanes.h).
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
// the same order, as BallGrid::InBall (and so as FLANN), hence the same decisions. Lanes at
// positions >= end are cleared (their loads may read the next cell or the padding).
struct BallLanes {
  VecF dx, dy, dz;
  VecI in;
};
inline BallLanes TestBall(const BallGrid& grid, std::uint32_t j, VecI end, VecF qx, VecF qy,
                          VecF qz, VecF r2) {
  BallLanes b;
  b.dx = qx - Load(grid.x() + j);
  b.dy = qy - Load(grid.y() + j);
  b.dz = qz - Load(grid.z() + j);
  VecF d2 = b.dx * b.dx;
  d2 = d2 + b.dy * b.dy;
  d2 = d2 + b.dz * b.dz;
  const VecI valid = (SplatI(static_cast<std::int32_t>(j)) + Iota()) < end;
  b.in = valid & (d2 < r2);
  return b;
}

// The single points of sorted positions [begin, end) against one query point q (x, y, z
// lanes), into its float lane sums f. Accumulators stay in registers for the whole range.
template <class Kernel>
[[gnu::always_inline]] inline void AddRange(const Kernel& kernel, const BallGrid& grid, VecF* f,
                                            const VecF* q, VecF r2, std::uint32_t begin,
                                            std::uint32_t end) {
  constexpr int N = Kernel::kSums;
  VecF acc[N];
  for (int k = 0; k < N; ++k) acc[k] = f[k];
  const VecI vend = SplatI(static_cast<std::int32_t>(end));
  for (std::uint32_t j = begin; j < end; j += kLanes) {
    kernel.Accumulate(acc, TestBall(grid, j, vend, q[0], q[1], q[2], r2), j);
  }
  for (int k = 0; k < N; ++k) f[k] = acc[k];
}

// Kernel (all const, thread-safe):
//   using Agg = ...;                       // value-initialised Agg is the zero sum
//   const Agg& CellAgg(uint32_t c) const;  // sum over cell c, relative to cell c's origin
//   Agg Rebase(const Agg& a, uint32_t from_cell, uint32_t to_cell) const;  // change origin
//   void Add(Agg* a, const Agg& b) const;
//   static constexpr int kSums = ...;      // running sums per single point
//   // Adds the points at sorted positions j.. that TestBall found inside (b.in; b.d = q - p)
//   // to the kSums float lane sums `f`. Inlined into the range loop (AddRange).
//   void Accumulate(VecF* f, const BallLanes& b, uint32_t j) const;
//   // a += the single points' sums (kSums, in the order of f) of the point (qx, qy, qz)
//   // of cell query_cell.
//   void AddSingles(Agg* a, const double* sums, float qx, float qy, float qz,
//                   uint32_t query_cell) const;
//   bool Wanted(uint32_t i) const;         // false: Finish is not called for i
//   void Finish(uint32_t i, const Agg& a); // i = sorted position; writes i's result only
// Each point's sum runs in a fixed order (full cells, then band cells in grid order), so
// the result is the same for any thread count.
template <class Kernel>
void SumOverBalls(const BallGrid& grid, int threads, Kernel& kernel) {
  using Agg = typename Kernel::Agg;
  struct Scratch {
    std::vector<std::uint32_t> full, band;
    std::vector<Agg> band_aggs;
    std::vector<float> box;  // band boxes, SoA in groups of kLanes: lo x,y,z, hi x,y,z
  };
  constexpr std::size_t W = kLanes;
  std::vector<Scratch> scratch(static_cast<std::size_t>(ResolveThreads(threads)));
  ForEachCell(grid, threads, [&](int thread, std::size_t q) {
    Scratch& s = scratch[static_cast<std::size_t>(thread)];
    const BallGrid::Cell& cq = grid.cell(q);
    bool any = false;
    for (std::uint32_t i = cq.begin; i < cq.end && !any; ++i) any = kernel.Wanted(i);
    if (!any) return;
    const auto qc = static_cast<std::uint32_t>(q);
    grid.Candidates(q, &s.full, &s.band);
    Agg shared{};
    for (std::uint32_t c : s.full) kernel.Add(&shared, kernel.Rebase(kernel.CellAgg(c), c, qc));
    const std::size_t nb = s.band.size();
    s.band_aggs.resize(nb);
    for (std::size_t k = 0; k < nb; ++k) {
      s.band_aggs[k] = kernel.Rebase(kernel.CellAgg(s.band[k]), s.band[k], qc);
    }
    // Band boxes in SoA groups of W (padding boxes at +inf are outside every ball), so one
    // point classifies W cells at once, in float: the rounding (~1e-7 relative) is far
    // inside the 1e-5 margin of inside_take/inside_skip.
    const std::size_t groups = (nb + W - 1) / W;
    s.box.assign(groups * 6 * W, std::numeric_limits<float>::infinity());
    for (std::size_t k = 0; k < nb; ++k) {
      const BallGrid::Cell& c = grid.cell(s.band[k]);
      float* g = &s.box[(k / W) * 6 * W + k % W];
      for (int a = 0; a < 3; ++a) {
        g[W * a] = c.lo[a];
        g[W * (a + 3)] = c.hi[a];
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
      Agg sum = shared;
      const VecF p[3] = {Splat(qx), Splat(qy), Splat(qz)};
      LaneSums<Kernel::kSums> lanes{};
      std::uint32_t unspilled = 0;  // points in the float lanes since the last spill
      // Partial cells adjacent in memory (a column's consecutive cells) are tested as one
      // range: fewer half-empty lane groups.
      std::uint32_t pending_begin = 0, pending_end = 0;
      const auto run_pending = [&] {
        if (pending_end == pending_begin) return;
        AddRange(kernel, grid, lanes.f, p, r2, pending_begin, pending_end);
        unspilled += pending_end - pending_begin;
        pending_begin = pending_end = 0;
        // Bounded float partial sums: into the double lanes every ~16 points per lane.
        if (unspilled >= 16 * W) {
          lanes.Spill();
          unspilled = 0;
        }
      };
      for (std::size_t g = 0; g < groups; ++g) {
        const float* box = &s.box[g * 6 * W];
        VecF gap2 = zero, far2 = zero;
        for (int a = 0; a < 3; ++a) {
          const VecF below = p[a] - Load(box + W * a);        // p - lo
          const VecF above = Load(box + W * (a + 3)) - p[a];  // hi - p
          const VecF gap = Max(zero, Max(-below, -above));
          const VecF far = Max(Abs(below), Abs(above));
          gap2 = gap2 + gap * gap;
          far2 = far2 + far * far;
        }
        const unsigned outside = MoveMask(gap2 > skip);
        if (outside == (1u << W) - 1) continue;
        const unsigned inside = MoveMask(far2 < take);
        const std::size_t lanes_here = std::min<std::size_t>(W, nb - W * g);
        for (std::size_t l = 0; l < lanes_here; ++l) {
          if (outside & (1u << l)) continue;
          const std::size_t k = W * g + l;
          if (inside & (1u << l)) {
            kernel.Add(&sum, s.band_aggs[k]);
            continue;
          }
          const BallGrid::Cell& c = grid.cell(s.band[k]);
          if (pending_end != c.begin) {
            run_pending();
            pending_begin = c.begin;
          }
          pending_end = c.end;
        }
      }
      run_pending();
      lanes.Spill();
      double singles[Kernel::kSums];
      for (int k = 0; k < Kernel::kSums; ++k) singles[k] = SumLanes(lanes.d[k]);
      kernel.AddSingles(&sum, singles, qx, qy, qz, qc);
      kernel.Finish(i, sum);
    }
  });
}

}  // namespace ironkit::IRONKIT_SIMD_NS
