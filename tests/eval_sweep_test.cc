#include <gtest/gtest.h>

#include "core/check.h"
#include "eval/sweep.h"

namespace ironkit::eval {
namespace {

TEST(EvalSweep, GridCoversEveryOrderedPair) {
  const std::vector<ThresholdPair> grid = SweepGrid(SweepOptions{});
  // lower in {0, 0.05, ..., 0.95} (20 values), upper in (lower, 1]: 20 + 19 + ... + 1.
  EXPECT_EQ(grid.size(), 210u);
  for (const ThresholdPair& t : grid) EXPECT_LT(t.lower, t.upper);
  EXPECT_DOUBLE_EQ(grid.front().lower, 0.0);
  EXPECT_DOUBLE_EQ(grid.front().upper, 0.05);
  EXPECT_DOUBLE_EQ(grid.back().lower, 0.95);
  EXPECT_DOUBLE_EQ(grid.back().upper, 1.0);
  SweepOptions bad;
  bad.step = 0;
  EXPECT_THROW(SweepGrid(bad), Error);
}

TEST(EvalSweep, SweepOfATinyImageMatchesHandCounts) {
  // 1 x 4 image, values 0.1 0.5 0.7 0.9; garment point g sits in pixel g; input vertex = g.
  Scan scan = MakeScan({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}});
  PerceptionResult r;
  r.garment = {0, 1, 2, 3};
  r.garment_pixel = {0, 1, 2, 3};
  r.grid.pixel_size = 0.005;
  r.normalized_image = (cv::Mat_<float>(1, 4) << 0.1f, 0.5f, 0.7f, 0.9f);
  r.inner_mask = cv::Mat(1, 4, CV_8U, cv::Scalar(255));
  RegionOptions region;
  region.min_blob_area_m2 = 0;  // single pixels count
  region.edge_band_m = 0;       // a 1 x 4 image is all outline: no edge-band gate
  const std::vector<std::uint8_t> labels = {0, 1, 1, 0};
  const std::vector<ThresholdPair> grid = {{0.4, 0.8}, {0.0, 1.0}, {0.95, 1.0}};
  const std::vector<Scores> s = SweepScan(scan, r, labels, grid, region);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(*s[0].jsi, 1.0);        // {1, 2} vs {1, 2}
  EXPECT_DOUBLE_EQ(*s[1].jsi, 2.0 / 4.0);  // all four vs {1, 2}
  EXPECT_DOUBLE_EQ(*s[2].jsi, 0.0);        // nothing
  // A blob of two pixels is removed by a 3-pixel minimum area (0.005^2 * 3 m^2).
  region.min_blob_area_m2 = 3 * 0.005 * 0.005;
  EXPECT_EQ(SweepScan(scan, r, labels, grid, region)[0].detected, 0u);

  const std::vector<SweepRow> rows = AggregateSweep(grid, {s, s});
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].scored_scans, 2);
  const std::optional<SweepRow> best = BestThresholds(rows);
  ASSERT_TRUE(best);
  EXPECT_DOUBLE_EQ(best->thresholds.lower, 0.4);
  EXPECT_DOUBLE_EQ(best->thresholds.upper, 0.8);
}

TEST(EvalSweep, ResultWithoutImageScoresAsNothingDetected) {
  Scan scan = MakeScan({{0, 0, 0}, {1, 0, 0}});
  PerceptionResult r;  // no plane: no garment, no image
  const std::vector<Scores> s = SweepScan(scan, r, {1, 0}, {{0.4, 0.95}}, RegionOptions{});
  ASSERT_EQ(s.size(), 1u);
  EXPECT_DOUBLE_EQ(*s[0].jsi, 0.0);
}

}  // namespace
}  // namespace ironkit::eval
