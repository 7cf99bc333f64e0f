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
