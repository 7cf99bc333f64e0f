// Figures rendered off-screen (DISPLAY unset, no Xvfb) for a small hand-built scene with a
// known answer: a 0.6 x 0.4 m board with a red 0.30 x 0.20 m garment carrying one straight
// ridge along board x at y = 0; the scan frame is the board frame moved by a known rigid
// transform, so the board-aligned top view only comes out right if board_from_scan is used.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "render/figures.h"

namespace ironkit::render {
namespace {

namespace fs = std::filesystem;

constexpr double kPixel = 0.005;          // m, grid pixel and point spacing
constexpr double kGarmentX = 0.15;        // garment half-size along board x, m
constexpr double kGarmentY = 0.10;        // along board y
constexpr Rgb kRed{200, 30, 30};

double Ridge(double y) { return 0.02 * std::exp(-(y / 0.02) * (y / 0.02)); }
double Descriptor(double y) { return 1.0 - 0.6 * std::exp(-(y / 0.02) * (y / 0.02)); }
bool Detected(double y) { return std::abs(y) < 0.03; }
bool Truth(double x, double y) { return std::abs(y) < 0.02 || (x > 0.05 && std::abs(y) < 0.045); }

struct Fixture {
  Scan scan;
  PerceptionResult result;
  std::vector<std::uint8_t> truth;
};

Fixture MakeScene() {
  Fixture f;
  Eigen::Isometry3d scan_from_board = Eigen::Isometry3d::Identity();
  scan_from_board.linear() =
      (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(-2.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
  scan_from_board.translation() = Eigen::Vector3d(0.1, -0.2, 0.8);
  std::vector<Vec3f> points;
  std::vector<Rgb> colors;
  PerceptionResult& r = f.result;
  r.status = PerceptionStatus::kOk;
  r.detector = "wild";
  const int cols = static_cast<int>(std::lround(2 * kGarmentX / kPixel));  // 60
  const int rows = static_cast<int>(std::lround(2 * kGarmentY / kPixel));  // 40
  r.grid.board_from_scan = scan_from_board.inverse();
  r.grid.origin_x = -kGarmentX;
  r.grid.origin_y = kGarmentY;
  r.grid.pixel_size = kPixel;
  r.grid.cols = cols;
  r.grid.rows = rows;
  r.descriptor_image = cv::Mat(rows, cols, CV_32F, cv::Scalar(std::nanf("")));
  r.mask = cv::Mat::zeros(rows, cols, CV_8U);
  std::vector<std::uint8_t> truth;
  for (int i = 0; i < 120; ++i) {
    for (int j = 0; j < 80; ++j) {
      const double x = -0.3 + (i + 0.5) * kPixel, y = -0.2 + (j + 0.5) * kPixel;
      const bool garment = std::abs(x) < kGarmentX && std::abs(y) < kGarmentY;
      const double z = garment ? 0.004 + Ridge(y) : 0.0;
      const auto index = static_cast<std::uint32_t>(points.size());
      points.push_back((scan_from_board * Eigen::Vector3d(x, y, z)).cast<float>());
      colors.push_back(garment ? kRed : Rgb{170, 180, 195});
      truth.push_back(garment && Truth(x, y) ? 1 : 0);
      if (z < 0.01) r.plane_inliers.push_back(index);
      if (!garment) continue;
      r.garment.push_back(index);
      r.garment_board.push_back(Vec3f(x, y, z));
      r.descriptor.push_back(static_cast<float>(Descriptor(y)));
      const int col = static_cast<int>(std::floor((x + kGarmentX) / kPixel));
      const int row = static_cast<int>(std::floor((kGarmentY - y) / kPixel));
      r.garment_pixel.push_back(row * cols + col);
      r.garment_wrinkle.push_back(Detected(y) ? 1 : 0);
      r.descriptor_image.at<float>(row, col) = static_cast<float>(Descriptor(y));
      r.mask.at<std::uint8_t>(row, col) = 255;
    }
  }
  double lo, hi;
  cv::minMaxLoc(r.descriptor_image, &lo, &hi, nullptr, nullptr, r.mask);
  r.normalized_image = (r.descriptor_image - lo) / (hi - lo);
  r.inner_mask = cv::Mat::zeros(rows, cols, CV_8U);
  r.inner_mask(cv::Rect(8, 8, cols - 16, rows - 16)).setTo(255);
  r.wrinkle_region = cv::Mat::zeros(rows, cols, CV_8U);
  r.wrinkle_region(cv::Rect(8, 14, cols - 16, 12)).setTo(255);  // rows 14..25: |y| < 0.03
  r.skeleton = cv::Mat::zeros(rows, cols, CV_8U);
  r.skeleton(cv::Rect(10, 20, 40, 1)).setTo(255);
  for (int c = 10; c < 50; ++c) r.path_pixels.emplace_back(c, 20);
  r.contour = {{8, 8}, {cols - 9, 8}, {cols - 9, rows - 9}, {8, rows - 9}};
  r.wrinkleness = 0.3;
  f.scan = MakeScan(std::move(points), std::move(colors));
  f.truth = std::move(truth);
  return f;
}

const Fixture& Scene() {
  static const Fixture fixture = MakeScene();
  return fixture;
}

FigureOptions Small() {
  FigureOptions o;
  o.width = 320;
  o.height = 240;
  return o;
}

LineChart SampleLines() {
  return WrinklenessChart({{0.30, 0.18, 0.07, 0.0}, {0.25, 0.20, 0.09, 0.04, 0.0}});
}

BarChart SampleBars() {
  BarChart chart;
  chart.title = "Mean JSI per descriptor";
  chart.x_label = "descriptor";
  chart.y_label = "JSI";
  chart.categories = {"WiLD", "RSD", "curvature"};
  chart.series = {{"JSI", {0.62, 0.41, 0.35}}};
  return chart;
}

cv::Mat Render(const std::string& name, const FigureOptions& options) {
  const Fixture& f = Scene();
  if (name == "wrinkleness") return RenderLineChart(SampleLines(), options);
  if (name == "bars") return RenderBarChart(SampleBars(), options);
  return RenderScanFigure(name, f.scan, f.result, &f.truth, options);
}

const std::vector<std::string> kAllFigures = {"scene",  "plane",  "garment",     "wild3d",
                                              "wild2d", "labels", "wrinkleness", "bars"};

int CountWhere(const cv::Mat& image, const std::function<bool(const cv::Vec3b&)>& pred) {
  int n = 0;
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c) n += pred(image.at<cv::Vec3b>(r, c)) ? 1 : 0;
  return n;
}

bool Near(const cv::Vec3b& bgr, const Rgb& rgb, int tolerance) {
  return std::abs(bgr[2] - rgb[0]) <= tolerance && std::abs(bgr[1] - rgb[1]) <= tolerance &&
         std::abs(bgr[0] - rgb[2]) <= tolerance;
}

// The top view's documented framing (figures.h, scene3d.cc): the data viewport spans
// x in [0.02, 0.98] (0.84 with a colour bar) and y in [0.02, 0.91] of the image, centred on
// the framed box, which fills 1/1.08 of it. Returns the figure pixel of board (x, y).
cv::Point2d TopViewPixel(double x, double y, const FigureOptions& o, bool color_bar) {
  const double vx0 = 0.02, vx1 = color_bar ? 0.84 : 0.98, vy0 = 0.02, vy1 = 0.91;
  const double view_w = (vx1 - vx0) * o.width, view_h = (vy1 - vy0) * o.height;
  const double half_h = 1.08 * std::max(kGarmentY, kGarmentX / (view_w / view_h));
  const double ppm = view_h / (2 * half_h);
  const double cx = 0.5 * (vx0 + vx1) * o.width, cy_up = 0.5 * (vy0 + vy1) * o.height;
  // The framed box is the garment, centred on the board origin (x 0.0025 off: point centres).
  return {cx + x * ppm, o.height - (cy_up + (y - 0.0) * ppm)};
}

TEST(RenderOptions, DefaultsAreValidAndPaperSized) {
  FigureOptions o;
  EXPECT_NO_THROW(o.Check());
  EXPECT_EQ(o.width, 1280);
  EXPECT_EQ(o.height, 960);
}

TEST(RenderOptions, InvalidSizeNamesFieldAndBound) {
  FigureOptions o;
  o.width = 10;
  try {
    o.Check();
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("FigureOptions.width = 10"), std::string::npos) << e.what();
  }
  o = FigureOptions();
  o.value_min = 1.0;
  o.value_max = 0.5;
  EXPECT_THROW(o.Check(), Error);
}

TEST(RenderFigures, DisplayIsUnset) {
  const char* display = std::getenv("DISPLAY");
  EXPECT_TRUE(display == nullptr || display[0] == '\0') << "DISPLAY=" << display;
}

// Every figure renders headless at the requested size and is not blank.
// The default size is used here; the images are left in the temp directory for a look.
TEST(RenderFigures, EveryFigureRendersAtTheRequestedSize) {
  const fs::path out_dir = fs::temp_directory_path() / "ironkit_render_test";
  fs::create_directories(out_dir);
  for (const FigureOptions& o : {FigureOptions(), [] { FigureOptions w; w.width = 400; w.height = 200; return w; }()}) {
  for (const std::string& name : kAllFigures) {
    SCOPED_TRACE(name + " " + std::to_string(o.width));
    const cv::Mat image = Render(name, o);
    ASSERT_EQ(image.type(), CV_8UC3);
    EXPECT_EQ(image.cols, o.width);
    EXPECT_EQ(image.rows, o.height);
    if (o.width == 1280) WriteFigure((out_dir / ("full_" + name + ".png")).string(), image);
    const int ink = CountWhere(image, [](const cv::Vec3b& p) { return p[0] + p[1] + p[2] < 600; });
    EXPECT_GT(ink, o.width * o.height / 100) << "figure is (almost) blank";
  }
  }
}

// Golden images (tests/golden/render_<name>.png, 320x240). A changed camera, colour map or
// layout moves many pixels; anti-aliasing differences between Mesa builds move few.
// Regenerate with IRONKIT_UPDATE_GOLDEN=1 after an intended change (and look at them).
TEST(RenderFigures, MatchGoldenImages) {
  const fs::path golden_dir = fs::path(IRONKIT_SOURCE_DIR) / "tests" / "golden";
  const fs::path out_dir = fs::temp_directory_path() / "ironkit_render_test";
  fs::create_directories(out_dir);
  const bool update = std::getenv("IRONKIT_UPDATE_GOLDEN") != nullptr;
  for (const std::string& name : kAllFigures) {
    SCOPED_TRACE(name);
    const fs::path golden = golden_dir / ("render_" + name + ".png");
    const fs::path actual = out_dir / ("render_" + name + ".png");
    WriteFigure(actual.string(), Render(name, Small()));
    if (update) {
      fs::copy_file(actual, golden, fs::copy_options::overwrite_existing);
      continue;
    }
    ASSERT_TRUE(fs::exists(golden)) << golden;
    const ImageDifference d = CompareImageFiles(actual.string(), golden.string(), 0.1);
    EXPECT_LE(d.pixels_over, d.pixels / 200) << "pixels off by > 0.1: " << d.pixels_over
                                            << " of " << d.pixels << "; see " << actual;
    EXPECT_LT(d.mean_error, 0.01) << actual;
  }
}

TEST(RenderFigures, GoldenComparisonDetectsAChangedCamera) {
  const fs::path out_dir = fs::temp_directory_path() / "ironkit_render_test";
  fs::create_directories(out_dir);
  FigureOptions top = Small();
  top.view = View::kTop;
  FigureOptions oblique = Small();
  oblique.view = View::kOblique;
  const std::string a = (out_dir / "camera_top.png").string();
  const std::string b = (out_dir / "camera_oblique.png").string();
  WriteFigure(a, RenderGarment(Scene().scan, Scene().result, top));
  WriteFigure(b, RenderGarment(Scene().scan, Scene().result, oblique));
  const ImageDifference d = CompareImageFiles(a, b, 0.1);
  EXPECT_GT(d.pixels_over, d.pixels / 200);
}

// Top view: the red garment is a 0.30 x 0.20 m rectangle, long side horizontal, at the
// place and scale the framing rule gives.
TEST(RenderFigures, TopViewIsAlignedWithTheBoard) {
  FigureOptions o = Small();
  o.view = View::kTop;
  o.point_size_px = 2;
  const cv::Mat image = RenderGarment(Scene().scan, Scene().result, o);
  cv::Mat red;
  cv::inRange(image, cv::Scalar(0, 0, 150), cv::Scalar(80, 80, 255), red);
  const cv::Rect box = cv::boundingRect(red);
  const cv::Point2d tl = TopViewPixel(-kGarmentX, kGarmentY, o, false);
  const cv::Point2d br = TopViewPixel(kGarmentX, -kGarmentY, o, false);
  EXPECT_NEAR(box.x, tl.x, 3.0);
  EXPECT_NEAR(box.y, tl.y, 3.0);
  EXPECT_NEAR(box.x + box.width, br.x, 3.0);
  EXPECT_NEAR(box.y + box.height, br.y, 3.0);
  EXPECT_NEAR(static_cast<double>(box.width) / box.height, 1.5, 0.08);
}

// wild3d: the ridge (lowest WiLD) is viridis' dark end, the flat cloth its yellow end.
TEST(RenderFigures, Wild3dUsesViridis) {
  const FigureOptions o = Small();
  const cv::Mat image = RenderWild3d(Scene().scan, Scene().result, o);
  const cv::Point2d ridge = TopViewPixel(0.0, 0.0, o, true);
  const cv::Point2d flat = TopViewPixel(0.0, 0.08, o, true);
  const cv::Vec3b at_ridge = image.at<cv::Vec3b>(cvRound(ridge.y), cvRound(ridge.x));
  const cv::Vec3b at_flat = image.at<cv::Vec3b>(cvRound(flat.y), cvRound(flat.x));
  EXPECT_TRUE(Near(at_ridge, {68, 1, 84}, 30)) << at_ridge;    // viridis(0)
  EXPECT_TRUE(Near(at_flat, {253, 231, 37}, 30)) << at_flat;   // viridis(1)
}

// labels: TP, FP and FN points where the synthetic truth/detection put them.
TEST(RenderFigures, LabelsShowThreeClassesWhereExpected) {
  const FigureOptions o = Small();
  const cv::Mat image = RenderLabels(Scene().scan, Scene().result, Scene().truth, o);
  auto at = [&](double x, double y) {
    const cv::Point2d p = TopViewPixel(x, y, o, false);
    return image.at<cv::Vec3b>(cvRound(p.y), cvRound(p.x));
  };
  EXPECT_TRUE(Near(at(0.0, 0.0), {0, 158, 115}, 20)) << at(0.0, 0.0);       // TP
  EXPECT_TRUE(Near(at(-0.08, 0.025), {213, 94, 0}, 20)) << at(-0.08, 0.025);  // FP
  EXPECT_TRUE(Near(at(0.10, 0.038), {0, 114, 178}, 20)) << at(0.10, 0.038);   // FN
  EXPECT_TRUE(Near(at(0.0, 0.08), {200, 200, 200}, 20)) << at(0.0, 0.08);     // garment, TN
}

TEST(RenderFigures, LabelsRejectAWrongLength) {
  const std::vector<std::uint8_t> short_truth(10, 0);
  try {
    RenderLabels(Scene().scan, Scene().result, short_truth, Small());
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("10 ground-truth labels for 9600"), std::string::npos)
        << e.what();
  }
}

bool IsBlue(const cv::Vec3b& p) { return p[0] > 200 && p[1] < 60 && p[2] < 60; }
bool IsGreen(const cv::Vec3b& p) { return p[1] > 150 && p[0] < 60 && p[2] < 60; }

cv::Point2d Centroid(const cv::Mat& image, bool (*pred)(const cv::Vec3b&), int* count) {
  double sx = 0, sy = 0;
  *count = 0;
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c)
      if (pred(image.at<cv::Vec3b>(r, c))) sx += c, sy += r, ++*count;
  return *count ? cv::Point2d(sx / *count, sy / *count) : cv::Point2d(-1, -1);
}

// wild2d: the start marker (blue) sits on the path's first pixel and the end marker (green)
// on its last, in the third panel; nothing else in the figure is blue or green.
TEST(RenderFigures, PathMarkersLandOnTheirPixels) {
  for (const FigureOptions& o : {FigureOptions(), Small()}) {
    SCOPED_TRACE(std::to_string(o.width) + "x" + std::to_string(o.height));
    const PerceptionResult& r = Scene().result;
    const cv::Mat image = RenderWild2d(r, o);
    const cv::Point2d start = Wild2dFigurePixel(r.grid, 2, r.path_pixels.front().x(),
                                                r.path_pixels.front().y(), o);
    const cv::Point2d end = Wild2dFigurePixel(r.grid, 2, r.path_pixels.back().x(),
                                              r.path_pixels.back().y(), o);
    // Third panel, start left of end on the path's row (col 10 -> 49, row 20).
    EXPECT_GT(start.y, 2.0 * o.height / 3.0 - 0.1 * o.height);
    EXPECT_LT(start.x, end.x);
    EXPECT_TRUE(IsBlue(image.at<cv::Vec3b>(cvRound(start.y), cvRound(start.x))))
        << image.at<cv::Vec3b>(cvRound(start.y), cvRound(start.x));
    EXPECT_TRUE(IsGreen(image.at<cv::Vec3b>(cvRound(end.y), cvRound(end.x))))
        << image.at<cv::Vec3b>(cvRound(end.y), cvRound(end.x));
    int blue = 0, green = 0;
    const cv::Point2d blue_c = Centroid(image, IsBlue, &blue);
    const cv::Point2d green_c = Centroid(image, IsGreen, &green);
    EXPECT_GT(blue, 10);
    EXPECT_GT(green, 10);
    EXPECT_NEAR(blue_c.x, start.x, 1.0);
    EXPECT_NEAR(blue_c.y, start.y, 1.0);
    EXPECT_NEAR(green_c.x, end.x, 1.0);
    EXPECT_NEAR(green_c.y, end.y, 1.0);
  }
}

TEST(RenderFigures, Wild2dWithoutImageSaysWhy) {
  PerceptionResult empty;
  empty.status = PerceptionStatus::kNoGarment;
  const cv::Mat image = RenderWild2d(empty, Small());
  EXPECT_EQ(image.cols, 320);
  const int ink = CountWhere(image, [](const cv::Vec3b& p) { return p[0] + p[1] + p[2] < 300; });
  EXPECT_GT(ink, 50);  // the title and the status text
}

TEST(RenderCharts, RejectMismatchedData) {
  LineChart line = SampleLines();
  line.series[0].y.pop_back();
  EXPECT_THROW(RenderLineChart(line, Small()), Error);
  EXPECT_THROW(RenderLineChart(LineChart(), Small()), Error);
  BarChart bars = SampleBars();
  bars.series[0].values.push_back(1.0);
  EXPECT_THROW(RenderBarChart(bars, Small()), Error);
}

TEST(RenderCharts, WrinklenessChartHasOneLinePerTrial) {
  const LineChart chart = WrinklenessChart({{0.3, 0.1}, {0.2, 0.1, 0.0}});
  ASSERT_EQ(chart.series.size(), 2u);
  EXPECT_EQ(chart.series[1].name, "trial 2");
  EXPECT_EQ(chart.series[1].x, (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(chart.series[1].y, (std::vector<double>{0.2, 0.1, 0.0}));
}

TEST(RenderFiles, WriteScanFiguresWritesEachFigure) {
  const fs::path dir = fs::temp_directory_path() / "ironkit_render_files";
  fs::create_directories(dir);
  const auto files = WriteScanFigures(Scene().scan, Scene().result, nullptr, dir.string(), "s1_",
                                      Small(), {"wild2d", "scene"});
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].first, "wild2d");
  EXPECT_TRUE(fs::exists(files[0].second));
  EXPECT_TRUE(fs::exists(dir / "s1_scene.png"));
  EXPECT_THROW(WriteScanFigures(Scene().scan, Scene().result, nullptr, dir.string(), "", Small(),
                                {"labels"}),
               Error);
  EXPECT_THROW(WriteFigure("/nonexistent-dir/x.png", cv::Mat(8, 8, CV_8UC3)), FileError);
}

}  // namespace
}  // namespace ironkit::render
