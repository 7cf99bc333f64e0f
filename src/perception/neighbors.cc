#include "perception/neighbors.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "core/threads.h"

namespace ironkit {
namespace {

// Whole cells are taken or skipped only when they clear the sphere by this relative margin
// on r^2; float rounding of a squared distance is ~2.4e-7 relative, so any point closer to
// the sphere than this is decided by the kd-tree's own float test.
constexpr double kMargin = 1e-5;
// Automatic cell size: aim at about this many points per occupied cell. Fewer points per
// cell means fewer single-point tests at the sphere but more cells to classify and more
// per-query-cell work; measured with bench/descriptor_bench.cc on the dense sheet (best 4-6
// cells per radius) and on KinectFusion-like density and a synthetic scan (best 2 with
// whole-cell tests). With 16-point chunks and SIMD candidate lists (ball_sums.h), on the
// 538k-point room scan (1 thread): WiLD (3 cm) 0.19 s at 3 cells per radius against
// 0.21 s at 2 and 0.23 s at 4; normals (2 cm) the same at 2 and 3, 0.39 s at 4.
constexpr double kTargetPointsPerCell = 16.0;
constexpr int kMinCellsPerRadius = 2;
constexpr int kMaxCellsPerRadius = 6;
// The (ix, iy) column table is dense: cap its size (the cell size grows when a cloud is
// too wide for it; results stay exact, only slower).
constexpr double kMaxColumns = 1 << 24;

int AutoCellsPerRadius(const std::vector<Vec3f>& points, double radius,
                       const Eigen::Vector3d& origin) {
  // Mean points per occupied cell of size r, from a sample of at most ~65k points.
  const std::size_t n = points.size();
  const std::size_t stride = std::max<std::size_t>(1, n / 65536);
  std::vector<std::uint64_t> keys;
  keys.reserve(n / stride + 1);
  for (std::size_t i = 0; i < n; i += stride) {
    const Eigen::Vector3d rel = (points[i].cast<double>() - origin) / radius;
    const auto ix = static_cast<std::uint64_t>(std::min(rel.x(), 2097151.0));
    const auto iy = static_cast<std::uint64_t>(std::min(rel.y(), 2097151.0));
    const auto iz = static_cast<std::uint64_t>(std::min(rel.z(), 2097151.0));
    keys.push_back((ix << 42) | (iy << 21) | iz);
  }
  std::sort(keys.begin(), keys.end());
  const auto occupied = static_cast<double>(std::unique(keys.begin(), keys.end()) - keys.begin());
  const double per_r_cell = static_cast<double>(n) / occupied;
  // Points lie on surfaces: points per cell scale with the square of the cell size.
  const int s = static_cast<int>(std::lround(std::sqrt(per_r_cell / kTargetPointsPerCell)));
  return std::clamp(s, kMinCellsPerRadius, kMaxCellsPerRadius);
}

}  // namespace

BallGrid::BallGrid(const std::vector<Vec3f>& points, double radius, int cells_per_radius,
                   int threads_requested) {
  IRONKIT_CHECK(std::isfinite(radius) && radius > 0.0, "BallGrid radius = ", radius,
                " is invalid: must be finite and > 0");
  IRONKIT_CHECK(cells_per_radius >= 0, "BallGrid cells_per_radius = ", cells_per_radius,
                " is invalid: must be >= 0 (0 = automatic)");
  radius_ = radius;
  radius_sq_ = static_cast<float>(radius * radius);
  inside_take_ = static_cast<double>(radius_sq_) * (1.0 - kMargin);
  inside_skip_ = static_cast<double>(radius_sq_) * (1.0 + kMargin);
  const std::size_t n = points.size();
  IRONKIT_CHECK(n < std::numeric_limits<std::uint32_t>::max(), "BallGrid: ", n,
                " points is too many (max 2^32 - 1)");
  if (n == 0) {
    column_begin_.assign(1, 0);
    return;
  }
  // The build is a few passes over the points; the per-point ones run in parallel (on a
  // 500k-point scan it was ~10 % of normals + WiLD with 2 threads when serial).
  const int threads = ResolveThreads(threads_requested);
  const auto count = static_cast<std::int64_t>(n);
  float lo_f[3] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
                   std::numeric_limits<float>::infinity()};
  float hi_f[3] = {-lo_f[0], -lo_f[1], -lo_f[2]};
  std::int64_t bad = -1;
#pragma omp parallel for num_threads(threads) reduction(min : lo_f[:3]) reduction(max : hi_f[:3]) reduction(max : bad)
  for (std::int64_t i = 0; i < count; ++i) {
    const Vec3f& p = points[static_cast<std::size_t>(i)];
    if (!p.allFinite()) bad = std::max(bad, i);
    for (int a = 0; a < 3; ++a) {
      lo_f[a] = std::min(lo_f[a], p[a]);
      hi_f[a] = std::max(hi_f[a], p[a]);
    }
  }
  if (bad >= 0) {
    const Vec3f& p = points[static_cast<std::size_t>(bad)];
    IRONKIT_CHECK(false, "BallGrid: point ", bad, " (", p.x(), ", ", p.y(), ", ", p.z(),
                  ") is not finite");
  }
  const Eigen::Vector3d lo(lo_f[0], lo_f[1], lo_f[2]);
  const Eigen::Vector3d hi(hi_f[0], hi_f[1], hi_f[2]);
  origin_ = lo;
  const int s = cells_per_radius > 0 ? cells_per_radius : AutoCellsPerRadius(points, radius, lo);
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-9));
  cell_size_ = radius / s;
  // Keep the column table and the index ranges bounded.
  cell_size_ = std::max(cell_size_, std::sqrt(extent.x() * extent.y() / kMaxColumns));
  cell_size_ = std::max(cell_size_, extent.maxCoeff() / (1 << 30));
  nx_ = static_cast<int>(extent.x() / cell_size_) + 1;
  ny_ = static_cast<int>(extent.y() / cell_size_) + 1;
  nz_ = static_cast<int>(extent.z() / cell_size_) + 1;

  // Cell indices, then a stable three-pass counting sort by (column, iz, sub-cell): the
  // sub-cell is the Morton index of the point's cell of a 4x4x4 grid inside its cell, so
  // each cell's points run in Morton order and its chunks (neighbors.h) are compact.
  std::vector<std::int32_t> iz(n);
  std::vector<std::uint32_t> column(n);
  std::vector<std::uint8_t> sub(n);
  const auto index_of = [&](double v, double o, int count, int* sub_index) {
    const double t = (v - o) / cell_size_;
    const double f = std::clamp(std::floor(t), 0.0, static_cast<double>(count - 1));
    *sub_index = static_cast<int>(std::clamp(std::floor((t - f) * 4.0), 0.0, 3.0));
    return static_cast<int>(f);
  };
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::int64_t k = 0; k < count; ++k) {
    const auto i = static_cast<std::size_t>(k);
    int sx, sy, sz;
    const int ix = index_of(points[i].x(), origin_.x(), nx_, &sx);
    const int iy = index_of(points[i].y(), origin_.y(), ny_, &sy);
    iz[i] = index_of(points[i].z(), origin_.z(), nz_, &sz);
    column[i] = static_cast<std::uint32_t>(ix) * static_cast<std::uint32_t>(ny_) +
                static_cast<std::uint32_t>(iy);
    // Bits z1 y1 x1 z0 y0 x0.
    const auto bit = [](int v, int b) { return (v >> b) & 1; };
    sub[i] = static_cast<std::uint8_t>(bit(sx, 0) | bit(sy, 0) << 1 | bit(sz, 0) << 2 |
                                       bit(sx, 1) << 3 | bit(sy, 1) << 4 | bit(sz, 1) << 5);
  }
  // By (iz, sub-cell): one counting pass over iz * 64 + sub when that table is small (the
  // usual case), else two stable passes.
  std::vector<std::uint32_t> by_z(n);
  if (static_cast<std::size_t>(nz_) * 64 <= (std::size_t{1} << 20)) {
    std::vector<std::uint32_t> start(static_cast<std::size_t>(nz_) * 64 + 1, 0);
    const auto key = [&](std::size_t i) { return static_cast<std::size_t>(iz[i]) * 64 + sub[i]; };
    for (std::size_t i = 0; i < n; ++i) ++start[key(i) + 1];
    for (std::size_t k = 0; k + 1 < start.size(); ++k) start[k + 1] += start[k];
    for (std::size_t i = 0; i < n; ++i) by_z[start[key(i)]++] = static_cast<std::uint32_t>(i);
  } else {
    std::vector<std::uint32_t> by_sub(n);
    std::uint32_t sub_start[65] = {0};
    for (std::size_t i = 0; i < n; ++i) ++sub_start[sub[i] + 1];
    for (int k = 0; k < 64; ++k) sub_start[k + 1] += sub_start[k];
    for (std::size_t i = 0; i < n; ++i) by_sub[sub_start[sub[i]]++] = static_cast<std::uint32_t>(i);
    std::vector<std::uint32_t> start(static_cast<std::size_t>(nz_) + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start[iz[i] + 1];
    for (int k = 0; k < nz_; ++k) start[k + 1] += start[k];
    for (std::uint32_t i : by_sub) by_z[start[iz[i]]++] = i;
  }
  const std::size_t columns = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  order_.resize(n);
  {
    std::vector<std::uint32_t> start(columns + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start[column[i] + 1];
    for (std::size_t k = 0; k < columns; ++k) start[k + 1] += start[k];
    for (std::uint32_t i : by_z) order_[start[column[i]]++] = i;
  }
  // Padding so full-width lane loads at the end of the last cell stay in bounds (masked).
  x_.assign(n + kPadding, 0.f);
  y_.assign(n + kPadding, 0.f);
  z_.assign(n + kPadding, 0.f);
  cell_of_.resize(n);
  column_begin_.assign(columns + 1, 0);
  // Gather into sorted order (random reads, in parallel), then cut the cells sequentially.
  std::vector<std::uint32_t> sorted_column(n);
  std::vector<std::int32_t> sorted_iz(n);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::int64_t s = 0; s < count; ++s) {
    const auto k = static_cast<std::size_t>(s);
    const std::uint32_t i = order_[k];
    x_[k] = points[i].x();
    y_[k] = points[i].y();
    z_[k] = points[i].z();
    sorted_column[k] = column[i];
    sorted_iz[k] = iz[i];
  }
  for (std::size_t k = 0; k < n; ++k) {
    const bool new_cell =
        k == 0 || sorted_column[k] != sorted_column[k - 1] || sorted_iz[k] != sorted_iz[k - 1];
    if (new_cell) {
      Cell c;
      c.begin = static_cast<std::uint32_t>(k);
      c.iz = sorted_iz[k];
      cells_.push_back(c);
      const std::uint32_t col = sorted_column[k];
      cell_ix_.push_back(static_cast<std::int32_t>(col / static_cast<std::uint32_t>(ny_)));
      cell_iy_.push_back(static_cast<std::int32_t>(col % static_cast<std::uint32_t>(ny_)));
      ++column_begin_[col + 1];
    }
    cells_.back().end = static_cast<std::uint32_t>(k + 1);
  }
  std::uint32_t num_chunks = 0;
  for (Cell& cell : cells_) {
    cell.chunk_begin = num_chunks;
    num_chunks += (cell.end - cell.begin + kChunkPoints - 1) / kChunkPoints;
    cell.chunk_end = num_chunks;
  }
  chunks_.resize(num_chunks);
  const auto bounds = [&](std::uint32_t begin, std::uint32_t end, Vec3f* lo, Vec3f* hi) {
    *lo = *hi = Vec3f(x_[begin], y_[begin], z_[begin]);
    for (std::uint32_t k = begin; k < end; ++k) {
      const Vec3f p(x_[k], y_[k], z_[k]);
      *lo = lo->cwiseMin(p);
      *hi = hi->cwiseMax(p);
    }
  };
  for (auto& box : cell_box_) box.assign(cells_.size() + kPadding, std::numeric_limits<float>::infinity());
  const auto num_cells = static_cast<std::int64_t>(cells_.size());
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::int64_t c = 0; c < num_cells; ++c) {
    Cell& cell = cells_[static_cast<std::size_t>(c)];
    bounds(cell.begin, cell.end, &cell.lo, &cell.hi);
    for (int a = 0; a < 3; ++a) {
      cell_box_[a][static_cast<std::size_t>(c)] = cell.lo[a];
      cell_box_[3 + a][static_cast<std::size_t>(c)] = cell.hi[a];
    }
    for (std::uint32_t k = cell.begin; k < cell.end; ++k) cell_of_[k] = static_cast<std::uint32_t>(c);
    // Nearly equal chunks: t * n / m .. (t + 1) * n / m.
    const std::uint32_t n_cell = cell.end - cell.begin, m = cell.chunk_end - cell.chunk_begin;
    for (std::uint32_t t = 0; t < m; ++t) {
      Chunk& chunk = chunks_[cell.chunk_begin + t];
      const auto cut = [&](std::uint64_t u) {
        return cell.begin + static_cast<std::uint32_t>(u * n_cell / m);
      };
      chunk.begin = cut(t);
      chunk.count = cut(t + 1) - chunk.begin;
      bounds(chunk.begin, chunk.begin + chunk.count, &chunk.lo, &chunk.hi);
    }
  }
  for (std::size_t k = 0; k < columns; ++k) column_begin_[k + 1] += column_begin_[k];
}

namespace {
// Index range of every ball of cell cq's points along one axis, widened so rounding never
// drops a cell.
void IndexRange(float lo, float hi, double reach, double o, double cell_size, int count,
                int* first, int* last) {
  *first = static_cast<int>(std::clamp(std::floor((lo - reach - o) / cell_size), 0.0,
                                       static_cast<double>(count - 1)));
  *last = static_cast<int>(std::clamp(std::floor((hi + reach - o) / cell_size), 0.0,
                                      static_cast<double>(count - 1)));
}
}  // namespace

void BallGrid::CellRows(std::size_t q, std::vector<std::uint32_t>* rows) const {
  rows->clear();
  const Cell& cq = cells_[q];
  const double reach = radius_ * (1.0 + 1e-4);
  int x0, x1, y0, y1, z0, z1;
  IndexRange(cq.lo.x(), cq.hi.x(), reach, origin_.x(), cell_size_, nx_, &x0, &x1);
  IndexRange(cq.lo.y(), cq.hi.y(), reach, origin_.y(), cell_size_, ny_, &y0, &y1);
  IndexRange(cq.lo.z(), cq.hi.z(), reach, origin_.z(), cell_size_, nz_, &z0, &z1);
  const auto by_z = [](const Cell& cell, int z) { return cell.iz < z; };
  for (int ix = x0; ix <= x1; ++ix) {
    for (int iy = y0; iy <= y1; ++iy) {
      const std::size_t col = static_cast<std::size_t>(ix) * ny_ + iy;
      std::uint32_t c = column_begin_[col], c_end = column_begin_[col + 1];
      if (c_end - c > 8) {  // tall column (a wall): only its cells in [z0, z1]
        const auto first = cells_.begin() + c, last = cells_.begin() + c_end;
        c = static_cast<std::uint32_t>(std::lower_bound(first, last, z0, by_z) - cells_.begin());
        c_end = static_cast<std::uint32_t>(
            std::lower_bound(first, last, z1 + 1, by_z) - cells_.begin());
      }
      if (c == c_end) continue;
      // Adjacent columns' cells are adjacent in memory: one range while they follow on.
      if (!rows->empty() && rows->back() == c) {
        rows->back() = c_end;
      } else {
        rows->push_back(c);
        rows->push_back(c_end);
      }
    }
  }
}

void BallGrid::Candidates(std::size_t q, std::vector<std::uint32_t>* full,
                          std::vector<std::uint32_t>* band) const {
  full->clear();
  band->clear();
  const Cell& cq = cells_[q];
  std::vector<std::uint32_t> rows;
  CellRows(q, &rows);
  for (std::size_t r = 0; r < rows.size(); r += 2) {
    for (std::uint32_t c = rows[r]; c < rows[r + 1]; ++c) {
      const Cell& cc = cells_[c];
      double gap2 = 0.0, far2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double g1 = static_cast<double>(cc.lo[a]) - cq.hi[a];
        const double g2 = static_cast<double>(cq.lo[a]) - cc.hi[a];
        const double gap = std::max(0.0, std::max(g1, g2));
        const double far = std::max(static_cast<double>(cc.hi[a]) - cq.lo[a],
                                    static_cast<double>(cq.hi[a]) - cc.lo[a]);
        gap2 += gap * gap;
        far2 += far * far;
      }
      if (gap2 > inside_skip_) continue;
      (far2 < inside_take_ ? full : band)->push_back(c);
    }
  }
}

void BallGrid::BallOf(std::uint32_t i, std::vector<std::uint32_t>* out) const {
  out->clear();
  std::vector<std::uint32_t> full, band;
  Candidates(cell_of_[i], &full, &band);
  for (const auto* list : {&full, &band}) {
    for (std::uint32_t c : *list) {
      for (std::uint32_t j = cells_[c].begin; j < cells_[c].end; ++j) {
        if (InBall(x_[i], y_[i], z_[i], j)) out->push_back(j);
      }
    }
  }
}

void ParallelForCells(const BallGrid& grid, int threads, void (*body)(void*, int, std::size_t),
                      void* context) {
  const auto cells = static_cast<std::int64_t>(grid.num_cells());
  const int t = ResolveThreads(threads);
  // Small chunks: cell costs vary a lot (dense folds vs sparse floor).
#pragma omp parallel for schedule(dynamic, 16) num_threads(t)
  for (std::int64_t q = 0; q < cells; ++q) body(context, omp_get_thread_num(), static_cast<std::size_t>(q));
}

}  // namespace ironkit
