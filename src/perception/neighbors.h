// Exact fixed-radius ball neighbourhoods on a uniform grid, for the descriptor kernels
// (normals, WiLD). Why not a kd-tree: the PCL way spends ~2/3 of its time sorting
// radius-search results and most of the rest walking the tree, although normals and WiLD
// only need SUMS over the ball. Here points are bucketed into cubic cells of a fraction of
// the radius, and each cell into chunks of at most 16 points (Chunk); a kernel keeps
// per-chunk aggregates (count, sums) and, for the points of one query cell, adds the chunks
// of cells that lie inside every ball of that cell once, chunks inside the ball of one
// point as one aggregate, and tests single points only in the chunks the sphere cuts. The
// membership test of a single point is bit-for-bit the one FLANN's kd-tree uses inside
// pcl::search::KdTree::radiusSearch (float squared distance summed x, y, z in that order,
// strictly less than float(r * r)), and whole cells and chunks are taken or skipped only
// with a safety margin far larger than float rounding, so the neighbourhoods are exactly
// the kd-tree's. No sorting of neighbours, no atomics: every point's sum runs
// in a fixed order, so results do not depend on the thread count.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/threads.h"

#include "core/scan.h"

namespace ironkit {

class BallGrid {
 public:
  static constexpr std::size_t kPadding = 15;  // >= the widest lane count - 1
  // Points per chunk at most: one AVX-512 lane group (ball_sums.h tests a chunk in one
  // straight-line step, kChunkPoints / kLanes vector steps for narrower kernels).
  static constexpr std::uint32_t kChunkPoints = 16;
  struct Cell {
    std::uint32_t begin = 0, end = 0;  // range of sorted positions
    std::int32_t iz = 0;               // z index of the cell within its column
    std::uint32_t chunk_begin = 0, chunk_end = 0;  // the cell's chunks
    Eigen::Vector3f lo = Eigen::Vector3f::Zero();  // tight bounds of the cell's points
    Eigen::Vector3f hi = Eigen::Vector3f::Zero();
  };
  // A cell's points are split into ceil(n / kChunkPoints) chunks of nearly equal size,
  // consecutive in sorted order. Within a cell points are sorted by the Morton index of a
  // 4x4x4 sub-grid, so a chunk is a compact piece of the cell (halves, quarters) with its
  // own tight bounds: the sphere cuts fewer points' chunks than whole cells (see
  // ball_sums.h for the measurement).
  struct Chunk {
    std::uint32_t begin = 0, count = 0;  // sorted positions [begin, begin + count)
    Eigen::Vector3f lo = Eigen::Vector3f::Zero();  // tight bounds of the chunk's points
    Eigen::Vector3f hi = Eigen::Vector3f::Zero();
  };
  enum class Overlap { kOutside, kInside, kPartial };

  // cells_per_radius = 0 picks the cell size from the point density (see neighbors.cc).
  // @throws Error when radius <= 0, cells_per_radius < 0, or a point is not finite.
  // threads: for the build (0 = default); the grid does not depend on it.
  BallGrid(const std::vector<Vec3f>& points, double radius, int cells_per_radius = 0,
           int threads = 0);

  double radius() const { return radius_; }
  float radius_sq() const { return radius_sq_; }  // float(r * r), as FLANN compares
  double cell_size() const { return cell_size_; }
  std::size_t num_points() const { return order_.size(); }
  std::size_t num_cells() const { return cells_.size(); }
  const Cell& cell(std::size_t c) const { return cells_[c]; }
  std::size_t num_chunks() const { return chunks_.size(); }
  const Chunk& chunk(std::size_t k) const { return chunks_[k]; }
  // sorted position -> input index; cells are ranges of sorted positions.
  const std::vector<std::uint32_t>& order() const { return order_; }
  // Coordinates in sorted order, padded with kPadding zeros after the last point, so
  // full-width lane loads at the end of the last cell stay in bounds (ball_sums.h).
  const float* x() const { return x_.data(); }
  const float* y() const { return y_.data(); }
  const float* z() const { return z_.data(); }

  // Cells that may intersect the ball of some point of query cell q. `full` receives the
  // cells inside the ball of EVERY point of q (q itself usually among them), `band` the
  // others that are not outside all balls. Both in a fixed (grid) order.
  void Candidates(std::size_t q, std::vector<std::uint32_t>* full,
                  std::vector<std::uint32_t>* band) const;
  // The cells Candidates(q) classifies, as ranges of cell indices [rows[2k], rows[2k+1]):
  // one per x index of the index box around q's balls, holding every (y, z) cell of that
  // box (and others in the same columns, which any box test rejects). For SIMD kernels
  // (ball_sums.h), which classify them with cell_box().
  void CellRows(std::size_t q, std::vector<std::uint32_t>* rows) const;
  // Tight bounds of every cell, SoA: axis a's lo at cell_box(a), hi at cell_box(3 + a);
  // padded with kPadding +inf boxes (outside everything).
  const float* cell_box(int k) const { return cell_box_[k].data(); }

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
  std::vector<Chunk> chunks_;
  std::vector<float> cell_box_[6];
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


}  // namespace ironkit
