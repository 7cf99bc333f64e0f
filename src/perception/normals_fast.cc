// Fast exact normals: PCA over the radius ball, summed on the grid of neighbors.h with the
// lanes of ball_sums.h. Compiled once per instruction set (see simd_lanes.h).
// Measured need (issue 6): the PCL way (NormalEstimationOMP + KdTree) takes ~100 s on a dense
// 1M-point scene with 2 threads, mostly sorting radius-search results it never needs.
#include <pcl/common/eigen.h>

#include <cmath>
#include <limits>

#include "perception/ball_sums.h"
#include "perception/normals.h"
#include "perception/simd_dispatch.h"

namespace ironkit::IRONKIT_SIMD_NS {

namespace {

// First and second moments of a point set relative to an origin, in double: the
// covariance of a 2 cm ball is ~1e-4 m^2, so raw float sums of squared coordinates of
// ~1 m would lose it; relative to a nearby origin in double nothing is lost.
struct Moments {
  double n = 0, x = 0, y = 0, z = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
};

// The smallest eigenvalue of a symmetric positive semi-definite 3x3 matrix and its unit
// eigenvector, as pcl::eigen33(mat, eigenvalue, eigenvector) computes them (the matrix
// scaled by its largest |entry|, the eigenvector the longest cross product of two rows of
// scaled - eigenvalue * I), except that the eigenvalue is the smallest root of the
// characteristic polynomial found by Newton's method from 0 instead of PCL's closed form.
// Why: pcl::eigen33's atan2, cos and sin were 12 % of normals + WiLD on the 538k-point room
// scan (1 thread, ~145 ns a point). Left of its smallest root the monic characteristic
// polynomial is increasing and concave, so Newton's iterates from 0 rise monotonically to
// that root without overshooting; on surface patches (one eigenvalue far below the
// others) 2-4 steps reach double rounding. Balls where it has not converged after kSteps
// (near-equal smallest eigenvalues) fall back to pcl::eigen33 itself.
void SmallestEigenpair(const Eigen::Matrix3d& mat, double* eigenvalue, Eigen::Vector3d* vector) {
  double scale = mat.cwiseAbs().maxCoeff();
  if (scale <= std::numeric_limits<double>::min()) scale = 1.0;
  Eigen::Matrix3d m = mat * (1.0 / scale);
  // x^3 - c2 x^2 + c1 x - c0, the coefficients as pcl::computeRoots forms them.
  const double c0 = m(0, 0) * m(1, 1) * m(2, 2) + 2.0 * m(0, 1) * m(0, 2) * m(1, 2) -
                    m(0, 0) * m(1, 2) * m(1, 2) - m(1, 1) * m(0, 2) * m(0, 2) -
                    m(2, 2) * m(0, 1) * m(0, 1);
  const double c1 = m(0, 0) * m(1, 1) - m(0, 1) * m(0, 1) + m(0, 0) * m(2, 2) -
                    m(0, 2) * m(0, 2) + m(1, 1) * m(2, 2) - m(1, 2) * m(1, 2);
  const double c2 = m(0, 0) + m(1, 1) + m(2, 2);
  double root = 0.0;
  // PCL: |c0| < epsilon -> the smallest root is 0 (its quadratic branch); c0 < 0 (rounding
  // of a singular matrix) clamps to 0 as PCL's "roots(0) <= 0" does.
  if (c0 >= std::numeric_limits<double>::epsilon()) {
    constexpr int kSteps = 12;
    bool converged = false;
    for (int step = 0; step < kSteps; ++step) {
      const double p = ((root - c2) * root + c1) * root - c0;
      const double dp = (3.0 * root - 2.0 * c2) * root + c1;
      if (!(dp > 0.0)) break;
      const double delta = -p / dp;
      if (!(delta >= 0.0)) {  // rounding at the root (p >= 0): done
        converged = true;
        break;
      }
      root += delta;
      // Quadratic convergence: what remains after a step of delta is ~delta^2 / gap.
      if (delta <= 1e-12 * c2) {
        converged = true;
        break;
      }
    }
    if (!converged) {
      pcl::eigen33(mat, *eigenvalue, *vector);
      return;
    }
  }
  *eigenvalue = root * scale;
  m.diagonal().array() -= root;
  const Eigen::Vector3d r0 = m.row(0), r1 = m.row(1), r2 = m.row(2);
  const Eigen::Vector3d cross[3] = {r0.cross(r1), r0.cross(r2), r1.cross(r2)};
  int best = 0;
  double best_sq = cross[0].squaredNorm();
  for (int k = 1; k < 3; ++k) {
    const double sq = cross[k].squaredNorm();
    if (sq > best_sq) {
      best_sq = sq;
      best = k;
    }
  }
  *vector = cross[best] * (1.0 / std::sqrt(best_sq));
}

class NormalsKernel {
 public:
  using Agg = Moments;

  NormalsKernel(const BallGrid& grid, const NormalOptions& options, NormalsResult* out)
      : grid_(grid), options_(options), out_(out), chunks_(grid.num_chunks()) {
    // Each chunk's moments about its own lower corner (a few mm from its points).
    ForEachCell(grid, options.threads, [&](int, std::size_t c) {
      for (std::uint32_t k = grid.cell(c).chunk_begin; k < grid.cell(c).chunk_end; ++k) {
        const BallGrid::Chunk& chunk = grid.chunk(k);
        const Eigen::Vector3d o = chunk.lo.cast<double>();
        Moments m;
        for (std::uint32_t j = chunk.begin; j < chunk.begin + chunk.count; ++j) {
          AddPoint(&m, grid.x()[j] - o.x(), grid.y()[j] - o.y(), grid.z()[j] - o.z());
        }
        chunks_[k] = m;
      }
    });
  }

  Agg ChunkAgg(std::uint32_t k, std::uint32_t q) const {
    return Shift(chunks_[k], grid_.chunk(k).lo.cast<double>() - Origin(q));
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
  // Single points are summed as d = q - p relative to the query point q (|d| < r, float
  // lanes spilled to double every ~16 points). Reusing the d of the membership test saves
  // the subtractions and registers of another origin. Sums: n, d (3), d d^T (6).
  static constexpr int kSums = 10;
  const float* CandidateCoords(int axis) const {
    return axis == 0 ? grid_.x() : axis == 1 ? grid_.y() : grid_.z();
  }
  [[gnu::always_inline]] void Accumulate(VecF* f, const BallLanes& b, std::uint32_t) const {
    const VecF dx = Keep(b.in, b.dx), dy = Keep(b.in, b.dy), dz = Keep(b.in, b.dz);
    f[0] += Keep(b.in, Splat(1.f));
    f[1] += dx;
    f[2] += dy;
    f[3] += dz;
    f[4] += dx * dx;
    f[5] += dx * dy;
    f[6] += dx * dz;
    f[7] += dy * dy;
    f[8] += dy * dz;
    f[9] += dz * dz;
  }
  void AddSingles(Agg* a, const double* s, float qx, float qy, float qz, std::uint32_t q) const {
    // Moments of p - q = -d, then moved to the query cell's origin o: p - o = (p - q) + (q - o).
    Moments m;
    m.n = s[0];
    m.x = -s[1];
    m.y = -s[2];
    m.z = -s[3];
    m.xx = s[4];
    m.xy = s[5];
    m.xz = s[6];
    m.yy = s[7];
    m.yz = s[8];
    m.zz = s[9];
    const Eigen::Vector3d shift = Eigen::Vector3d(qx, qy, qz) - Origin(q);
    Add(a, Shift(m, shift));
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
    SmallestEigenpair(cov, &eigenvalue, &eigenvector);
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
  static void AddPoint(Moments* m, double x, double y, double z) {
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
  std::vector<Moments> chunks_;
};

}  // namespace

NormalsResult EstimateNormalsFast(const std::vector<Vec3f>& points, const NormalOptions& options) {
  NormalsResult result;
  result.normals.resize(points.size());
  result.curvature.resize(points.size());
  result.neighbors.resize(points.size());
  if (points.empty()) return result;
  const BallGrid grid(points, options.radius, options.cells_per_radius, options.threads);
  NormalsKernel kernel(grid, options, &result);
  SumOverBalls(grid, options.threads, kernel);
  return result;
}

}  // namespace ironkit::IRONKIT_SIMD_NS
