// Fast exact WiLD: WiLD(i) = n_i . (sum of the finite normals in the ball) / k, with the
// sums taken per grid cell (perception/neighbors.h). Measured need (issue 6): the PCL way
// (a sorted kd-tree radius search per point) takes ~220 s on a dense 1M-point scene.
#include <cmath>
#include <limits>

#include "core/check.h"
#include "perception/neighbors.h"
#include "perception/wild.h"

namespace ironkit {

void WildOptions::Check() const {
  IRONKIT_CHECK_OPTION(std::isfinite(radius) && radius > 0.0, "WildOptions.radius", radius,
                       "finite and > 0 (m)");
  IRONKIT_CHECK_OPTION(threads >= 0, "WildOptions.threads", threads, ">= 0 (0 = all cores)");
  IRONKIT_CHECK_OPTION(cells_per_radius >= 0, "WildOptions.cells_per_radius", cells_per_radius,
                       ">= 0 (0 = automatic)");
}

namespace {

struct NormalSum {
  double k = 0, x = 0, y = 0, z = 0;  // finite normals counted, their sum
};

class WildKernel {
 public:
  using Agg = NormalSum;

  WildKernel(const BallGrid& grid, const std::vector<Vec3f>& normals, const WildOptions& options,
             std::vector<float>* out, std::vector<int>* counts)
      : grid_(grid), options_(options), out_(out), counts_(counts), order_(grid.order()),
        nx_(grid.num_points() + 3), ny_(grid.num_points() + 3), nz_(grid.num_points() + 3),
        w_(grid.num_points() + 3), cells_(grid.num_cells()) {
    // Normals in grid order (SoA); a NaN normal becomes weight 0 and a zero vector.
    for (std::size_t k = 0; k < grid.num_points(); ++k) {
      const Vec3f& n = normals[order_[k]];
      const bool ok = n.allFinite();
      nx_[k] = ok ? n.x() : 0.f;
      ny_[k] = ok ? n.y() : 0.f;
      nz_[k] = ok ? n.z() : 0.f;
      w_[k] = ok ? 1.f : 0.f;
    }
    ForEachCell(grid, options.threads, [&](int, std::size_t c) {
      NormalSum s;
      for (std::uint32_t j = grid.cell(c).begin; j < grid.cell(c).end; ++j) AddPoint(&s, j);
      cells_[c] = s;
    });
  }

  const Agg& CellAgg(std::uint32_t c) const { return cells_[c]; }
  const Agg& Rebase(const Agg& a, std::uint32_t, std::uint32_t) const { return a; }
  void Add(Agg* a, const Agg& b) const {
    a->k += b.k;
    a->x += b.x;
    a->y += b.y;
    a->z += b.z;
  }
#if IRONKIT_BALL_SSE2
  struct Lanes {
    __m128 x, y, z, k;
  };
#else
  using Lanes = NormalSum;
#endif
  std::uint32_t AddPartial(Lanes* l, std::uint32_t begin, std::uint32_t end, float qx, float qy,
                           float qz, std::uint32_t) const {
#if IRONKIT_BALL_SSE2
    const __m128 vx = _mm_set1_ps(qx), vy = _mm_set1_ps(qy), vz = _mm_set1_ps(qz);
    const __m128 r2 = _mm_set1_ps(grid_.radius_sq());
    // Locals, not l->: __m128 may alias anything (see normals.cc).
    __m128 sx = l->x, sy = l->y, sz = l->z, sk = l->k;
    const float* nx = nx_.data();
    const float* ny = ny_.data();
    const float* nz = nz_.data();
    const float* w = w_.data();
    for (std::uint32_t j = begin; j < end; j += 4) {
      const __m128 in = BallMask4(grid_, j, end, vx, vy, vz, r2);
      sx = _mm_add_ps(sx, _mm_and_ps(in, _mm_loadu_ps(nx + j)));
      sy = _mm_add_ps(sy, _mm_and_ps(in, _mm_loadu_ps(ny + j)));
      sz = _mm_add_ps(sz, _mm_and_ps(in, _mm_loadu_ps(nz + j)));
      sk = _mm_add_ps(sk, _mm_and_ps(in, _mm_loadu_ps(w + j)));
    }
    *l = Lanes{sx, sy, sz, sk};
#else
    for (std::uint32_t j = begin; j < end; ++j) {
      if (grid_.InBall(qx, qy, qz, j)) AddPoint(l, j);
    }
#endif
    return end - begin;
  }
  void Flush(Agg* a, Lanes* l, float, float, float, std::uint32_t) const {
#if IRONKIT_BALL_SSE2
    a->x += SumLanes(l->x);
    a->y += SumLanes(l->y);
    a->z += SumLanes(l->z);
    a->k += SumLanes(l->k);
#else
    Add(a, *l);
#endif
    *l = Lanes{};
  }
  bool Wanted(std::uint32_t i) const { return w_[i] != 0.f; }
  void Finish(std::uint32_t i, const Agg& s) {
    const double dot = nx_[i] * s.x + ny_[i] * s.y + nz_[i] * s.z;
    const double value = options_.authors_plus_one_bias ? (1.0 + dot) / s.k : dot / s.k;
    (*out_)[order_[i]] = static_cast<float>(value);
    if (counts_) (*counts_)[order_[i]] = static_cast<int>(s.k);
  }

 private:
  void AddPoint(Agg* a, std::uint32_t j) const {
    a->x += nx_[j];
    a->y += ny_[j];
    a->z += nz_[j];
    a->k += w_[j];
  }

  const BallGrid& grid_;
  const WildOptions& options_;
  std::vector<float>* out_;
  std::vector<int>* counts_;
  const std::vector<std::uint32_t>& order_;
  // Normal and weight (1 finite, 0 NaN) in grid order, padded like BallGrid::x().
  std::vector<float> nx_, ny_, nz_, w_;
  std::vector<NormalSum> cells_;
};

}  // namespace

std::vector<float> ComputeWild(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                               const WildOptions& options, std::vector<int>* neighbor_counts) {
  options.Check();
  IRONKIT_CHECK(points.size() == normals.size(), "ComputeWild: ", points.size(), " points but ",
                normals.size(), " normals (must be one per point)");
  std::vector<float> wild(points.size(), std::numeric_limits<float>::quiet_NaN());
  if (neighbor_counts) neighbor_counts->assign(points.size(), 0);
  if (points.empty()) return wild;
  const BallGrid grid(points, options.radius, options.cells_per_radius);
  WildKernel kernel(grid, normals, options, &wild, neighbor_counts);
  SumOverBalls(grid, options.threads, kernel);
  return wild;
}

}  // namespace ironkit
