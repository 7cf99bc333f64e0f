// Fast exact WiLD: WiLD(i) = n_i . (sum of the finite normals in the ball) / k, with the
// sums taken per grid cell (neighbors.h) and the lanes of ball_sums.h. Compiled once per
// instruction set (see simd_lanes.h). Measured need (issue 6): the PCL way (a sorted kd-tree
// radius search per point) takes ~220 s on a dense 1M-point scene.
#include <cmath>
#include <limits>

#include "perception/ball_sums.h"
#include "perception/simd_dispatch.h"
#include "perception/wild.h"

namespace ironkit::IRONKIT_SIMD_NS {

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
        nx_(grid.num_points() + BallGrid::kPadding), ny_(grid.num_points() + BallGrid::kPadding),
        nz_(grid.num_points() + BallGrid::kPadding), w_(grid.num_points() + BallGrid::kPadding),
        chunks_(grid.num_chunks()) {
    for (auto& c : coords_) c.assign(grid.num_points() + BallGrid::kPadding, 0.f);
    // Normals in grid order (SoA); a NaN normal becomes weight 0 and a zero vector.
    for (std::size_t k = 0; k < grid.num_points(); ++k) {
      const Vec3f& n = normals[order_[k]];
      const bool ok = n.allFinite();
      nx_[k] = ok ? n.x() : 0.f;
      ny_[k] = ok ? n.y() : 0.f;
      nz_[k] = ok ? n.z() : 0.f;
      w_[k] = ok ? 1.f : 0.f;
      // A point without a normal is never a neighbour here: at +inf no ball holds it, so
      // the single-point test counts finite normals without loading their weights.
      constexpr float kFar = std::numeric_limits<float>::infinity();
      for (int a = 0; a < 3; ++a) {
        const float* from = a == 0 ? grid.x() : a == 1 ? grid.y() : grid.z();
        coords_[a][k] = ok ? from[k] : kFar;
      }
    }
    ForEachCell(grid, options.threads, [&](int, std::size_t c) {
      for (std::uint32_t k = grid.cell(c).chunk_begin; k < grid.cell(c).chunk_end; ++k) {
        NormalSum s;
        const BallGrid::Chunk& chunk = grid.chunk(k);
        for (std::uint32_t j = chunk.begin; j < chunk.begin + chunk.count; ++j) AddPoint(&s, j);
        chunks_[k] = s;
      }
    });
  }

  const Agg& ChunkAgg(std::uint32_t k, std::uint32_t) const { return chunks_[k]; }
  void Add(Agg* a, const Agg& b) const {
    a->k += b.k;
    a->x += b.x;
    a->y += b.y;
    a->z += b.z;
  }
  static constexpr int kSums = 4;  // normal sum (3), finite normals counted
  const float* CandidateCoords(int axis) const { return coords_[axis].data(); }
  [[gnu::always_inline]] void Accumulate(VecF* f, const BallLanes& b, std::uint32_t j) const {
    f[0] += Keep(b.in, Load(nx_.data() + j));
    f[1] += Keep(b.in, Load(ny_.data() + j));
    f[2] += Keep(b.in, Load(nz_.data() + j));
    f[3] += Keep(b.in, Splat(1.f));  // in only where the normal is finite (coords_)
  }
  void AddSingles(Agg* a, const double* s, float, float, float, std::uint32_t) const {
    a->x += s[0];
    a->y += s[1];
    a->z += s[2];
    a->k += s[3];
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
  std::vector<NormalSum> chunks_;
  std::vector<float> coords_[3];  // grid coordinates, +inf where the normal is NaN
};

}  // namespace

std::vector<float> ComputeWildFast(const std::vector<Vec3f>& points,
                                   const std::vector<Vec3f>& normals, const WildOptions& options,
                                   std::vector<int>* neighbor_counts) {
  std::vector<float> wild(points.size(), std::numeric_limits<float>::quiet_NaN());
  if (neighbor_counts) neighbor_counts->assign(points.size(), 0);
  if (points.empty()) return wild;
  const BallGrid grid(points, options.radius, options.cells_per_radius, options.threads);
  WildKernel kernel(grid, normals, options, &wild, neighbor_counts);
  SumOverBalls(grid, options.threads, kernel);
  return wild;
}

}  // namespace ironkit::IRONKIT_SIMD_NS
