// Exact fixed-radius ball neighbourhoods on a uniform grid, for the descriptor kernels
// (normals, WiLD). Why not a kd-tree: the PCL way spends ~2/3 of its time sorting
// radius-search results and most of the rest walking the tree, although normals and WiLD
// only need SUMS over the ball. Here points are bucketed into cubic cells of a fraction of
// the radius; a kernel keeps per-cell aggregates (count, sums) and, for the points of one
// query cell, adds whole cells that lie inside every ball of that cell once, cells inside
// the ball of one point as one aggregate, and tests single points only in the cells the
// sphere cuts. The membership test of a single point is bit-for-bit the one FLANN's
// kd-tree uses inside pcl::search::KdTree::radiusSearch (float squared distance summed
// x, y, z in that order, strictly less than float(r * r)), and whole cells are taken or
// skipped only with a safety margin far larger than float rounding, so the neighbourhoods
// are exactly the kd-tree's. No sorting of neighbours, no atomics: every point's sum runs
// in a fixed order, so results do not depend on the thread count.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/threads.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#define IRONKIT_BALL_SSE2 1
#endif

#include "core/scan.h"

namespace ironkit {

class BallGrid {
 public:
  struct Cell {
    std::uint32_t begin = 0, end = 0;  // range of sorted positions
    std::int32_t iz = 0;               // z index of the cell within its column
    Eigen::Vector3f lo, hi;            // tight bounds of the cell's points
  };
  enum class Overlap { kOutside, kInside, kPartial };

  // cells_per_radius = 0 picks the cell size from the point density (see neighbors.cc).
  // @throws Error when radius <= 0, cells_per_radius < 0, or a point is not finite.
  BallGrid(const std::vector<Vec3f>& points, double radius, int cells_per_radius = 0);

  double radius() const { return radius_; }
  float radius_sq() const { return radius_sq_; }  // float(r * r), as FLANN compares
  double cell_size() const { return cell_size_; }
  std::size_t num_points() const { return order_.size(); }
  std::size_t num_cells() const { return cells_.size(); }
  const Cell& cell(std::size_t c) const { return cells_[c]; }
  // sorted position -> input index; cells are ranges of sorted positions.
  const std::vector<std::uint32_t>& order() const { return order_; }
  // Coordinates in sorted order, padded with 3 zeros after the last point (see BallMask4).
  const float* x() const { return x_.data(); }
  const float* y() const { return y_.data(); }
  const float* z() const { return z_.data(); }

  // Cells that may intersect the ball of some point of query cell q. `full` receives the
  // cells inside the ball of EVERY point of q (q itself usually among them), `band` the
  // others that are not outside all balls. Both in a fixed (grid) order.
  void Candidates(std::size_t q, std::vector<std::uint32_t>* full,
                  std::vector<std::uint32_t>* band) const;

  // Where cell c lies relative to the ball of radius r around (px, py, pz).
  Overlap Classify(const Cell& c, float px, float py, float pz) const {
    // Exact in double for float inputs up to one rounding per product/sum: compared
    // against float(r*r) with a relative margin of 1e-5 (float rounding is ~2.4e-7).
    double gap2 = 0.0, far2 = 0.0;
    const float p[3] = {px, py, pz};
    for (int a = 0; a < 3; ++a) {
      const double below = static_cast<double>(p[a]) - c.lo[a];  // >= 0 when p >= lo
      const double above = static_cast<double>(c.hi[a]) - p[a];  // >= 0 when p <= hi
      const double gap = below < 0.0 ? -below : (above < 0.0 ? -above : 0.0);
      const double abs_below = below < 0.0 ? -below : below;
      const double abs_above = above < 0.0 ? -above : above;
      const double far = abs_below > abs_above ? abs_below : abs_above;
      gap2 += gap * gap;
      far2 += far * far;
    }
    if (gap2 > inside_skip_) return Overlap::kOutside;
    if (far2 < inside_take_) return Overlap::kInside;
    return Overlap::kPartial;
  }

  // Thresholds on squared distances with the safety margin (see Classify).
  double inside_take() const { return inside_take_; }
  double inside_skip() const { return inside_skip_; }

  // The kd-tree's test for sorted position j against the query point (qx, qy, qz).
  bool InBall(float qx, float qy, float qz, std::uint32_t j) const {
    return SquaredDistance(qx, qy, qz, j) < radius_sq_;
  }
  float SquaredDistance(float qx, float qy, float qz, std::uint32_t j) const {
    // Same operations and order as flann::L2_Simple<float>: ((0 + dx^2) + dy^2) + dz^2.
    const float dx = qx - x_[j], dy = qy - y_[j], dz = qz - z_[j];
    float d2 = dx * dx;
    d2 += dy * dy;
    d2 += dz * dz;
    return d2;
  }

  // All sorted positions within the ball of sorted position i, in grid order (for tests
  // and small uses; kernels use Candidates/Classify with aggregates instead).
  void BallOf(std::uint32_t i, std::vector<std::uint32_t>* out) const;
  // Cell of sorted position i.
  std::uint32_t CellOf(std::uint32_t i) const { return cell_of_[i]; }

 private:
  double radius_ = 0.0;
  float radius_sq_ = 0.f;
  double inside_take_ = 0.0;  // far2 below this: every point of the cell is in the ball
  double inside_skip_ = 0.0;  // gap2 above this: no point of the cell is in the ball
  double cell_size_ = 0.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<std::uint32_t> order_;
  std::vector<float> x_, y_, z_;
  std::vector<Cell> cells_;
  std::vector<std::uint32_t> column_begin_;  // nx*ny+1: first cell of each (ix, iy) column
  std::vector<std::uint32_t> cell_of_;       // sorted position -> cell
  std::vector<std::int32_t> cell_ix_, cell_iy_;
};

// Runs body(thread_id, q) for every cell q of the grid, in parallel with `threads` threads
// (0 = default), dynamic schedule. Body writes only results of q's own points.
void ParallelForCells(const BallGrid& grid, int threads, void (*body)(void*, int, std::size_t),
                      void* context);

template <class Body>
void ForEachCell(const BallGrid& grid, int threads, Body&& body) {
  ParallelForCells(
      grid, threads,
      [](void* ctx, int thread, std::size_t q) { (*static_cast<Body*>(ctx))(thread, q); },
      &body);
}


#if IRONKIT_BALL_SSE2
// Ball membership of the 4 points at sorted positions j..j+3 (all-ones lanes inside):
// lane by lane the same float operations, in the same order, as BallGrid::InBall (and so
// as FLANN), hence the same decisions.
// Lanes at positions >= end are cleared (their loads may read the next cell or padding).
inline __m128 BallMask4(const BallGrid& grid, std::uint32_t j, std::uint32_t end, __m128 qx,
                        __m128 qy, __m128 qz, __m128 r2) {
  const __m128i lane = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(j)), _mm_set_epi32(3, 2, 1, 0));
  const __m128 valid =
      _mm_castsi128_ps(_mm_cmplt_epi32(lane, _mm_set1_epi32(static_cast<int>(end))));
  const __m128 dx = _mm_sub_ps(qx, _mm_loadu_ps(grid.x() + j));
  const __m128 dy = _mm_sub_ps(qy, _mm_loadu_ps(grid.y() + j));
  const __m128 dz = _mm_sub_ps(qz, _mm_loadu_ps(grid.z() + j));
  __m128 d2 = _mm_mul_ps(dx, dx);
  d2 = _mm_add_ps(d2, _mm_mul_ps(dy, dy));
  d2 = _mm_add_ps(d2, _mm_mul_ps(dz, dz));
  return _mm_and_ps(valid, _mm_cmplt_ps(d2, r2));
}
// Sum of the 4 lanes in double, in a fixed order.
inline double SumLanes(__m128 v) {
  alignas(16) float f[4];
  _mm_store_ps(f, v);
  return (static_cast<double>(f[0]) + f[1]) + (static_cast<double>(f[2]) + f[3]);
}
#endif

// Sums an aggregate over the exact ball of every point, with whole-cell aggregates where a
// cell is inside the ball. Kernel (all const, thread-safe):
//   using Agg = ...;                       // value-initialised Agg is the zero sum
//   const Agg& CellAgg(uint32_t c) const;  // sum over cell c, relative to cell c's origin
//   Agg Rebase(const Agg& a, uint32_t from_cell, uint32_t to_cell) const;  // change origin
//   void Add(Agg* a, const Agg& b) const;
//   using Lanes = ...;                     // partial sums of single points (e.g. SIMD lanes)
//   // Adds the points of sorted positions [begin, end) (whole cells) inside the ball of
//   // (qx, qy, qz) to `lanes`; query_cell holds that point. Membership: BallMask4 /
//   // BallGrid::InBall. Returns the points visited.
//   uint32_t AddPartial(Lanes* lanes, uint32_t begin, uint32_t end, float qx, float qy,
//                       float qz, uint32_t query_cell) const;
//   // a += lanes (fixed order), lanes = 0; (qx, qy, qz) and query_cell as in AddPartial.
//   void Flush(Agg* a, Lanes* lanes, float qx, float qy, float qz, uint32_t query_cell) const;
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
    std::vector<float> box;  // band boxes, SoA in groups of 4: lo x,y,z, hi x,y,z
  };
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
    const float* x = grid.x();
    const float* y = grid.y();
    const float* z = grid.z();
#if IRONKIT_BALL_SSE2
    // Band boxes in SoA groups of 4 (padding boxes at +inf are outside every ball), so one
    // point classifies 4 cells at once, in float: the rounding (~1e-7 relative) is far
    // inside the 1e-5 margin of inside_take/inside_skip.
    const std::size_t groups = (nb + 3) / 4;
    s.box.assign(groups * 24, std::numeric_limits<float>::infinity());
    for (std::size_t k = 0; k < nb; ++k) {
      const BallGrid::Cell& c = grid.cell(s.band[k]);
      float* g = &s.box[(k / 4) * 24 + k % 4];
      for (int a = 0; a < 3; ++a) {
        g[4 * a] = c.lo[a];
        g[4 * (a + 3)] = c.hi[a];
      }
    }
    const __m128 take = _mm_set1_ps(static_cast<float>(grid.inside_take()));
    const __m128 skip = _mm_set1_ps(static_cast<float>(grid.inside_skip()));
    const __m128 sign = _mm_set1_ps(-0.f);
    const __m128 zero = _mm_setzero_ps();
#endif
    for (std::uint32_t i = cq.begin; i < cq.end; ++i) {
      if (!kernel.Wanted(i)) continue;
      const float qx = x[i], qy = y[i], qz = z[i];
      Agg sum = shared;
      typename Kernel::Lanes lanes{};
      std::uint32_t unflushed = 0;  // points in `lanes` since the last flush
      // Partial cells adjacent in memory (a column's consecutive cells) are tested as one
      // range: fewer half-empty 4-point groups.
      std::uint32_t pending_begin = 0, pending_end = 0;
      const auto run_pending = [&] {
        if (pending_end == pending_begin) return;
        unflushed += kernel.AddPartial(&lanes, pending_begin, pending_end, qx, qy, qz, qc);
        pending_begin = pending_end = 0;
        // Bounded float partial sums: flush to the double sums every ~64 points.
        if (unflushed >= 64) {
          kernel.Flush(&sum, &lanes, qx, qy, qz, qc);
          unflushed = 0;
        }
      };
      const auto partial = [&](const BallGrid::Cell& c) {
        if (pending_end != c.begin) {
          run_pending();
          pending_begin = c.begin;
        }
        pending_end = c.end;
      };
#if IRONKIT_BALL_SSE2
      const __m128 p[3] = {_mm_set1_ps(qx), _mm_set1_ps(qy), _mm_set1_ps(qz)};
      for (std::size_t g = 0; g < groups; ++g) {
        const float* box = &s.box[g * 24];
        __m128 gap2 = zero, far2 = zero;
        for (int a = 0; a < 3; ++a) {
          const __m128 below = _mm_sub_ps(p[a], _mm_load_ps(box + 4 * a));      // p - lo
          const __m128 above = _mm_sub_ps(_mm_load_ps(box + 4 * (a + 3)), p[a]);  // hi - p
          const __m128 gap = _mm_max_ps(zero, _mm_max_ps(_mm_xor_ps(below, sign),
                                                         _mm_xor_ps(above, sign)));
          const __m128 far =
              _mm_max_ps(_mm_andnot_ps(sign, below), _mm_andnot_ps(sign, above));
          gap2 = _mm_add_ps(gap2, _mm_mul_ps(gap, gap));
          far2 = _mm_add_ps(far2, _mm_mul_ps(far, far));
        }
        const int outside = _mm_movemask_ps(_mm_cmpgt_ps(gap2, skip));
        if (outside == 0xF) continue;
        const int inside = _mm_movemask_ps(_mm_cmplt_ps(far2, take));
        const std::size_t lanes = std::min<std::size_t>(4, nb - 4 * g);
        for (std::size_t l = 0; l < lanes; ++l) {
          if (outside & (1 << l)) continue;
          const std::size_t k = 4 * g + l;
          if (inside & (1 << l)) {
            kernel.Add(&sum, s.band_aggs[k]);
          } else {
            partial(grid.cell(s.band[k]));
          }
        }
      }
#else
      for (std::size_t k = 0; k < nb; ++k) {
        const BallGrid::Cell& c = grid.cell(s.band[k]);
        switch (grid.Classify(c, qx, qy, qz)) {
          case BallGrid::Overlap::kOutside:
            break;
          case BallGrid::Overlap::kInside:
            kernel.Add(&sum, s.band_aggs[k]);
            break;
          case BallGrid::Overlap::kPartial:
            partial(c);
            break;
        }
      }
#endif
      run_pending();
      kernel.Flush(&sum, &lanes, qx, qy, qz, qc);
      kernel.Finish(i, sum);
    }
  });
}

}  // namespace ironkit
