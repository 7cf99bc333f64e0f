// The grid's balls are exactly the kd-tree's (pcl::search::KdTree radiusSearch), including
// points at distance r up to float rounding, and cells are bucketed consistently.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/check.h"
#include "perception/neighbors.h"
#include "perception/wild.h"
#include "perception_descriptor_test_clouds.h"

namespace ironkit {
namespace {

std::vector<int> KdTreeBallSizes(const std::vector<Vec3f>& points, double radius) {
  // With all normals finite, ComputeWildPcl's k is the kd-tree radiusSearch result size.
  std::vector<Vec3f> normals(points.size(), Vec3f::UnitZ());
  WildOptions options;
  options.radius = radius;
  options.threads = 1;
  std::vector<int> counts;
  ComputeWildPcl(points, normals, options, &counts);
  return counts;
}

TEST(BallGrid, LatticeWithPointsExactlyAtTheRadiusMatchesKdTree) {
  // Spacing 5 mm, radius 1 cm: many pairs at exactly r (and at r*sqrt(...)) in real numbers;
  // float rounding decides, and the grid must decide like FLANN.
  const auto points = testing::Plane(40, 0.005);
  for (int cpr : {0, 1, 3, 8}) {
    EXPECT_EQ(testing::BallSizes(points, 0.01, cpr), KdTreeBallSizes(points, 0.01)) << "cpr " << cpr;
  }
}

TEST(BallGrid, RandomAndSparseCloudsMatchKdTree) {
  const auto surface = testing::RandomSurface(4000, 7);
  EXPECT_EQ(testing::BallSizes(surface, 0.02, 0), KdTreeBallSizes(surface, 0.02));
  EXPECT_EQ(testing::BallSizes(surface, 0.02, 5), KdTreeBallSizes(surface, 0.02));
  const auto sparse = testing::SparseCube(500, 3);
  EXPECT_EQ(testing::BallSizes(sparse, 0.015, 0), KdTreeBallSizes(sparse, 0.015));
}

TEST(BallGrid, BallOfIsTheBruteForceBall) {
  const auto points = testing::RandomSurface(1500, 11);
  const BallGrid grid(points, 0.015, 4);
  std::vector<std::uint32_t> ball;
  for (std::uint32_t k = 0; k < grid.num_points(); k += 7) {
    grid.BallOf(k, &ball);
    std::vector<std::uint32_t> brute;
    for (std::uint32_t j = 0; j < grid.num_points(); ++j)
      if (grid.InBall(grid.x()[k], grid.y()[k], grid.z()[k], j)) brute.push_back(j);
    std::sort(ball.begin(), ball.end());
    ASSERT_EQ(ball, brute) << "point " << k;
  }
}

TEST(BallGrid, OrderIsAPermutationAndCellsPartitionIt) {
  const auto points = testing::SparseCube(800, 5);
  const BallGrid grid(points, 0.01, 2);
  std::vector<std::uint32_t> order = grid.order();
  std::sort(order.begin(), order.end());
  std::vector<std::uint32_t> iota(points.size());
  std::iota(iota.begin(), iota.end(), 0u);
  EXPECT_EQ(order, iota);
  std::uint32_t next = 0;
  for (std::size_t c = 0; c < grid.num_cells(); ++c) {
    EXPECT_EQ(grid.cell(c).begin, next);
    EXPECT_GT(grid.cell(c).end, grid.cell(c).begin);
    next = grid.cell(c).end;
  }
  EXPECT_EQ(next, points.size());
}

TEST(BallGrid, ChunksSplitEachCellIntoCompactPiecesOfAtMost16Points) {
  // The kernels' unit (ball_sums.h): a cell of n points is ceil(n / 16) chunks of nearly
  // equal size, consecutive in sorted order, each with the tight bounds of its points; the
  // cell's points run in Morton order of a 4x4x4 sub-grid, so on a dense plane a chunk
  // covers about its share of the cell, not the whole cell.
  const auto points = testing::Plane(120, 0.001);  // 14,400 points, 12 cm square
  const BallGrid grid(points, 0.02, 2);              // 1 cm cells of ~100 points
  std::size_t chunks = 0;
  double chunk_area = 0.0, cell_area = 0.0;
  for (std::size_t c = 0; c < grid.num_cells(); ++c) {
    const BallGrid::Cell& cell = grid.cell(c);
    const std::uint32_t n = cell.end - cell.begin, m = cell.chunk_end - cell.chunk_begin;
    ASSERT_EQ(m, (n + BallGrid::kChunkPoints - 1) / BallGrid::kChunkPoints) << "cell " << c;
    std::uint32_t next = cell.begin;
    for (std::uint32_t k = cell.chunk_begin; k < cell.chunk_end; ++k) {
      const BallGrid::Chunk& chunk = grid.chunk(k);
      ASSERT_EQ(chunk.begin, next);
      ASSERT_GE(chunk.count, n / m);
      ASSERT_LE(chunk.count, (n + m - 1) / m);
      Vec3f lo = Vec3f::Constant(1e9f), hi = Vec3f::Constant(-1e9f);
      for (std::uint32_t j = chunk.begin; j < chunk.begin + chunk.count; ++j) {
        const Vec3f p(grid.x()[j], grid.y()[j], grid.z()[j]);
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      ASSERT_EQ(chunk.lo, lo);
      ASSERT_EQ(chunk.hi, hi);
      if (n >= 64) {
        chunk_area += (hi.x() - lo.x()) * (hi.y() - lo.y());
        ++chunks;
      }
      next += chunk.count;
    }
    ASSERT_EQ(next, cell.end);
    if (n >= 64) cell_area += (cell.hi.x() - cell.lo.x()) * (cell.hi.y() - cell.lo.y());
  }
  EXPECT_EQ(grid.num_chunks(), grid.cell(grid.num_cells() - 1).chunk_end);
  ASSERT_GT(chunks, 0u);
  // Compact: together the chunks' boxes cover little more than the cells' area (1.64x here:
  // Morton runs of 2.5 mm sub-cells on a 1 mm lattice); chunks of an unsorted cell would
  // each span most of it, ~7x (7 chunks a cell).
  EXPECT_LT(chunk_area, 2.5 * cell_area);
}

TEST(BallGrid, RejectsBadRadiusAndNonFinitePoints) {
  const std::vector<Vec3f> points = {Vec3f(0, 0, 0)};
  EXPECT_THROW(BallGrid(points, 0.0), Error);
  EXPECT_THROW(BallGrid(points, 0.01, -1), Error);
  const std::vector<Vec3f> bad = {Vec3f(0, std::nanf(""), 0)};
  EXPECT_THROW(BallGrid(bad, 0.01), Error);
  EXPECT_EQ(BallGrid(std::vector<Vec3f>{}, 0.01).num_cells(), 0u);
}

}  // namespace
}  // namespace ironkit
