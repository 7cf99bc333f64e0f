// Headless figures of a perception run and of evaluation results (paper Fig. 2, 3, 5 and
// Table I), rendered off-screen with VTK on OSMesa: no X display, no Xvfb.
// FigureOptions::Check, the figure names, CheckChart and WrinklenessChart need no renderer
// (figure_options.cc): the executable checks options with them before opening the module.
// Every Render* function returns a CV_8UC3 BGR image (row 0 at the top) of exactly
// options.width x options.height pixels; WriteFigure writes one through OpenImageIO.
// Inputs are plain data (Scan, PerceptionResult, chart structs); VTK/OSMesa stay inside .cc.
#pragma once

#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/scan.h"
#include "perception/perception_result.h"

namespace ironkit::render {

// Camera of the 3D figures. Both are deterministic functions of the data's bounding box:
// kTop: orthographic, looking down the board's -z axis, board +x to the right and +y up (the
//       same orientation as PerceptionResult's image grid: row 0 = largest y).
// kOblique: perspective from the board's -y side, 50 degrees above the board plane.
enum class View { kAuto, kTop, kOblique };

struct FigureOptions {
  int width = 1280;   // px; CLI --size WxH
  int height = 960;   // px
  // kAuto: each figure's own default (scene, plane, garment: oblique; wild3d, labels: top).
  View view = View::kAuto;
  // Side of a drawn point in pixels; 0 = automatic from the points' density on screen, so
  // surfaces look closed at any image size and scan resolution.
  double point_size_px = 0.0;
  std::string title;  // "" = the figure's own title
  // Colour range of wild3d / wild2d; NaN = the data's range (wild2d: [0,1] of the
  // normalised image when the pipeline produced one).
  double value_min = std::numeric_limits<double>::quiet_NaN();
  double value_max = std::numeric_limits<double>::quiet_NaN();
  void Check() const;
};

// --- 3D figures of one scan (points shown in the board frame of result.grid) ---
// scene: the coloured scan (paper Fig. 2a).
cv::Mat RenderScene(const Scan& scan, const PerceptionResult& result, const FigureOptions& options);
// plane: the board-plane inliers highlighted over the rest of the scan (Fig. 2b).
cv::Mat RenderPlane(const Scan& scan, const PerceptionResult& result, const FigureOptions& options);
// garment: the segmented garment in its colours, the rest faded (Fig. 2c).
cv::Mat RenderGarment(const Scan& scan, const PerceptionResult& result,
                      const FigureOptions& options);
// wild3d: garment points coloured by result.descriptor (viridis, with a colour bar).
cv::Mat RenderWild3d(const Scan& scan, const PerceptionResult& result, const FigureOptions& options);
// labels: detected wrinkle points (result.garment_wrinkle) against ground truth:
// true positive, false positive, false negative in three colours.
// truth_per_vertex: indexed by INPUT vertex (as eval::Labels::per_vertex and
// Scan::vertex_properties), length scan.input_vertex_count; non-zero means "wrinkle".
// @throws Error when the length is wrong.
cv::Mat RenderLabels(const Scan& scan, const PerceptionResult& result,
                     const std::vector<std::uint8_t>& truth_per_vertex, const FigureOptions& options);

// --- 2D figure (paper Fig. 3) ---
// wild2d: three stacked panels of the descriptor image: the selected wrinkle region, its
// skeleton, and the ironing path (start point blue, end point green), with a colour bar.
cv::Mat RenderWild2d(const PerceptionResult& result, const FigureOptions& options);
// Where image-grid pixel (col,row) of result.grid lands in panel `panel` (0..2) of wild2d:
// the figure pixel of the grid pixel's centre. For tests and for annotating figures.
cv::Point2d Wild2dFigurePixel(const ImageGrid& grid, int panel, int col, int row,
                              const FigureOptions& options);
// Colours of the path markers (BGR, as the returned images).
inline const cv::Vec3b kPathStartBgr{255, 0, 0};  // blue
inline const cv::Vec3b kPathEndBgr{0, 200, 0};    // green

// --- Charts (VTK's vtkChartXY on a vtkContextView) ---
struct Series {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;  // same length as x
};
struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;  // one line (with markers) each, legend by name
};
struct BarSeries {
  std::string name;
  std::vector<double> values;  // one per category
};
struct BarChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<std::string> categories;  // x tick labels (e.g. descriptor names)
  std::vector<BarSeries> series;        // grouped bars, legend by name
};
// @throws Error on empty charts or mismatched lengths (CheckChart).
cv::Mat RenderLineChart(const LineChart& chart, const FigureOptions& options);
cv::Mat RenderBarChart(const BarChart& chart, const FigureOptions& options);

// The data checks of RenderLineChart / RenderBarChart: no series (or categories), mismatched
// lengths, non-finite values. @throws Error naming the series.
void CheckChart(const LineChart& chart);
void CheckChart(const BarChart& chart);

// Paper Fig. 5: wrinkleness_per_trial[t][i] = wrinkleness of trial t after i iterations
// (i = 0: before ironing). One line per trial named "trial t+1".
LineChart WrinklenessChart(const std::vector<std::vector<double>>& wrinkleness_per_trial);

// --- Files ---
// Writes through OpenImageIO; the format follows the extension (png, jpg, tif, exr).
// @throws FileError when the file cannot be written.
void WriteFigure(const std::string& path, const cv::Mat& image);

// OpenImageIO's ImageBufAlgo::compare of two image files (values in [0,1]).
struct ImageDifference {
  double mean_error = 0.0;
  double max_error = 0.0;
  long long pixels_over = 0;  // pixels with an error above the threshold
  long long pixels = 0;
};
// @throws FileError when a file cannot be read; Error when the sizes differ.
ImageDifference CompareImageFiles(const std::string& path_a, const std::string& path_b,
                                  double threshold);

// Figure names for --figure: scene, plane, garment, wild3d, wild2d, labels (per scan) and
// wrinkleness, bars (charts).
const std::vector<std::string>& ScanFigureNames();
bool IsScanFigure(const std::string& name);
// @throws Error "unknown figure 'x': expected one of ..." for the first name that is not a
// per-scan figure (or is "labels" when !labels_allowed: a command without ground truth).
void CheckScanFigureNames(const std::vector<std::string>& names, bool labels_allowed = true);
// Renders one per-scan figure by name. truth_per_vertex is needed by "labels" only.
// @throws Error on an unknown name, or "labels" without truth.
cv::Mat RenderScanFigure(const std::string& name, const Scan& scan, const PerceptionResult& result,
                         const std::vector<std::uint8_t>* truth_per_vertex,
                         const FigureOptions& options);

// For reports: renders the per-scan figures `names` (default: all that apply: "labels" only
// when truth is given) into `directory` as <prefix><name>.png and returns (name, path) pairs
// in that order. The directory must exist.
// @throws Error / FileError as above.
std::vector<std::pair<std::string, std::string>> WriteScanFigures(
    const Scan& scan, const PerceptionResult& result, const std::vector<std::uint8_t>* truth_per_vertex,
    const std::string& directory, const std::string& prefix, const FigureOptions& options,
    const std::vector<std::string>& names = {});

}  // namespace ironkit::render
