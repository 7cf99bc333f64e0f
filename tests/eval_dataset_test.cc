// Dataset discovery, dataset.json, and the three label sources with their statuses.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/check.h"
#include "eval/dataset.h"
#include "io/image_io.h"
#include "io/scan_io.h"
#include "perception/grid.h"

namespace ironkit::eval {
namespace {
namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("ironkit_eval_dataset_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  std::string str() const { return path_.string(); }

 private:
  fs::path path_;
  static inline int counter_ = 0;
};

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Four vertices, a uchar "label" (0, 3, 0, 1) and a float "score".
void WriteTinyPly(const std::string& path) {
  PlyMesh mesh;
  mesh.points = {{0.f, 0.f, 0.f}, {0.01f, 0.f, 0.f}, {0.f, 0.01f, 0.f}, {0.01f, 0.01f, 0.f}};
  mesh.properties.push_back({"label", PlyProperty::Type::kUChar, {0, 3, 0, 1}});
  mesh.properties.push_back({"score", PlyProperty::Type::kFloat, {0.0, 0.5, 0.25, 0.0}});
  WritePly(path, mesh);
}

TEST(EvalDataset, FolderOfScansSortedWithManifest) {
  TempDir dir;
  WriteTinyPly(dir / "b.ply");
  WriteTinyPly(dir / "a.ply");
  WriteText(dir / "notes.txt", "not a scan");
  WriteText(dir / "dataset.json",
            R"({"preset": "p", "up": "-y", "scans": [{"file": "b.ply", "wrinkles": 2}]})");
  const Dataset ds = ReadDataset(dir.str());
  ASSERT_EQ(ds.scans.size(), 2u);
  EXPECT_EQ(ds.scans[0].name, "a");
  EXPECT_EQ(ds.scans[1].name, "b");
  EXPECT_EQ(ds.scans[0].metadata_json, "{}");
  EXPECT_NE(ds.scans[1].metadata_json.find("\"wrinkles\":2"), std::string::npos);
  ASSERT_TRUE(ds.up.has_value());
  EXPECT_TRUE(ds.up->isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_TRUE(ds.has_manifest);
}

TEST(EvalDataset, UpAsVectorIsNormalised) {
  TempDir dir;
  WriteTinyPly(dir / "a.ply");
  WriteText(dir / "dataset.json", R"({"up_axis": [0, -2, -2]})");
  const Dataset ds = ReadDataset(dir.str());
  ASSERT_TRUE(ds.up);
  EXPECT_NEAR(ds.up->y(), -std::sqrt(0.5), 1e-12);
}

TEST(EvalDataset, ErrorsNameTheFile) {
  TempDir dir;
  try {
    ReadDataset(dir.str());
    ADD_FAILURE() << "empty folder accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("no *.ply or *.pcd"), std::string::npos) << e.what();
  }
  WriteTinyPly(dir / "a.ply");
  WriteText(dir / "dataset.json", "{ not json");
  try {
    ReadDataset(dir.str());
    ADD_FAILURE() << "bad dataset.json accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("dataset.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadDataset(dir / "missing"), FileError);
}

TEST(EvalDataset, LabelsFromVertexPropertyAnyTypeNonzero) {
  TempDir dir;
  WriteTinyPly(dir / "a.ply");
  const Dataset ds = ReadDataset(dir.str());
  const Scan scan = ReadScan(ds.scans[0].path);
  Labels l = LoadLabels(scan, ds.scans[0], LabelOptions{});
  ASSERT_EQ(l.status, LabelStatus::kOk) << l.message;
  EXPECT_EQ(l.source, "property:label");
  EXPECT_EQ(l.per_vertex, (std::vector<std::uint8_t>{0, 1, 0, 1}));
  LabelOptions other;
  other.field = "score";  // a float property
  l = LoadLabels(scan, ds.scans[0], other);
  ASSERT_EQ(l.status, LabelStatus::kOk);
  EXPECT_EQ(l.per_vertex, (std::vector<std::uint8_t>{0, 1, 1, 0}));
  other.field = "nothing";
  l = LoadLabels(scan, ds.scans[0], other);
  EXPECT_EQ(l.status, LabelStatus::kNoLabels);
  EXPECT_STREQ(ToString(l.status), "no_labels");
  EXPECT_NE(l.message.find("nothing"), std::string::npos) << l.message;
}

TEST(EvalDataset, SidecarTextWinsAndWrongLengthIsAStatus) {
  TempDir dir;
  WriteTinyPly(dir / "a.ply");
  const Dataset ds = ReadDataset(dir.str());
  const Scan scan = ReadScan(ds.scans[0].path);
  WriteText(dir / "a.labels.txt", "# per vertex\n1\n0\n0 0\n");
  Labels l = LoadLabels(scan, ds.scans[0], LabelOptions{});
  ASSERT_EQ(l.status, LabelStatus::kOk) << l.message;
  EXPECT_EQ(l.source, "file:a.labels.txt");
  EXPECT_EQ(l.per_vertex, (std::vector<std::uint8_t>{1, 0, 0, 0}));
  WriteText(dir / "a.labels.txt", "1 0 0\n");
  l = LoadLabels(scan, ds.scans[0], LabelOptions{});
  EXPECT_EQ(l.status, LabelStatus::kWrongLength);
  EXPECT_STREQ(ToString(l.status), "labels_wrong_length");
  EXPECT_NE(l.message.find("3 labels but the scan has 4 vertices"), std::string::npos) << l.message;
  EXPECT_NE(l.message.find("a.labels.txt"), std::string::npos);
  WriteText(dir / "a.labels.txt", "1 0 x 0\n");
  l = LoadLabels(scan, ds.scans[0], LabelOptions{});
  EXPECT_EQ(l.status, LabelStatus::kUnreadable);
  EXPECT_NE(l.message.find("'x' is not an integer"), std::string::npos) << l.message;
}

TEST(EvalDataset, PngMaskOverTheRecordedGrid) {
  TempDir dir;
  WriteTinyPly(dir / "a.ply");
  // Grid: board = scan frame, 1 cm pixels, origin (-0.005, 0.015): vertex (x, y) lands in
  // column round(x / 0.01), row 1 - round(y / 0.01).
  WriteText(dir / "a.result.json",
            R"({"status": "ok", "grid": {"board_from_scan": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]],
                "origin_x": -0.005, "origin_y": 0.015, "pixel_size": 0.01, "cols": 2, "rows": 2}})");
  cv::Mat mask = cv::Mat::zeros(2, 2, CV_8U);
  mask.at<std::uint8_t>(0, 1) = 255;  // row 0 (y = 0.01), column 1 (x = 0.01): vertex 3
  mask.at<std::uint8_t>(1, 0) = 255;  // row 1 (y = 0), column 0 (x = 0): vertex 0
  WriteImage(dir / "a.labels.png", mask);
  const Dataset ds = ReadDataset(dir.str());
  const Scan scan = ReadScan(ds.scans[0].path);
  Labels l = LoadLabels(scan, ds.scans[0], LabelOptions{});
  ASSERT_EQ(l.status, LabelStatus::kOk) << l.message;
  EXPECT_EQ(l.source, "png:a.labels.png");
  EXPECT_EQ(l.per_vertex, (std::vector<std::uint8_t>{1, 0, 0, 1}));
  // A mask of another size than the grid is a clear status.
  WriteImage(dir / "a.labels.png", cv::Mat::zeros(3, 2, CV_8U));
  l = LoadLabels(scan, ds.scans[0], LabelOptions{});
  EXPECT_EQ(l.status, LabelStatus::kWrongLength);
  EXPECT_NE(l.message.find("2x3 px"), std::string::npos) << l.message;
  fs::remove(dir / "a.result.json");
  l = LoadLabels(scan, ds.scans[0], LabelOptions{});
  EXPECT_EQ(l.status, LabelStatus::kUnreadable);
  EXPECT_NE(l.message.find("a.result.json"), std::string::npos) << l.message;
}

TEST(EvalDataset, DefaultLabelOptionsAreValid) {
  EXPECT_NO_THROW(LabelOptions{}.Check());
  LabelOptions bad;
  bad.field.clear();
  EXPECT_THROW(bad.Check(), Error);
}

}  // namespace
}  // namespace ironkit::eval
