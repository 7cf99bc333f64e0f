// Fast exact normals: PCA over the radius ball, summed on the grid of neighbors.h.
// Measured need (issue 6): the PCL way (NormalEstimationOMP + KdTree) takes ~100 s on a dense
// 1M-point scene with 2 threads, mostly sorting radius-search results it never needs.
#include <pcl/common/eigen.h>

#include <cmath>
#include <limits>

#include "core/check.h"
#include "perception/neighbors.h"
#include "perception/normals.h"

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

namespace {

// First and second moments of a point set relative to an origin, in double: the
// covariance of a 2 cm ball is ~1e-4 m^2, so raw float sums of squared coordinates of
// ~1 m would lose it; relative to a nearby origin in double nothing is lost.
struct Moments {
  double n = 0, x = 0, y = 0, z = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
};

class NormalsKernel {
 public:
  using Agg = Moments;

  NormalsKernel(const BallGrid& grid, const NormalOptions& options, NormalsResult* out)
      : grid_(grid), options_(options), out_(out), cells_(grid.num_cells()) {
    ForEachCell(grid, options.threads, [&](int, std::size_t c) {
      const BallGrid::Cell& cell = grid.cell(c);
      const Eigen::Vector3d o = Origin(static_cast<std::uint32_t>(c));
      Moments m;
      for (std::uint32_t j = cell.begin; j < cell.end; ++j) {
        Accumulate(&m, grid.x()[j] - o.x(), grid.y()[j] - o.y(), grid.z()[j] - o.z());
      }
      cells_[c] = m;
    });
  }

  const Agg& CellAgg(std::uint32_t c) const { return cells_[c]; }
  Agg Rebase(const Agg& a, std::uint32_t from, std::uint32_t to) const {
    const Eigen::Vector3d d = Origin(from) - Origin(to);
    Agg b = a;
    b.x += a.n * d.x();
    b.y += a.n * d.y();
    b.z += a.n * d.z();
    // sum (p + d)(p + d)^T = S2 + S1 d^T + d S1^T + n d d^T
    b.xx += 2 * a.x * d.x() + a.n * d.x() * d.x();
    b.yy += 2 * a.y * d.y() + a.n * d.y() * d.y();
    b.zz += 2 * a.z * d.z() + a.n * d.z() * d.z();
    b.xy += a.x * d.y() + a.y * d.x() + a.n * d.x() * d.y();
    b.xz += a.x * d.z() + a.z * d.x() + a.n * d.x() * d.z();
    b.yz += a.y * d.z() + a.z * d.y() + a.n * d.y() * d.z();
    return b;
  }
  void Add(Agg* a, const Agg& b) const {
    a->n += b.n;
    a->x += b.x;
    a->y += b.y;
    a->z += b.z;
    a->xx += b.xx;
    a->xy += b.xy;
    a->xz += b.xz;
    a->yy += b.yy;
    a->yz += b.yz;
    a->zz += b.zz;
  }
#if IRONKIT_BALL_SSE2
  // Float partial sums of single points (relative to the query cell, |p - o| < r + cell
  // size, at most ~64 points before a flush to the double sums).
  struct Lanes {
    __m128 n, x, y, z, xx, xy, xz, yy, yz, zz;
  };
#else
  using Lanes = Moments;
#endif
  std::uint32_t AddPartial(Lanes* l, std::uint32_t begin, std::uint32_t end, float qx, float qy,
                           float qz, std::uint32_t q) const {
    const Eigen::Vector3f& o = grid_.cell(q).lo;  // the query cell's origin
#if IRONKIT_BALL_SSE2
    // Accumulate in locals: __m128 may alias anything, so sums kept behind the pointer
    // would be stored and everything reloaded on every iteration.
    const __m128 vx = _mm_set1_ps(qx), vy = _mm_set1_ps(qy), vz = _mm_set1_ps(qz);
    const __m128 ox = _mm_set1_ps(o.x()), oy = _mm_set1_ps(o.y()), oz = _mm_set1_ps(o.z());
    const __m128 r2 = _mm_set1_ps(grid_.radius_sq());
    const __m128 one = _mm_set1_ps(1.f);
    __m128 n = l->n, sx = l->x, sy = l->y, sz = l->z, sxx = l->xx, sxy = l->xy, sxz = l->xz,
           syy = l->yy, syz = l->yz, szz = l->zz;
    const float* x = grid_.x();
    const float* y = grid_.y();
    const float* z = grid_.z();
    for (std::uint32_t j = begin; j < end; j += 4) {
      const __m128 in = BallMask4(grid_, j, end, vx, vy, vz, r2);
      const __m128 px = _mm_and_ps(in, _mm_sub_ps(_mm_loadu_ps(x + j), ox));
      const __m128 py = _mm_and_ps(in, _mm_sub_ps(_mm_loadu_ps(y + j), oy));
      const __m128 pz = _mm_and_ps(in, _mm_sub_ps(_mm_loadu_ps(z + j), oz));
      n = _mm_add_ps(n, _mm_and_ps(in, one));
      sx = _mm_add_ps(sx, px);
      sy = _mm_add_ps(sy, py);
      sz = _mm_add_ps(sz, pz);
      sxx = _mm_add_ps(sxx, _mm_mul_ps(px, px));
      sxy = _mm_add_ps(sxy, _mm_mul_ps(px, py));
      sxz = _mm_add_ps(sxz, _mm_mul_ps(px, pz));
      syy = _mm_add_ps(syy, _mm_mul_ps(py, py));
      syz = _mm_add_ps(syz, _mm_mul_ps(py, pz));
      szz = _mm_add_ps(szz, _mm_mul_ps(pz, pz));
    }
    *l = Lanes{n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz};
#else
    for (std::uint32_t j = begin; j < end; ++j) {
      if (!grid_.InBall(qx, qy, qz, j)) continue;
      Accumulate(l, static_cast<double>(grid_.x()[j]) - o.x(),
                 static_cast<double>(grid_.y()[j]) - o.y(),
                 static_cast<double>(grid_.z()[j]) - o.z());
    }
#endif
    return end - begin;
  }
  void Flush(Agg* a, Lanes* l) const {
#if IRONKIT_BALL_SSE2
    a->n += SumLanes(l->n);
    a->x += SumLanes(l->x);
    a->y += SumLanes(l->y);
    a->z += SumLanes(l->z);
    a->xx += SumLanes(l->xx);
    a->xy += SumLanes(l->xy);
    a->xz += SumLanes(l->xz);
    a->yy += SumLanes(l->yy);
    a->yz += SumLanes(l->yz);
    a->zz += SumLanes(l->zz);
#else
    Add(a, *l);
#endif
    *l = Lanes{};
  }
  bool Wanted(std::uint32_t) const { return true; }
  void Finish(std::uint32_t i, const Agg& m) {
    const std::uint32_t input = grid_.order()[i];
    constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
    if (m.n < 3) {  // as pcl::NormalEstimation: fewer than 3 points -> undefined
      out_->normals[input] = Vec3f::Constant(kNaN);
      out_->curvature[input] = kNaN;
      return;
    }
    const double inv = 1.0 / m.n;
    const double mx = m.x * inv, my = m.y * inv, mz = m.z * inv;
    Eigen::Matrix3d cov;
    cov(0, 0) = m.xx * inv - mx * mx;
    cov(0, 1) = m.xy * inv - mx * my;
    cov(0, 2) = m.xz * inv - mx * mz;
    cov(1, 1) = m.yy * inv - my * my;
    cov(1, 2) = m.yz * inv - my * mz;
    cov(2, 2) = m.zz * inv - mz * mz;
    cov(1, 0) = cov(0, 1);
    cov(2, 0) = cov(0, 2);
    cov(2, 1) = cov(1, 2);
    double eigenvalue = 0.0;
    Eigen::Vector3d eigenvector;
    pcl::eigen33(cov, eigenvalue, eigenvector);  // smallest eigenvalue and its vector
    const double trace = cov(0, 0) + cov(1, 1) + cov(2, 2);
    Vec3f n = eigenvector.cast<float>();
    // pcl::flipNormalTowardsViewpoint: flip when (vp - p) . n < 0, in float as PCL.
    const Vec3f p(grid_.x()[i], grid_.y()[i], grid_.z()[i]);
    if ((options_.viewpoint - p).dot(n) < 0.f) n = -n;
    out_->normals[input] = n;
    out_->curvature[input] =
        trace != 0.0 ? static_cast<float>(std::abs(eigenvalue / trace)) : 0.f;
  }

 private:
  static void Accumulate(Moments* m, double x, double y, double z) {
    m->n += 1;
    m->x += x;
    m->y += y;
    m->z += z;
    m->xx += x * x;
    m->xy += x * y;
    m->xz += x * z;
    m->yy += y * y;
    m->yz += y * z;
    m->zz += z * z;
  }
  Eigen::Vector3d Origin(std::uint32_t c) const { return grid_.cell(c).lo.cast<double>(); }

  const BallGrid& grid_;
  const NormalOptions& options_;
  NormalsResult* out_;
  std::vector<Moments> cells_;
};

}  // namespace

NormalsResult EstimateNormals(const std::vector<Vec3f>& points, const NormalOptions& options) {
  options.Check();
  NormalsResult result;
  result.normals.resize(points.size());
  result.curvature.resize(points.size());
  if (points.empty()) return result;
  const BallGrid grid(points, options.radius, options.cells_per_radius);
  NormalsKernel kernel(grid, options, &result);
  SumOverBalls(grid, options.threads, kernel);
  return result;
}

}  // namespace ironkit
