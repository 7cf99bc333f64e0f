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
    return Shift(a, Origin(from) - Origin(to));
  }
  // Moments about origin o -> about o - d (each p - o becomes p - o + d).
  static Moments Shift(const Moments& a, const Eigen::Vector3d& d) {
    Moments b = a;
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
  // Float partial sums of single points, as d = q - p relative to the query point q
  // (|d| < r, at most ~64 points before a flush to the double sums). Reusing the d of the
  // membership test saves the subtractions and registers of another origin.
  struct Lanes {
    __m128 n, x, y, z, xx, xy, xz, yy, yz, zz;
  };
#else
  using Lanes = Moments;  // relative to the query cell's origin
#endif
  std::uint32_t AddPartial(Lanes* l, std::uint32_t begin, std::uint32_t end, float qx, float qy,
                           float qz, std::uint32_t q) const {
#if IRONKIT_BALL_SSE2
    // Accumulate in locals: __m128 may alias anything, so sums kept behind the pointer
    // would be stored and everything reloaded on every iteration.
    const __m128 vx = _mm_set1_ps(qx), vy = _mm_set1_ps(qy), vz = _mm_set1_ps(qz);
    const __m128 r2 = _mm_set1_ps(grid_.radius_sq());
    const __m128i vend = _mm_set1_epi32(static_cast<int>(end));
    const __m128i iota = _mm_set_epi32(3, 2, 1, 0);
    __m128 n = l->n, sx = l->x, sy = l->y, sz = l->z, sxx = l->xx, sxy = l->xy, sxz = l->xz,
           syy = l->yy, syz = l->yz, szz = l->zz;
    const float* x = grid_.x();
    const float* y = grid_.y();
    const float* z = grid_.z();
    for (std::uint32_t j = begin; j < end; j += 4) {
      // The membership test of BallMask4 (FLANN's float operations), keeping d.
      __m128 dx = _mm_sub_ps(vx, _mm_loadu_ps(x + j));
      __m128 dy = _mm_sub_ps(vy, _mm_loadu_ps(y + j));
      __m128 dz = _mm_sub_ps(vz, _mm_loadu_ps(z + j));
      __m128 d2 = _mm_mul_ps(dx, dx);
      d2 = _mm_add_ps(d2, _mm_mul_ps(dy, dy));
      d2 = _mm_add_ps(d2, _mm_mul_ps(dz, dz));
      const __m128 valid = _mm_castsi128_ps(
          _mm_cmplt_epi32(_mm_add_epi32(_mm_set1_epi32(static_cast<int>(j)), iota), vend));
      const __m128 in = _mm_and_ps(valid, _mm_cmplt_ps(d2, r2));
      dx = _mm_and_ps(in, dx);
      dy = _mm_and_ps(in, dy);
      dz = _mm_and_ps(in, dz);
      n = _mm_add_ps(n, _mm_and_ps(in, _mm_set1_ps(1.f)));
      sx = _mm_add_ps(sx, dx);
      sy = _mm_add_ps(sy, dy);
      sz = _mm_add_ps(sz, dz);
      sxx = _mm_add_ps(sxx, _mm_mul_ps(dx, dx));
      sxy = _mm_add_ps(sxy, _mm_mul_ps(dx, dy));
      sxz = _mm_add_ps(sxz, _mm_mul_ps(dx, dz));
      syy = _mm_add_ps(syy, _mm_mul_ps(dy, dy));
      syz = _mm_add_ps(syz, _mm_mul_ps(dy, dz));
      szz = _mm_add_ps(szz, _mm_mul_ps(dz, dz));
    }
    *l = Lanes{n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz};
#else
    const Eigen::Vector3f& o = grid_.cell(q).lo;
    for (std::uint32_t j = begin; j < end; ++j) {
      if (!grid_.InBall(qx, qy, qz, j)) continue;
      Accumulate(l, static_cast<double>(grid_.x()[j]) - o.x(),
                 static_cast<double>(grid_.y()[j]) - o.y(),
                 static_cast<double>(grid_.z()[j]) - o.z());
    }
#endif
    return end - begin;
  }
  void Flush(Agg* a, Lanes* l, float qx, float qy, float qz, std::uint32_t q) const {
#if IRONKIT_BALL_SSE2
    // Moments of p - q = -d, then moved to the query cell's origin o: p - o = (p - q) + (q - o).
    Moments m;
    m.n = SumLanes(l->n);
    m.x = -SumLanes(l->x);
    m.y = -SumLanes(l->y);
    m.z = -SumLanes(l->z);
    m.xx = SumLanes(l->xx);
    m.xy = SumLanes(l->xy);
    m.xz = SumLanes(l->xz);
    m.yy = SumLanes(l->yy);
    m.yz = SumLanes(l->yz);
    m.zz = SumLanes(l->zz);
    const Eigen::Vector3d shift = Eigen::Vector3d(qx, qy, qz) - Origin(q);
    Add(a, Shift(m, shift));
#else
    Add(a, *l);
#endif
    *l = Lanes{};
  }
  bool Wanted(std::uint32_t) const { return true; }
  void Finish(std::uint32_t i, const Agg& m) {
    const std::uint32_t input = grid_.order()[i];
    constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
    out_->neighbors[input] = static_cast<int>(m.n);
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
  result.neighbors.resize(points.size());
  if (points.empty()) return result;
  const BallGrid grid(points, options.radius, options.cells_per_radius);
  NormalsKernel kernel(grid, options, &result);
  SumOverBalls(grid, options.threads, kernel);
  return result;
}

}  // namespace ironkit
