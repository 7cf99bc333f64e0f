// Fast exact RSD (Marton et al. 2011, as pcl::computeRSD of pcl/features/impl/rsd.hpp, the
// variant RSDEstimation calls): per point, the neighbours of its radius ball are binned by
// distance into `subdivisions` bins, each bin keeps the smallest and largest angle between
// the normals' lines, and two least-squares radii are fitted to the bins' angles.
// Compiled once per instruction set (simd_lanes.h), on the grid of neighbors.h.
//
// Measured need (issue 25): pcl::RSDEstimation took 16-32 s on a 517k-vertex scan (2
// threads) and 1.8 s per paper10 scan, most of the main command's time; most of it is the
// kd-tree radius search and sorting its results, which RSD does not need (min and max do
// not depend on the order). Here the ball is the grid's exact ball (the kd-tree's float
// test, bit for bit), the cosine is PCL's float expression, and since the folded angle
// acos(|c|) falls as |c| grows, each bin keeps only the largest and smallest |cosine| in
// float lanes: acos runs 2 * subdivisions times per point instead of once per neighbour.
// The distance bins are decided on the float squared distance with thresholds found once
// by bisection over floats, so they are PCL's floor(n * sqrt(double(d2)) / r) exactly.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/threads.h"
#include "perception/ball_sums.h"
#include "perception/rsd.h"
#include "perception/simd_dispatch.h"

namespace ironkit::IRONKIT_SIMD_NS {

namespace {

// PCL's distance bin of a float squared distance (-1: skipped, dist > max_dist).
int PclBin(float d2, double max_dist, int bins) {
  const double dist = std::sqrt(static_cast<double>(d2));
  if (dist > max_dist) return -1;
  return static_cast<int>(std::floor(bins * dist / max_dist));
}

// The smallest non-negative float d2 with pred(d2) true (pred monotone, false at 0), or
// +inf when none below `limit` is.
template <class Pred>
float FirstFloat(float limit, Pred pred) {
  std::uint32_t lo = 0, hi;  // bit patterns of non-negative floats order like the floats
  std::memcpy(&hi, &limit, sizeof hi);
  if (!pred(limit)) return std::numeric_limits<float>::infinity();
  while (hi - lo > 1) {  // pred(lo) false, pred(hi) true
    const std::uint32_t mid = lo + (hi - lo) / 2;
    float f;
    std::memcpy(&f, &mid, sizeof f);
    (pred(f) ? hi : lo) = mid;
  }
  float f;
  std::memcpy(&f, &hi, sizeof f);
  return f;
}

constexpr int kMaxBins = 16;  // larger subdivisions run the PCL way (see rsd.cc)

struct Thresholds {
  // bin k holds d2 in [edge[k], edge[k + 1]); edge[0] = 0, edge[bins] = first d2 PCL skips
  // or would index past the last bin (dist == max_dist exactly: out of bounds in PCL).
  float edge[kMaxBins + 1];
};

Thresholds MakeThresholds(const BallGrid& grid, double max_dist, int bins) {
  Thresholds t;
  std::fill(std::begin(t.edge), std::end(t.edge), std::numeric_limits<float>::infinity());
  // Every ball distance is below radius_sq (the kd-tree's test), so search up to it.
  const float limit = std::nextafter(grid.radius_sq(), std::numeric_limits<float>::infinity());
  t.edge[0] = 0.f;
  for (int k = 1; k < bins; ++k) {
    t.edge[k] = FirstFloat(limit, [&](float d2) {
      const int b = PclBin(d2, max_dist, bins);
      return b < 0 || b >= k;
    });
  }
  t.edge[bins] = FirstFloat(limit, [&](float d2) {
    const int b = PclBin(d2, max_dist, bins);
    return b < 0 || b >= bins;
  });
  return t;
}

// Per point: in each bin the largest and smallest |cosine| in float lanes.
template <int kBins>
struct BinLanes {
  VecF max_abs[kBins];  // 0 when empty (the folded angle pi/2 is never smaller)
  VecF min_abs[kBins];  // 2 when empty
  VecI any;             // some neighbour other than the point itself in the ball
};

class RsdKernel {
 public:
  RsdKernel(const BallGrid& grid, const std::vector<Vec3f>& normals_sorted,
            const RsdOptions& options)
      : grid_(grid), options_(options),
        thresholds_(MakeThresholds(grid, options.radius, options.subdivisions)) {
    for (int a = 0; a < 3; ++a) n_[a].assign(grid.num_points() + BallGrid::kPadding, 0.f);
    for (std::size_t k = 0; k < grid.num_points(); ++k) {
      for (int a = 0; a < 3; ++a) n_[a][k] = normals_sorted[k][a];
    }
  }

  // r_min, r_max of sorted position i from its candidate ranges [begin, end).
  template <int kBins>
  void Point(std::uint32_t i, const std::vector<std::uint32_t>& ranges, float* r_min,
             float* r_max) const {
    const VecF qx = Splat(grid_.x()[i]), qy = Splat(grid_.y()[i]), qz = Splat(grid_.z()[i]);
    const VecF mx = Splat(n_[0][i]), my = Splat(n_[1][i]), mz = Splat(n_[2][i]);
    const VecF r2 = Splat(grid_.radius_sq());
    VecF edge[kBins + 1];
    for (int k = 0; k <= kBins; ++k) edge[k] = Splat(thresholds_.edge[k]);
    BinLanes<kBins> b;
    for (int k = 0; k < kBins; ++k) {
      b.max_abs[k] = VecF{};
      b.min_abs[k] = Splat(2.f);
    }
    b.any = VecI{};
    const VecI self = SplatI(static_cast<std::int32_t>(i));
    const VecF one = Splat(1.f), two = Splat(2.f);
    for (std::size_t r = 0; r < ranges.size(); r += 2) {
      const std::uint32_t begin = ranges[r], end = ranges[r + 1];
      const VecI vend = SplatI(static_cast<std::int32_t>(end));
      for (std::uint32_t j = begin; j < end; j += kLanes) {
        const VecI index = SplatI(static_cast<std::int32_t>(j)) + Iota();
        const BallLanes t = TestBall(grid_, j, index < vend, qx, qy, qz, r2);
        // PCL skips the first (nearest) result, the point itself.
        const VecI in = t.in & (index != self);
        b.any |= in;
        if (MoveMask(in) == 0) continue;
        VecF d2 = t.dx * t.dx;
        d2 = d2 + t.dy * t.dy;
        d2 = d2 + t.dz * t.dz;
        // PCL: n_j[0] * n_i[0] + n_j[1] * n_i[1] + n_j[2] * n_i[2], in float.
        VecF c = Load(n_[0].data() + j) * mx;
        c = c + Load(n_[1].data() + j) * my;
        c = c + Load(n_[2].data() + j) * mz;
        VecF a = Abs(c);
        a = a > one ? one : a;  // PCL clamps the cosine to [-1, 1]
        for (int k = 0; k < kBins; ++k) {
          const VecI m = in & (d2 >= edge[k]) & (d2 < edge[k + 1]);
          const VecF hi = Keep(m, a);
          b.max_abs[k] = b.max_abs[k] > hi ? b.max_abs[k] : hi;
          const VecF lo = m ? a : two;
          b.min_abs[k] = b.min_abs[k] < lo ? b.min_abs[k] : lo;
        }
      }
    }
    if (MoveMask(b.any) == 0) {  // PCL: fewer than 2 indices -> 0, 0 (undefined here)
      *r_min = *r_max = std::numeric_limits<float>::quiet_NaN();
      return;
    }
    Fit<kBins>(b, r_min, r_max);
  }

  // PCL's fit of the bins' angles (rsd.hpp: A'A r = A'D, min with plane_radius, 1.1 / 0.9).
  template <int kBins>
  void Fit(const BinLanes<kBins>& b, float* r_min, float* r_max) const {
    const double max_dist = options_.radius, plane_radius = options_.plane_radius;
    const int bins = options_.subdivisions;
    double amin2 = 0, amin_d = 0, amax2 = 0, amax_d = 0;
    for (int k = 0; k < std::min(kBins, bins); ++k) {
      float hi = 0.f, lo = 2.f;
      for (int l = 0; l < kLanes; ++l) {
        hi = std::max(hi, b.max_abs[k][l]);
        lo = std::min(lo, b.min_abs[k][l]);
      }
      const bool empty = lo > 1.f;
      // Bin 0 starts at min = max = 0 in PCL; the others are used only when not empty.
      if (k > 0 && empty) continue;
      const double p_min = k == 0 ? 0.0 : std::acos(static_cast<double>(hi));
      const double p_max = empty ? 0.0 : std::acos(static_cast<double>(lo));
      const double f = (k + 0.5) * max_dist / bins;
      amin2 += p_min * p_min;
      amin_d += p_min * f;
      amax2 += p_max * p_max;
      amax_d += p_max * f;
    }
    float min_radius = amin2 == 0.0f ? float(plane_radius) : float(std::min(amin_d / amin2, plane_radius));
    float max_radius = amax2 == 0.0f ? float(plane_radius) : float(std::min(amax_d / amax2, plane_radius));
    min_radius *= 1.1f;
    max_radius *= 0.9f;
    *r_min = std::min(min_radius, max_radius);
    *r_max = std::max(min_radius, max_radius);
  }

 private:
  const BallGrid& grid_;
  const RsdOptions& options_;
  std::vector<float> n_[3];  // normals in grid order, padded like BallGrid::x()
  Thresholds thresholds_;
};

// Candidate cells of query cell q as merged ranges of sorted positions: cells adjacent in
// memory (a column's consecutive cells) become one range, so fewer half-empty lane groups.
void CandidateRanges(const BallGrid& grid, std::size_t q, std::vector<std::uint32_t>* full,
                     std::vector<std::uint32_t>* band, std::vector<std::uint32_t>* ranges) {
  grid.Candidates(q, full, band);
  full->insert(full->end(), band->begin(), band->end());
  std::sort(full->begin(), full->end());
  ranges->clear();
  for (std::uint32_t c : *full) {
    const BallGrid::Cell& cell = grid.cell(c);
    if (!ranges->empty() && ranges->back() == cell.begin) {
      ranges->back() = cell.end;
    } else {
      ranges->push_back(cell.begin);
      ranges->push_back(cell.end);
    }
  }
}

template <int kBins>
void RunKernel(const BallGrid& grid, const RsdKernel& kernel, int threads,
               std::vector<float>* r_min, std::vector<float>* r_max) {
  struct Scratch {
    std::vector<std::uint32_t> full, band, ranges;
  };
  std::vector<Scratch> scratch(static_cast<std::size_t>(ResolveThreads(threads)));
  ForEachCell(grid, threads, [&](int thread, std::size_t q) {
    Scratch& s = scratch[static_cast<std::size_t>(thread)];
    CandidateRanges(grid, q, &s.full, &s.band, &s.ranges);
    const BallGrid::Cell& cq = grid.cell(q);
    for (std::uint32_t i = cq.begin; i < cq.end; ++i) {
      kernel.Point<kBins>(i, s.ranges, &(*r_min)[i], &(*r_max)[i]);
    }
  });
}

}  // namespace

bool RsdFastSupports(int subdivisions) { return subdivisions >= 1 && subdivisions <= kMaxBins; }

void ComputeRsdFastKept(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                        const RsdOptions& options, std::vector<float>* r_min,
                        std::vector<float>* r_max) {
  const BallGrid grid(points, options.radius, options.cells_per_radius, options.threads);
  std::vector<Vec3f> sorted(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) sorted[k] = normals[grid.order()[k]];
  const RsdKernel kernel(grid, sorted, options);
  std::vector<float> lo(points.size()), hi(points.size());
  // The default (5 bins) compiled with its bin count; others with the widest bin table.
  if (options.subdivisions == 5) {
    RunKernel<5>(grid, kernel, options.threads, &lo, &hi);
  } else {
    RunKernel<kMaxBins>(grid, kernel, options.threads, &lo, &hi);
  }
  r_min->resize(points.size());
  r_max->resize(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    (*r_min)[grid.order()[k]] = lo[k];
    (*r_max)[grid.order()[k]] = hi[k];
  }
}

}  // namespace ironkit::IRONKIT_SIMD_NS
