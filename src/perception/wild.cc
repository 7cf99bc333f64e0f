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
      : options_(options), out_(out), counts_(counts), order_(grid.order()),
        n_(grid.num_points()), cells_(grid.num_cells()) {
    // Normals in grid order; a NaN normal becomes weight 0 and a zero vector.
    for (std::size_t k = 0; k < grid.num_points(); ++k) {
      const Vec3f& n = normals[order_[k]];
      const bool ok = n.allFinite();
      n_[k] = ok ? Eigen::Vector4f(n.x(), n.y(), n.z(), 1.f) : Eigen::Vector4f::Zero();
    }
    ForEachCell(grid, options.threads, [&](int, std::size_t c) {
      NormalSum s;
      for (std::uint32_t j = grid.cell(c).begin; j < grid.cell(c).end; ++j) AddPoint(&s, j, 0);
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
  void AddPoint(Agg* a, std::uint32_t j, std::uint32_t) const {
    const Eigen::Vector4f& n = n_[j];
    a->x += n.x();
    a->y += n.y();
    a->z += n.z();
    a->k += n.w();
  }
  bool Wanted(std::uint32_t i) const { return n_[i].w() != 0.f; }
  void Finish(std::uint32_t i, const Agg& s) {
    const Eigen::Vector4f& n = n_[i];
    const double dot = n.x() * s.x + n.y() * s.y + n.z() * s.z;
    const double value = options_.authors_plus_one_bias ? (1.0 + dot) / s.k : dot / s.k;
    (*out_)[order_[i]] = static_cast<float>(value);
    if (counts_) (*counts_)[order_[i]] = static_cast<int>(s.k);
  }

 private:
  const WildOptions& options_;
  std::vector<float>* out_;
  std::vector<int>* counts_;
  const std::vector<std::uint32_t>& order_;
  std::vector<Eigen::Vector4f> n_;  // normal, weight (1 finite, 0 NaN)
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
