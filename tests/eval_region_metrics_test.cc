// Region recall and false area (issue 22 item 4) on hand-made grids with known answers, and
// the vertex label images / referenced frames that the real development set uses.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/check.h"
#include "core/scan.h"
#include "eval/dataset.h"
#include "eval/evaluate.h"
#include "eval/metrics.h"
#include "io/image_io.h"

namespace ironkit::eval {
namespace {
namespace fs = std::filesystem;

constexpr double kMm = 0.001;  // pixel size of these grids: 1 mm, so 1 cm = 10 px

// A horizontal bar of label id `id`: columns [c0, c1], rows [r0, r1].
void Bar(cv::Mat& ids, int id, int c0, int c1, int r0, int r1) {
  ids(cv::Rect(c0, r0, c1 - c0 + 1, r1 - r0 + 1)).setTo(id);
}

TEST(RegionMetrics, HalfCoveredRegionIsFoundAndJustUnderHalfIsNot) {
  // A 40 x 1 px label line at row 50, columns 20..59. A detection on columns 20..29 covers those
  // and, within 1 cm (10 px), columns 30..39 too: 20 of 40 = exactly half -> found.
  cv::Mat ids(100, 100, CV_32S, cv::Scalar(0));
  Bar(ids, 1, 20, 59, 50, 50);
  cv::Mat det(100, 100, CV_8U, cv::Scalar(0));
  det(cv::Rect(20, 50, 10, 1)).setTo(255);
  RegionScores s = ScoreRegions(ids, det, kMm, false);
  EXPECT_TRUE(s.scored);
  EXPECT_EQ(s.regions, 1);
  EXPECT_EQ(s.found, 1);
  ASSERT_TRUE(s.region_recall);
  EXPECT_DOUBLE_EQ(*s.region_recall, 1.0);
  EXPECT_DOUBLE_EQ(s.false_area_cm2, 0.0);
  EXPECT_NEAR(s.detected_area_cm2, 10 * 0.01, 1e-12);  // 10 px of 1 mm^2 = 0.1 cm^2
  EXPECT_NEAR(s.labelled_area_cm2, 40 * 0.01, 1e-12);
  // One column fewer: 19 of 40 covered -> not found.
  det.at<std::uint8_t>(50, 29) = 0;
  s = ScoreRegions(ids, det, kMm, false);
  EXPECT_EQ(s.found, 0);
  EXPECT_DOUBLE_EQ(*s.region_recall, 0.0);
}

TEST(RegionMetrics, DetectionOneAndAHalfCentimetresAwayNeitherFindsNorIsFalse) {
  // The label line at row 20; a parallel detection line at row 35: 15 mm away. Farther than
  // 1 cm (the region is not found) but nearer than 2 cm (not false area).
  cv::Mat ids(60, 80, CV_32S, cv::Scalar(0));
  Bar(ids, 1, 10, 69, 20, 20);
  cv::Mat det(60, 80, CV_8U, cv::Scalar(0));
  det(cv::Rect(10, 35, 60, 1)).setTo(255);
  RegionScores s = ScoreRegions(ids, det, kMm, false);
  EXPECT_EQ(s.found, 0);
  EXPECT_DOUBLE_EQ(s.false_area_cm2, 0.0);
  // At 25 mm it is false: all 60 px = 0.6 cm^2.
  det.setTo(0);
  det(cv::Rect(10, 45, 60, 1)).setTo(255);
  s = ScoreRegions(ids, det, kMm, false);
  EXPECT_NEAR(s.false_area_cm2, 0.6, 1e-12);
  // Exactly 1 cm away counts as within 1 cm (found), a diagonal 2 cm + is false.
  det.setTo(0);
  det(cv::Rect(10, 30, 60, 1)).setTo(255);
  s = ScoreRegions(ids, det, kMm, false);
  EXPECT_EQ(s.found, 1);
}

TEST(RegionMetrics, FlatScanHasNoRecallAndAllDetectionIsFalse) {
  cv::Mat ids(30, 30, CV_32S, cv::Scalar(0));
  cv::Mat det(30, 30, CV_8U, cv::Scalar(0));
  det(cv::Rect(0, 0, 5, 4)).setTo(255);
  const RegionScores s = ScoreRegions(ids, det, 0.005, true);
  EXPECT_EQ(s.regions, 0);
  EXPECT_FALSE(s.region_recall);
  EXPECT_NEAR(s.false_area_cm2, 20 * 0.25, 1e-9);  // 20 px of 5 mm = 0.25 cm^2 each
  EXPECT_NEAR(s.detected_area_cm2, s.false_area_cm2, 1e-12);
}

TEST(RegionMetrics, NothingDetectedFindsNoRegion) {
  cv::Mat ids(30, 30, CV_32S, cv::Scalar(0));
  Bar(ids, 1, 2, 20, 5, 6);
  const RegionScores s = ScoreRegions(ids, cv::Mat(30, 30, CV_8U, cv::Scalar(0)), kMm, true);
  EXPECT_EQ(s.regions, 1);
  EXPECT_EQ(s.found, 0);
  EXPECT_DOUBLE_EQ(s.false_area_cm2, 0.0);
}

TEST(RegionMetrics, CrossingCreasesWithIdsAreTwoRegionsAndComponentsMergeThem) {
  // A horizontal crease (id 1) and a vertical one (id 2) crossing; only the horizontal is detected.
  cv::Mat ids(100, 100, CV_32S, cv::Scalar(0));
  Bar(ids, 1, 10, 89, 50, 51);
  Bar(ids, 2, 50, 51, 10, 89);
  cv::Mat det(100, 100, CV_8U, cv::Scalar(0));
  det(cv::Rect(10, 50, 80, 2)).setTo(255);
  RegionScores s = ScoreRegions(ids, det, kMm, /*components=*/false);
  EXPECT_EQ(s.regions, 2);
  EXPECT_EQ(s.found, 1);  // the vertical one: only its 20 px near the crossing are covered
  EXPECT_DOUBLE_EQ(*s.region_recall, 0.5);
  s = ScoreRegions(ids, det, kMm, /*components=*/true);
  EXPECT_EQ(s.regions, 1);  // connected: one region
  EXPECT_EQ(s.found, 1);
}

TEST(RegionMetrics, TwoSeparateBlobsAreTwoComponents) {
  cv::Mat ids(40, 100, CV_32S, cv::Scalar(0));
  Bar(ids, 1, 5, 25, 10, 12);
  Bar(ids, 1, 60, 90, 10, 12);
  cv::Mat det(40, 100, CV_8U, cv::Scalar(0));
  det(cv::Rect(5, 11, 21, 1)).setTo(255);
  const RegionScores s = ScoreRegions(ids, det, kMm, true);
  EXPECT_EQ(s.regions, 2);
  EXPECT_EQ(s.found, 1);
}

TEST(RegionMetrics, RejectsMismatchedInputsAndBadOptions) {
  cv::Mat ids(10, 10, CV_32S, cv::Scalar(0));
  EXPECT_THROW(ScoreRegions(ids, cv::Mat(10, 11, CV_8U, cv::Scalar(0)), kMm, true), Error);
  EXPECT_THROW(ScoreRegions(ids, cv::Mat(10, 10, CV_32F, cv::Scalar(0)), kMm, true), Error);
  RegionScoreOptions bad;
  bad.found_fraction = 0;
  EXPECT_THROW(ScoreRegions(ids, cv::Mat(10, 10, CV_8U, cv::Scalar(0)), kMm, true, bad), Error);
}

TEST(RegionMetrics, SummaryMeansCarryTheirCounts) {
  std::vector<ScanEval> scans(3);
  for (ScanEval& s : scans) s.evaluated = true;
  auto& a = scans[0].descriptors["height"].regions;  // 2 of 4 found, 3 cm^2 false
  a.scored = true, a.regions = 4, a.found = 2, a.region_recall = 0.5, a.false_area_cm2 = 3;
  auto& b = scans[1].descriptors["height"].regions;  // 1 of 1, 1 cm^2 false
  b.scored = true, b.regions = 1, b.found = 1, b.region_recall = 1.0, b.false_area_cm2 = 1;
  auto& c = scans[2].descriptors["height"].regions;  // flat: 8 cm^2 detected, all false
  c.scored = true, c.false_area_cm2 = 8;
  const RegionSummary r = SummarizeRegions(scans, "height");
  EXPECT_EQ(r.scans, 3);
  EXPECT_EQ(r.region_scans, 2);
  EXPECT_EQ(r.flat_scans, 1);
  EXPECT_EQ(r.regions, 5);
  EXPECT_EQ(r.found, 3);
  EXPECT_DOUBLE_EQ(*r.mean_region_recall, 0.75);
  EXPECT_DOUBLE_EQ(*r.mean_false_area_cm2, 4.0);
  EXPECT_DOUBLE_EQ(*r.mean_false_area_flat_cm2, 8.0);
  const auto summary = Summarize(scans, {"height"});
  EXPECT_EQ(SummaryValue(summary, "height", "mean_region_recall"), 0.75);
}

// A scan of 6 x 4 input vertices (an organised frame), all finite.
Scan GridScan() {
  Scan scan;
  scan.input_vertex_count = 24;
  for (std::uint32_t v = 0; v < 24; ++v) {
    scan.points.push_back(Vec3f(0.01f * (v % 6), 0.01f * (v / 6), 0.f));
    scan.input_index.push_back(v);
  }
  return scan;
}

class VertexLabels : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("ironkit_vertex_labels_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "ds");
    fs::create_directories(dir_ / "frames");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(VertexLabels, ImagePixelIsTheVertexAndItsValueTheRegion) {
  cv::Mat img(4, 6, CV_8U, cv::Scalar(0));
  img.at<std::uint8_t>(0, 1) = 3;  // vertex 1, region 3
  img.at<std::uint8_t>(2, 5) = 7;  // vertex 17, region 7
  const std::string png = (dir_ / "s.vertex_labels.png").string();
  WriteImage(png, img);
  const Labels l = LabelsFromVertexImage(GridScan(), png);
  ASSERT_EQ(l.status, LabelStatus::kOk) << l.message;
  EXPECT_EQ(l.count(), 2u);
  EXPECT_EQ(l.per_vertex[1], 1);
  EXPECT_EQ(l.per_vertex[17], 1);
  EXPECT_EQ(l.region_ids[1], 3);
  EXPECT_EQ(l.region_ids[17], 7);
  EXPECT_EQ(l.source, "vertex_png:s.vertex_labels.png");
  // Wrong size: a status naming the file and both counts.
  WriteImage(png, cv::Mat(4, 5, CV_8U, cv::Scalar(0)));
  const Labels bad = LabelsFromVertexImage(GridScan(), png);
  EXPECT_EQ(bad.status, LabelStatus::kWrongLength);
  EXPECT_NE(bad.message.find("s.vertex_labels.png"), std::string::npos);
  EXPECT_NE(bad.message.find("24 vertices"), std::string::npos);
}

TEST_F(VertexLabels, DatasetReferencesAFrameOutsideItsFolderAndSaysWhenItIsAbsent) {
  std::ofstream(dir_ / "frames" / "a.ply") << "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                                              "property float y\nproperty float z\nend_header\n";
  std::ofstream(dir_ / "ds" / "dataset.json")
      << R"({"role": "development", "frames_root": "../frames", "scans": [{"name": "first", "frame": "a.ply"}]})";
  const Dataset ds = ReadDataset((dir_ / "ds").string());
  ASSERT_EQ(ds.scans.size(), 1u);
  EXPECT_EQ(ds.scans[0].name, "first");
  EXPECT_TRUE(ds.scans[0].external);
  EXPECT_EQ(fs::path(ds.scans[0].path).filename(), "a.ply");
  EXPECT_EQ(fs::path(ds.scans[0].label_dir), dir_ / "ds");
  // Absent: one error naming the frame and the manifest.
  std::ofstream(dir_ / "ds" / "dataset.json")
      << R"({"frames_root": "../frames", "scans": [{"name": "first", "frame": "missing.pcd"}]})";
  try {
    ReadDataset((dir_ / "ds").string());
    FAIL() << "an absent frame was accepted";
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("missing.pcd"), std::string::npos) << what;
    EXPECT_NE(what.find("absent"), std::string::npos) << what;
    EXPECT_NE(what.find("dataset.json"), std::string::npos) << what;
  }
}

TEST_F(VertexLabels, ProvenanceComesFromThePngTextOrTheManifest) {
  // A PNG with a tEXt chunk written by hand (keyword NUL text): what the label page saves.
  cv::Mat img(4, 6, CV_8U, cv::Scalar(0));
  const std::string plain = (dir_ / "plain.png").string();
  WriteImage(plain, img);
  std::ifstream in(plain, std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string body = std::string("ironkit:label-start") + '\0' + "empty";
  std::vector<std::uint8_t> chunk = {0, 0, 0, static_cast<std::uint8_t>(body.size()), 't', 'E', 'X', 't'};
  chunk.insert(chunk.end(), body.begin(), body.end());
  chunk.insert(chunk.end(), {0, 0, 0, 0});  // CRC (not checked by the reader)
  bytes.insert(bytes.begin() + 33, chunk.begin(), chunk.end());  // after the signature and IHDR
  const std::string png = (dir_ / "ds" / "s.vertex_labels.png").string();
  std::ofstream(png, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  EXPECT_EQ(PngText(png, "ironkit:label-start"), "empty");
  EXPECT_EQ(PngText(png, "other"), "");
  DatasetScan entry;
  entry.name = "s";
  entry.path = (dir_ / "frames" / "s.ply").string();
  entry.label_dir = (dir_ / "ds").string();
  EXPECT_EQ(LoadLabels(GridScan(), entry, {}).provenance, "empty");
  // Without a text chunk: dataset.json's label_provenance for the scan.
  WriteImage(png, img);
  entry.metadata_json = R"({"label_provenance": "hand traces, blind"})";
  const Labels l = LoadLabels(GridScan(), entry, {});
  EXPECT_EQ(l.status, LabelStatus::kOk);
  EXPECT_EQ(l.provenance, "hand traces, blind");
}

TEST(RegionMetrics, NamedRegionOutsideTheGridCountsAsNotFound) {
  // 24 vertices on a 6 x 4 cm patch; a result grid covering only x < 3 cm (3 columns of 1 cm).
  Scan scan = GridScan();
  PerceptionResult result;
  result.grid.pixel_size = 0.01;
  result.grid.origin_x = -0.005;
  result.grid.origin_y = 0.005;  // rows go toward -y: vertex 0 (y = 0) is in row 0
  result.grid.cols = 3;
  result.grid.rows = 4;
  result.wrinkle_region = cv::Mat(4, 3, CV_8U, cv::Scalar(0));
  result.wrinkle_region.at<std::uint8_t>(0, 0) = 255;
  std::vector<std::uint8_t> labels(24, 0);
  std::vector<std::uint16_t> ids(24, 0);
  labels[0] = 1, ids[0] = 1;  // at (0, 0): in the grid, detected
  labels[5] = 1, ids[5] = 2;  // at (5 cm, 0): outside the grid
  const RegionScores s = ScoreResultRegions(scan, result, labels, ids, -1, 1);
  EXPECT_EQ(s.regions, 2);
  EXPECT_EQ(s.found, 1);
  EXPECT_DOUBLE_EQ(*s.region_recall, 0.5);
  // No grid at all (no plane): both regions count, none found.
  const RegionScores none = ScoreResultRegions(scan, PerceptionResult{}, labels, ids, -1, 1);
  EXPECT_TRUE(none.scored);
  EXPECT_EQ(none.regions, 2);
  EXPECT_EQ(none.found, 0);
}

}  // namespace
}  // namespace ironkit::eval
