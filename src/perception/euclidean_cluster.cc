// Why not PCL's EuclideanClusterExtraction in the pipeline: it was the most expensive stage of
// `perceive` (measured: 2.0 s of 2.5 s on a 533k-vertex synthetic KinectFusion scan, 10.5 s
// of 13 s on a 1M-point dense scene), a sorted kd-tree radius search per point, run twice
// with include_overhang. Here the links come from the exact balls of BallGrid (the same float
// test as FLANN) and a union-find; PCL's version stays as the reference of the tests.
#include "perception/euclidean_cluster.h"

#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/check.h"
#include "perception/neighbors.h"
#include "perception/pcl_bridge.h"

namespace ironkit {
namespace {

void CheckArguments(double tolerance, int min_size) {
  IRONKIT_CHECK(std::isfinite(tolerance) && tolerance > 0.0, "Euclidean cluster tolerance = ",
                tolerance, " is invalid: must be finite and > 0 (m)");
  IRONKIT_CHECK(min_size >= 1, "Euclidean cluster min_size = ", min_size,
                " is invalid: must be >= 1");
}

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0u);
  }
  std::uint32_t Find(std::uint32_t a) {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];  // path halving
      a = parent_[a];
    }
    return a;
  }
  void Union(std::uint32_t a, std::uint32_t b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::uint32_t> parent_;
};

}  // namespace

std::vector<std::uint32_t> LargestEuclideanCluster(const std::vector<Vec3f>& points,
                                                   const std::vector<std::uint32_t>& subset,
                                                   double tolerance, int min_size, int threads) {
  CheckArguments(tolerance, min_size);
  if (subset.empty()) return {};
  std::vector<Vec3f> members(subset.size());
  for (std::size_t k = 0; k < subset.size(); ++k) members[k] = points.at(subset[k]);
  // One cell per tolerance: a ball touches at most 3 x 3 x 3 cells, each of a few points.
  const BallGrid grid(members, tolerance, 1, threads);
  DisjointSets sets(members.size());  // over sorted positions
  std::vector<std::uint32_t> full, band;
  for (std::size_t q = 0; q < grid.num_cells(); ++q) {
    const BallGrid::Cell& cq = grid.cell(q);
    grid.Candidates(q, &full, &band);
    // Links are symmetric: each pair of cells is visited once, from the lower index.
    for (std::uint32_t c : full) {
      if (c < q) continue;
      // Every point of c is linked to every point of q: one star through each cell's first
      // point joins them all (q's own points need not be linked to each other otherwise).
      const BallGrid::Cell& cc = grid.cell(c);
      for (std::uint32_t j = cc.begin; j < cc.end; ++j) sets.Union(cq.begin, j);
      for (std::uint32_t i = cq.begin; i < cq.end; ++i) sets.Union(i, cc.begin);
    }
    for (std::uint32_t c : band) {
      if (c < q) continue;
      const BallGrid::Cell& cc = grid.cell(c);
      for (std::uint32_t i = cq.begin; i < cq.end; ++i) {
        const float x = grid.x()[i], y = grid.y()[i], z = grid.z()[i];
        for (std::uint32_t j = c == q ? i + 1 : cc.begin; j < cc.end; ++j) {
          if (grid.InBall(x, y, z, j)) sets.Union(i, j);
        }
      }
    }
  }
  // Component sizes and the earliest subset entry of each (PCL's cluster order).
  const std::size_t n = members.size();
  std::vector<std::uint32_t> size(n, 0), first(n, std::numeric_limits<std::uint32_t>::max());
  for (std::uint32_t pos = 0; pos < n; ++pos) {
    const std::uint32_t root = sets.Find(pos);
    ++size[root];
    first[root] = std::min(first[root], grid.order()[pos]);
  }
  std::uint32_t best = 0;
  for (std::uint32_t r = 1; r < n; ++r) {
    if (size[r] > size[best] || (size[r] == size[best] && size[r] > 0 && first[r] < first[best])) {
      best = r;
    }
  }
  if (size[best] < static_cast<std::uint32_t>(min_size)) return {};
  std::vector<std::uint32_t> out;
  out.reserve(size[best]);
  for (std::uint32_t pos = 0; pos < n; ++pos) {
    if (sets.Find(pos) == best) out.push_back(subset[grid.order()[pos]]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::uint32_t> LargestEuclideanClusterPcl(const std::vector<Vec3f>& points,
                                                      const std::vector<std::uint32_t>& subset,
                                                      double tolerance, int min_size) {
  CheckArguments(tolerance, min_size);
  if (subset.empty()) return {};
  auto cloud = ToPclXyz(points, subset);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance);
  ec.setMinClusterSize(min_size);
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  if (clusters.empty()) return {};
  const auto largest = std::max_element(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
    return a.indices.size() < b.indices.size();
  });
  std::vector<std::uint32_t> out;
  out.reserve(largest->indices.size());
  for (int i : largest->indices) out.push_back(subset[i]);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace ironkit
