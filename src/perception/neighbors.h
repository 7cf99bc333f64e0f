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
#include <cstdint>
#include <vector>

#include "core/threads.h"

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


// Sums an aggregate over the exact ball of every point, with whole-cell aggregates where a
// cell is inside the ball. Kernel (all const, thread-safe):
//   using Agg = ...;                       // value-initialised Agg is the zero sum
//   const Agg& CellAgg(uint32_t c) const;  // sum over cell c, relative to cell c's origin
//   Agg Rebase(const Agg& a, uint32_t from_cell, uint32_t to_cell) const;  // change origin
//   void Add(Agg* a, const Agg& b) const;
//   void AddPoint(Agg* a, uint32_t j, uint32_t query_cell) const;  // sorted position j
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
    s.band_aggs.resize(s.band.size());
    for (std::size_t k = 0; k < s.band.size(); ++k) {
      s.band_aggs[k] = kernel.Rebase(kernel.CellAgg(s.band[k]), s.band[k], qc);
    }
    const float* x = grid.x();
    const float* y = grid.y();
    const float* z = grid.z();
    const float r2 = grid.radius_sq();
    for (std::uint32_t i = cq.begin; i < cq.end; ++i) {
      if (!kernel.Wanted(i)) continue;
      Agg sum = shared;
      const float qx = x[i], qy = y[i], qz = z[i];
      for (std::size_t k = 0; k < s.band.size(); ++k) {
        const BallGrid::Cell& c = grid.cell(s.band[k]);
        switch (grid.Classify(c, qx, qy, qz)) {
          case BallGrid::Overlap::kOutside:
            break;
          case BallGrid::Overlap::kInside:
            kernel.Add(&sum, s.band_aggs[k]);
            break;
          case BallGrid::Overlap::kPartial:
            for (std::uint32_t j = c.begin; j < c.end; ++j) {
              // flann::L2_Simple<float>, as in BallGrid::SquaredDistance.
              const float dx = qx - x[j], dy = qy - y[j], dz = qz - z[j];
              float d2 = dx * dx;
              d2 += dy * dy;
              d2 += dz * dz;
              if (d2 < r2) kernel.AddPoint(&sum, j, qc);
            }
            break;
        }
      }
      kernel.Finish(i, sum);
    }
  });
}

}  // namespace ironkit
