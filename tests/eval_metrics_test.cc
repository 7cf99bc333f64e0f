// JSI computed by hand on a tiny labelled scan (issue 3: "the harness's JSI is right").
#include <gtest/gtest.h>

#include "core/check.h"
#include "core/scan.h"
#include "eval/evaluate.h"
#include "eval/metrics.h"

namespace ironkit::eval {
namespace {

// 8 input vertices; vertex 3 was non-finite and dropped by the reader, so the scan keeps 7
// points whose input indices skip 3.
Scan TinyScan() {
  Scan scan;
  scan.input_vertex_count = 8;
  scan.dropped_nonfinite = 1;
  for (std::uint32_t v : {0u, 1u, 2u, 4u, 5u, 6u, 7u}) {
    scan.points.push_back(Vec3f(0.01f * v, 0.f, 0.f));
    scan.input_index.push_back(v);
  }
  return scan;
}

TEST(EvalMetrics, JsiByHandOverInputVertices) {
  const Scan scan = TinyScan();
  PerceptionResult result;
  // Garment = kept points 1..5 (input vertices 1, 2, 4, 5, 6); flagged wrinkle: points 2, 3, 4
  // (input vertices 2, 4, 5).
  result.garment = {1, 2, 3, 4, 5};
  result.garment_wrinkle = {0, 1, 1, 1, 0};
  // Labels per INPUT vertex: 3 (dropped), 4, 5, 7 labelled.
  const std::vector<std::uint8_t> labels = {0, 0, 0, 1, 1, 1, 0, 1};
  const std::vector<std::uint8_t> detected = DetectedInputMask(scan, result);
  ASSERT_EQ(detected, (std::vector<std::uint8_t>{0, 0, 1, 0, 1, 1, 0, 0}));
  const Scores s = ScoreMasks(detected, labels);
  // A = {2, 4, 5}, B = {3, 4, 5, 7}: A n B = {4, 5}, A u B = {2, 3, 4, 5, 7}.
  EXPECT_EQ(s.detected, 3u);
  EXPECT_EQ(s.labelled, 4u);
  EXPECT_EQ(s.intersection, 2u);
  EXPECT_EQ(s.union_size, 5u);
  ASSERT_TRUE(s.jsi && s.precision && s.recall && s.f1);
  EXPECT_DOUBLE_EQ(*s.jsi, 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(*s.precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(*s.recall, 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(*s.f1, 2.0 * (2.0 / 3.0) * 0.5 / (2.0 / 3.0 + 0.5));
  EXPECT_EQ(GarmentInputMask(scan, result), (std::vector<std::uint8_t>{0, 1, 1, 0, 1, 1, 1, 0}));
}

TEST(EvalMetrics, BothEmptyIsACorrectNothing) {
  // Issue 23 item 4: nothing detected on a scan labelled flat is a success (JSI and F1 1);
  // precision and recall stay undefined.
  const Scores s = ScoreMasks({0, 0, 0}, {0, 0, 0});
  ASSERT_TRUE(s.jsi.has_value());
  EXPECT_DOUBLE_EQ(*s.jsi, 1.0);
  EXPECT_TRUE(s.correct_nothing);
  EXPECT_FALSE(s.precision.has_value());
  EXPECT_FALSE(s.recall.has_value());
  ASSERT_TRUE(s.f1.has_value());
  EXPECT_DOUBLE_EQ(*s.f1, 1.0);
}

TEST(EvalMetrics, NothingDetectedScoresZero) {
  const Scores s = ScoreMasks({0, 0, 0}, {1, 0, 1});
  ASSERT_TRUE(s.jsi.has_value());
  EXPECT_DOUBLE_EQ(*s.jsi, 0.0);
  EXPECT_FALSE(s.precision.has_value());
  ASSERT_TRUE(s.recall.has_value());
  EXPECT_DOUBLE_EQ(*s.recall, 0.0);
  // Issue 12 item 1: F1 = 2|A n B| / (|A| + |B|) is defined (0) with nothing detected.
  ASSERT_TRUE(s.f1.has_value());
  EXPECT_DOUBLE_EQ(*s.f1, 0.0);
}

TEST(EvalMetrics, F1IsTwiceTheIntersectionOverTheSizes) {
  // A = {0, 1, 2}, B = {2, 3}: 2 * 1 / (3 + 2).
  const Scores s = ScoreMasks({1, 1, 1, 0}, {0, 0, 1, 1});
  ASSERT_TRUE(s.f1);
  EXPECT_DOUBLE_EQ(*s.f1, 2.0 / 5.0);
  // Detections but no labels: F1 0, recall undefined.
  const Scores d = ScoreMasks({1, 0}, {0, 0});
  ASSERT_TRUE(d.f1);
  EXPECT_DOUBLE_EQ(*d.f1, 0.0);
  EXPECT_FALSE(d.recall.has_value());
}

// The RSD case of issue 12: one labelled scan without any detection. F1's mean keeps it
// (with 0) and says n=3; precision's mean is over the 2 scans with a detection and says so.
TEST(EvalMetrics, SummaryKeepsAScanWithNoDetectionInTheF1MeanAndCountsEveryMean) {
  std::vector<ScanEval> scans(3);
  const std::vector<std::vector<std::uint8_t>> det = {{1, 1, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}};
  const std::vector<std::vector<std::uint8_t>> lab = {{1, 0, 0, 0}, {0, 1, 0, 0}, {1, 0, 0, 0}};
  for (int i = 0; i < 3; ++i) {
    scans[i].evaluated = true;
    scans[i].descriptors["rsd"].scores = ScoreMasks(det[i], lab[i]);
    scans[i].descriptors["rsd"].descriptor_time_s = 1.0;
  }
  const DescriptorSummary s = Summarize(scans, {"rsd"}).at("rsd");
  EXPECT_EQ(s.scans, 3);
  EXPECT_EQ(s.scored_scans, 3);
  EXPECT_EQ(s.f1_scans, 3);
  EXPECT_EQ(s.precision_scans, 2);
  EXPECT_EQ(s.recall_scans, 3);
  EXPECT_EQ(s.time_scans, 3);
  ASSERT_TRUE(s.mean_f1 && s.mean_precision && s.mean_jsi);
  EXPECT_DOUBLE_EQ(*s.mean_f1, (2.0 / 3.0 + 0.0 + 1.0) / 3.0);
  EXPECT_DOUBLE_EQ(*s.mean_precision, (0.5 + 1.0) / 2.0);
  EXPECT_DOUBLE_EQ(*s.mean_jsi, (0.5 + 0.0 + 1.0) / 3.0);
}

TEST(EvalMetrics, PerfectDetectionIsOne) {
  const Scores s = ScoreMasks({1, 0, 1}, {1, 0, 1});
  ASSERT_TRUE(s.jsi && s.f1);
  EXPECT_DOUBLE_EQ(*s.jsi, 1.0);
  EXPECT_DOUBLE_EQ(*s.f1, 1.0);
}

TEST(EvalMetrics, LengthMismatchThrows) {
  EXPECT_THROW(ScoreMasks({1, 0}, {1, 0, 1}), Error);
}

TEST(EvalMetrics, ResultOfAnotherScanThrows) {
  const Scan scan = TinyScan();
  PerceptionResult result;
  result.garment = {7};  // only 7 kept points: index 7 is out of range
  result.garment_wrinkle = {1};
  EXPECT_THROW(DetectedInputMask(scan, result), Error);
}

TEST(EvalMetrics, ScoreResultTakesNormalsPlusDescriptorTime) {
  const Scan scan = TinyScan();
  PerceptionResult result;
  result.status = PerceptionStatus::kOk;
  result.garment = {0};
  result.garment_wrinkle = {1};
  result.timings_s = {{"plane", 1.0}, {"normals", 0.25}, {"descriptor", 0.5}, {"region", 2.0},
                      {"total", 4.0}};
  const DescriptorEval d = ScoreResult(scan, result, {1, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(d.status, "ok");
  ASSERT_TRUE(d.descriptor_time_s && d.total_time_s);
  EXPECT_DOUBLE_EQ(*d.descriptor_time_s, 0.75);
  EXPECT_DOUBLE_EQ(*d.total_time_s, 4.0);
  ASSERT_TRUE(d.scores.jsi);
  EXPECT_DOUBLE_EQ(*d.scores.jsi, 1.0);
}

// Issue 23 item 4: a flat scan with nothing detected scores 1 and counts like any scan; a scan
// without labels is not scored (the mean is partial: 3 of 4).
TEST(EvalMetrics, SummaryCountsACorrectNothingAndMarksAnUnscoredScan) {
  std::vector<ScanEval> scans(3);
  const std::vector<std::vector<std::uint8_t>> det = {{1, 1, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}};
  const std::vector<std::vector<std::uint8_t>> lab = {{1, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}};
  for (int i = 0; i < 3; ++i) {
    scans[i].evaluated = true;
    scans[i].descriptors["wild"].scores = ScoreMasks(det[i], lab[i]);
    scans[i].descriptors["wild"].descriptor_time_s = 1.0 + i;
  }
  ScanEval unlabelled;
  unlabelled.status = "no_labels";
  unlabelled.descriptors["wild"].status = "no_labels";
  scans.push_back(unlabelled);
  const auto summary = Summarize(scans, {"wild"});
  const DescriptorSummary& s = summary.at("wild");
  EXPECT_EQ(s.scans, 3);
  EXPECT_EQ(s.scored_scans, 3);
  EXPECT_EQ(s.expected_scans, 4);
  EXPECT_TRUE(s.partial());
  ASSERT_TRUE(s.mean_jsi);
  EXPECT_DOUBLE_EQ(*s.mean_jsi, (0.5 + 1.0 + 1.0) / 3.0);
  ASSERT_TRUE(s.mean_descriptor_time_s);
  EXPECT_DOUBLE_EQ(*s.mean_descriptor_time_s, 2.0);
  EXPECT_EQ(SummaryValue(summary, "wild", "mean_jsi"), s.mean_jsi);
  EXPECT_FALSE(SummaryValue(summary, "rsd", "mean_jsi").has_value());
}

}  // namespace
}  // namespace ironkit::eval
