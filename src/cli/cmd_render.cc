// ironkit render: one figure, off-screen (VTK on OSMesa; no X display, no Xvfb).
#include <CLI/CLI.hpp>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/perceive_output.h"
#include "cli/scan_input.h"
#include "core/check.h"
#include "core/log.h"
#include "core/threads.h"
#include "core/timer.h"
#include "eval/dataset.h"
#include "io/scan_io.h"
#include "perception/detectors.h"
#include "perception/options_json.h"
#include "perception/pipeline.h"
#include "render/figures.h"

namespace ironkit::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// -o is checked before anything is rendered: a wrong extension or a missing folder used to
// fail only at the write, after the renderer had loaded and drawn (~350 MB, 1.5 s).
void CheckImageOutput(const std::string& output) {
  std::string ext = fs::path(output).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg" && ext != ".tif" && ext != ".tiff" && ext != ".exr" &&
      ext != ".bmp")
    throw FileError(output, "the image format follows the extension: png, jpg, tif or exr (got '" + ext + "')");
  const fs::path dir = fs::path(output).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec))
    throw FileError(output, "cannot write: " + dir.string() + " is not an existing folder");
}

json ReadJson(const std::string& file) {
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw FileError(file, "is a directory, not a JSON file");
  std::ifstream in(file);
  if (!in) throw FileError(file, "cannot open (missing or unreadable)");
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw FileError(file, "malformed JSON");
  return j;
}

template <typename T>
T Get(const json& j, const char* key, const std::string& file, T fallback) {
  if (!j.contains(key)) return fallback;
  try {
    return j.at(key).get<T>();
  } catch (const json::exception&) {
    throw FileError(file, std::string("key '") + key + "' has the wrong type");
  }
}

// The chart's data is checked here, with the file's name, before the renderer is opened.
template <typename Chart>
void CheckChartData(const Chart& chart, const std::string& file) {
  try {
    render::CheckChart(chart);
  } catch (const Error& e) {
    throw FileError(file, e.what());
  }
}

render::LineChart ReadLineChart(const std::string& file) {
  const json j = ReadJson(file);
  render::LineChart chart;
  if (j.contains("trials")) {
    chart = render::WrinklenessChart(Get<std::vector<std::vector<double>>>(j, "trials", file, {}));
  } else {
    if (!j.contains("series") || !j["series"].is_array())
      throw FileError(file, "expected \"trials\" or \"series\" (see ironkit render --help)");
    for (const json& s : j["series"]) {
      render::Series series;
      series.name = Get<std::string>(s, "name", file, "");
      series.y = Get<std::vector<double>>(s, "y", file, {});
      series.x = Get<std::vector<double>>(s, "x", file, {});
      if (series.x.empty())
        for (std::size_t i = 0; i < series.y.size(); ++i) series.x.push_back(static_cast<double>(i));
      chart.series.push_back(std::move(series));
    }
  }
  chart.title = Get<std::string>(j, "title", file, chart.title);
  chart.x_label = Get<std::string>(j, "x_label", file, chart.x_label);
  chart.y_label = Get<std::string>(j, "y_label", file, chart.y_label);
  CheckChartData(chart, file);
  return chart;
}

render::BarChart ReadBarChart(const std::string& file) {
  const json j = ReadJson(file);
  render::BarChart chart;
  chart.title = Get<std::string>(j, "title", file, "");
  chart.x_label = Get<std::string>(j, "x_label", file, "");
  chart.y_label = Get<std::string>(j, "y_label", file, "");
  chart.categories = Get<std::vector<std::string>>(j, "categories", file, {});
  if (!j.contains("series") || !j["series"].is_array())
    throw FileError(file, "expected \"categories\" and \"series\" (see ironkit render --help)");
  for (const json& s : j["series"])
    chart.series.push_back({Get<std::string>(s, "name", file, ""),
                            Get<std::vector<double>>(s, "values", file, {})});
  CheckChartData(chart, file);
  return chart;
}

void ParseSize(const std::string& text, render::FigureOptions* options) {
  // Strict: digits 'x' digits, each side in [64, 16384] as FigureOptions::Check (no wrap-around,
  // no trailing junk).
  const std::size_t x = text.find_first_of("xX");
  const auto side = [](const std::string& s, int* out) {
    if (s.empty() || s.size() > 5 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    *out = std::stoi(s);
    return *out >= 64 && *out <= 16384;
  };
  int w = 0, h = 0;
  if (x == std::string::npos || !side(text.substr(0, x), &w) || !side(text.substr(x + 1), &h))
    throw Error("--size expects WxH with each side 64 to 16384 pixels, e.g. 1280x960, got '" + text + "'");
  options->width = w;
  options->height = h;
}

}  // namespace

int RunRender(int argc, char** argv) {
  CLI::App app{
      "Render one figure off-screen (VTK on an OSMesa context: no X display, no Xvfb).\n"
      "INPUT is a scan (.ply/.pcd; the perception runs on it with the flags below), a directory\n"
      "written by `ironkit perceive` (its result.json names the input scan and the options: the\n"
      "perception is re-run with them, deterministically), or, for the charts, a JSON file:\n"
      "  wrinkleness: {\"trials\": [[w0, w1, ...], ...]} (paper Fig. 5) or\n"
      "               {\"title\", \"x_label\", \"y_label\", \"series\": [{\"name\", \"x\", \"y\"}]}\n"
      "  bars:        {\"title\", \"x_label\", \"y_label\", \"categories\": [...],\n"
      "                \"series\": [{\"name\", \"values\": [...]}]} (e.g. JSI or time per descriptor)\n"
      "Figures: scene (coloured scan, Fig. 2a), plane (board-plane inliers, 2b), garment (2c),\n"
      "wild3d (garment coloured by the descriptor), wild2d (Fig. 3: region, skeleton, path with\n"
      "start blue / end green), labels (TP/FP/FN vs ground truth from NAME.labels.txt,\n"
      "NAME.labels.png or the vertex property 'label'), wrinkleness, bars.\n"
      "The format follows the extension of -o (png, jpg, tif, exr). Exit: 0 ok, 1 error, 2 usage.",
      "ironkit render"};
  std::string input, figure, output, size = "1280x960", view = "auto", title, range, detector, config,
                                      up, label_field = "label";
  std::vector<std::string> settings;
  double point_size = 0.0;
  int threads = 0;
  bool quiet = false, progress = false;
  DepthFrameOptions frame;
  app.add_option("INPUT", input, "scan file, perceive output directory, or chart JSON")->required();
  AddFrameOptions(app, frame);
  app.add_option("--figure", figure,
                 "scene, plane, garment, wild3d, wild2d, labels, wrinkleness, bars")
      ->required();
  app.add_option("-o,--output", output, "image file to write (png, jpg, tif, exr)")->required();
  app.add_option("--size", size, "image size WxH in pixels (default 1280x960)");
  app.add_option("--view", view, "camera of 3D figures: auto (the figure's own), top (board-aligned), oblique")
      ->check(CLI::IsMember({"auto", "top", "oblique"}));
  app.add_option("--title", title, "figure title (default: the figure's own)");
  app.add_option("--point-size", point_size, "point size in pixels (default 0 = from the point density)");
  app.add_option("--range", range, "colour range LO,HI of wild3d/wild2d (default: the data's)");
  app.add_option("--detector", detector, "wrinkle detector when INPUT is a scan (default height; wild = the paper's)");
  app.add_option("--config", config, "perception options JSON when INPUT is a scan");
  app.add_option("--set", settings, "override one perception option, e.g. --set region.lower_threshold=0.3");
  app.add_option("--up", up, std::string("when INPUT is a scan: ") + kUpOptionHelp);
  app.add_option("--label-field", label_field, "vertex property with ground-truth labels (default label)");
  app.add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force progress lines on stderr even when not a terminal");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress, &threads); rc >= 0) return rc;

  // Everything below up to the first Render* call is checked without the renderer module
  // (render/figure_options.cc): a bad option used to load it first (~240 MB, 1.1 s).
  const bool chart = figure == "wrinkleness" || figure == "bars";
  if (!chart && !render::IsScanFigure(figure)) {
    std::fprintf(stderr,
                 "ironkit render: unknown figure '%s' (scene, plane, garment, wild3d, wild2d, labels, "
                 "wrinkleness, bars)\n",
                 figure.c_str());
    return 2;
  }
  CheckImageOutput(output);
  render::FigureOptions options;
  ParseSize(size, &options);
  options.view = view == "top" ? render::View::kTop
                 : view == "oblique" ? render::View::kOblique : render::View::kAuto;
  options.title = title;
  options.point_size_px = point_size;
  if (!range.empty()) {
    const std::size_t comma = range.find(',');
    if (comma == std::string::npos || !ParseFiniteNumber(range.substr(0, comma), &options.value_min) ||
        !ParseFiniteNumber(range.substr(comma + 1), &options.value_max))
      throw Error("--range expects LO,HI (two finite numbers), e.g. 0,1, got '" + range + "'");
    if (!(options.value_min < options.value_max))
      throw Error("--range expects LO < HI, got '" + range + "'");
  }
  IRONKIT_CHECK(point_size >= 0.0 && point_size <= 64.0, "--point-size must be in [0, 64] (0 = from the point density), got ",
                point_size);
  options.Check();

  Timer timer;
  cv::Mat image;
  if (chart) {
    image = figure == "bars" ? render::RenderBarChart(ReadBarChart(input), options)
                             : render::RenderLineChart(ReadLineChart(input), options);
  } else {
    std::string scan_path = input;
    PerceptionOptions perception;
    if (fs::is_directory(input)) {
      const std::string result_file = (fs::path(input) / "result.json").string();
      const json j = ReadJson(result_file);
      scan_path = Get<std::string>(j, "input", result_file, "");
      // A relative input (result.json of an older run) is relative to where perceive ran:
      // try the current folder, then the perceive folder and its parent.
      if (!scan_path.empty() && fs::path(scan_path).is_relative() && !fs::exists(scan_path)) {
        for (const fs::path& base : {fs::path(input), fs::path(input).parent_path()}) {
          if (fs::exists(base / scan_path)) {
            scan_path = (base / scan_path).string();
            break;
          }
        }
      }
      if (scan_path.empty() || !fs::exists(scan_path))
        throw FileError(result_file, "its input scan '" + scan_path + "' does not exist");
      const std::string name = Get<std::string>(j, "detector", result_file, kCommandLineDefaultDetector);
      try {
        perception = FromJson(j.contains("options") ? j["options"] : json::object(), DefaultOptionsFor(name));
      } catch (const Error& e) {
        throw FileError(result_file, e.what());
      }
      if (threads > 0) perception.threads = threads;
      if (frame.intrinsics.empty()) frame = FrameFromResultJson(j, result_file);
    } else {
      if (UpComesFromDataset(up, config, settings)) {
        up = UpArgumentFrom(eval::ReadDataset(scan_path).scans.front(), "render");
      }
      perception = LoadPerceptionOptions(detector, config, settings, "", up, threads);
    }
    const Scan scan = ReadScanInput(scan_path, frame);
    log::Progress("[render] load " + std::to_string(timer.Seconds()) + " s (" + std::to_string(scan.size()) +
                  " points)");
    Timer perceive_timer;
    const PerceptionResult result = RunPerception(scan, perception);
    log::Progress("[render] perception " + std::to_string(perceive_timer.Seconds()) + " s: " +
                  result.BriefReport());
    std::vector<std::uint8_t> truth;
    if (figure == "labels") {
      eval::DatasetScan entry;
      entry.name = ScanName(scan_path);
      entry.path = scan_path;
      eval::LabelOptions label_options;
      label_options.field = label_field;
      const eval::Labels labels = eval::LoadLabels(scan, entry, label_options);
      if (labels.status != eval::LabelStatus::kOk)
        throw FileError(scan_path, "no usable ground-truth labels for figure 'labels' (" +
                                       std::string(eval::ToString(labels.status)) +
                                       (labels.message.empty() ? "" : ": " + labels.message) + ")");
      truth = labels.per_vertex;
    }
    Timer render_timer;
    image = render::RenderScanFigure(figure, scan, result, figure == "labels" ? &truth : nullptr, options);
    log::Progress("[render] " + figure + " " + std::to_string(render_timer.Seconds()) + " s");
  }
  render::WriteFigure(output, image);
  if (!quiet)
    std::printf("%s: %s %dx%d (%.2f s)\n", output.c_str(), figure.c_str(), image.cols, image.rows,
                timer.Seconds());
  return 0;
}

}  // namespace ironkit::cli
