// ironkit label: a self-contained labelling page for one scan, and the import of a saved mask
// into per-vertex labels (NAME.labels.txt).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/perceive_output.h"
#include "cli/scan_input.h"
#include "core/text.h"
#include "core/check.h"
#include "eval/dataset.h"
#include "eval/label_page.h"
#include "io/image_io.h"
#include "perception/pipeline.h"
#include "perception/result_json.h"

namespace ironkit::cli {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

using eval::ReadJsonFile;

std::string StripSuffix(const std::string& s, const std::string& suffix) {
  return s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0
             ? s.substr(0, s.size() - suffix.size())
             : s;
}

// The NAME.result.json a mask belongs to: DIR/NAME.result.json for NAME.labels.png, else the
// only *.result.json in DIR (a browser may save "NAME.labels (1).png"), else DIR itself when
// it is a JSON file.
std::string GridFileFor(const std::string& mask, const std::string& dir_or_file) {
  if (!fs::is_directory(dir_or_file)) return dir_or_file;
  const std::string name = StripSuffix(fs::path(mask).filename().string(), ".labels.png");
  const fs::path direct = fs::path(dir_or_file) / (name + ".result.json");
  if (fs::exists(direct)) return direct.string();
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(dir_or_file))
    if (e.is_regular_file() && e.path().filename().string().size() > 12 &&
        StripSuffix(e.path().filename().string(), ".result.json") != e.path().filename().string())
      found.push_back(e.path());
  if (found.size() == 1) return found.front().string();
  throw FileError(dir_or_file, "no " + direct.filename().string() +
                                   (found.empty() ? " (and no other *.result.json)" : " (and several *.result.json)") +
                                   ": give the label folder written by `ironkit label` or its NAME.result.json");
}

// The scan a result.json / grid file was made from: its "input" (a string, written with
// EscapeInvalidUtf8: when the name as written does not exist, the \xHH escapes are turned back
// into bytes). @throws FileError naming `file`.
std::string InputScanOf(const json& j, const std::string& file) {
  if (!j.is_object()) throw FileError(file, "not a JSON object (a result.json or label grid file)");
  if (!j.contains("input") || !j["input"].is_string())
    throw FileError(file, "\"input\" must be the path of the scan (a string), got " +
                              (j.contains("input") ? j["input"].dump() : std::string("nothing")));
  const std::string written = j["input"].get<std::string>();
  std::error_code ec;
  if (!written.empty() && fs::exists(written, ec)) return written;
  std::string bytes;
  for (std::size_t i = 0; i < written.size(); ++i) {
    unsigned int b = 0;
    if (written[i] == '\\' && i + 3 < written.size() && written[i + 1] == 'x' &&
        std::sscanf(written.substr(i + 2, 2).c_str(), "%2x", &b) == 1 && std::isxdigit(static_cast<unsigned char>(written[i + 2])) &&
        std::isxdigit(static_cast<unsigned char>(written[i + 3]))) {
      bytes += static_cast<char>(b);
      i += 3;
    } else {
      bytes += written[i];
    }
  }
  if (written.empty() || !fs::exists(bytes, ec))
    throw FileError(file, "its input scan '" + written + "' does not exist");
  return bytes;
}

int Import(const std::string& mask, const std::string& input, const std::string& output) {
  const std::string grid_file = GridFileFor(mask, input);
  const json j = ReadJsonFile(grid_file);
  const std::string scan_path = InputScanOf(j, grid_file);
  const Scan scan = ReadScanInput(scan_path, FrameFromResultJson(j, grid_file));
  const eval::Labels labels = eval::LabelsFromMask(scan, mask, grid_file, eval::LabelOptions{});
  if (labels.status != eval::LabelStatus::kOk) throw Error(labels.message);
  std::string out = output;
  if (out.empty()) out = (fs::path(scan_path).parent_path() / (ScanName(scan_path) + ".labels.txt")).string();
  else if (fs::is_directory(out)) out = (fs::path(out) / (ScanName(scan_path) + ".labels.txt")).string();
  std::ofstream f(out);
  if (!f) throw FileError(out, "cannot open for writing");
  f << "# ironkit label --import " << fs::path(mask).filename().string() << ": one label per input vertex of "
    << scan_path << " (1 = wrinkle)\n";
  // How the mask was started (blind or from a detection), as the page recorded it; eval reports it.
  const std::string start = eval::PngText(mask, "ironkit:label-start");
  f << "# label-start: " << (start.empty() ? "unknown (the mask carries no ironkit:label-start text)" : start) << "\n";
  for (const std::uint8_t v : labels.per_vertex) f << static_cast<int>(v) << "\n";
  if (!f) throw FileError(out, "write failed");
  std::printf("%s: %zu of %zu vertices labelled (from %s over the grid of %s)\n", out.c_str(), labels.count(),
              labels.per_vertex.size(), mask.c_str(), grid_file.c_str());
  return 0;
}

}  // namespace

int RunLabel(int argc, char** argv) {
  CLI::App app{
      "Write a labelling page for a scan: the top view of the garment in the board frame (the grid of\n"
      "eval's PNG-mask labels, recorded in DIR/NAME.result.json) and DIR/label.html, a self-contained page\n"
      "(no server, no network) to paint and erase the wrinkles and save NAME.labels.png. Blind by default:\n"
      "the mask starts EMPTY and the current detection is an overlay, off at start, that the labeller may\n"
      "switch on (--start-from-detection starts from the detection instead); the saved PNG records which\n"
      "(text \"ironkit:label-start\"), and eval reports it. Put NAME.labels.png and NAME.result.json beside the scan for\n"
      "`ironkit eval`, or turn the mask into per-vertex labels (NAME.labels.txt beside the scan, which\n"
      "outlive a change of grid) with:\n"
      "  ironkit label --import NAME.labels.png DIR [-o FILE|DIR]\n"
      "INPUT is a scan (the perception runs on it with the flags below) or a `perceive` output folder.\n"
      "Exit: 0 ok, 1 error, 2 usage, 4 no board plane or no garment (nothing to label).",
      "ironkit label"};
  std::string input, outdir, mask, detector, config, up;
  std::vector<std::string> settings;
  DepthFrameOptions frame;
  int threads = 0;
  bool quiet = false, progress = false;
  app.add_option("INPUT", input, "scan, perceive output folder, or (with --import) the label folder")->required();
  app.add_option("-o,--output", outdir, "output folder (with --import: the labels file or folder; default beside the scan)");
  app.add_option("--import", mask, "turn a saved mask NAME.labels.png into per-vertex NAME.labels.txt");
  app.add_option("--detector", detector, "wrinkle detector of the detection overlay (default height)");
  bool start_from_detection = false;
  app.add_flag("--start-from-detection", start_from_detection,
               "start the mask from the detection (anchors the labels to the detector they will judge; "
               "default: an empty mask)");
  app.add_option("--config", config, "perception options JSON when INPUT is a scan");
  app.add_option("--set", settings, "override one perception option (repeatable)");
  app.add_option("--up", up, kUpOptionHelp);
  AddFrameOptions(app, frame);
  app.add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force progress lines on stderr even when not a terminal");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress, &threads); rc >= 0) return rc;
  if (!mask.empty()) return Import(mask, input, outdir);
  if (outdir.empty()) {
    std::fprintf(stderr, "ironkit label: -o DIR is required\n");
    return 2;
  }

  std::string scan_path = input;
  ImageGrid grid;
  cv::Mat detection;
  std::string detector_name;
  json result_json;
  Scan scan;
  if (fs::is_directory(input)) {
    const std::string result_file = (fs::path(input) / "result.json").string();
    result_json = ReadJsonFile(result_file);
    scan_path = InputScanOf(result_json, result_file);
    const std::string status = result_json.value("status", std::string());
    if (status == "no_plane" || status == "no_garment") {
      std::fprintf(stderr, "ironkit label: error: %s: status %s: nothing to label\n", result_file.c_str(), status.c_str());
      return kExitNothingToIron;
    }
    try {
      grid = GridFromJson(result_json.at("grid"));
    } catch (const std::exception& e) {
      throw FileError(result_file, std::string("no usable \"grid\": ") + e.what());
    }
    detector_name = result_json.value("detector", std::string("?"));
    if (frame.intrinsics.empty()) frame = FrameFromResultJson(result_json, result_file);
    scan = ReadScanInput(scan_path, frame);
    const std::string wrinkles = (fs::path(input) / "wrinkles.png").string();
    detection = fs::exists(wrinkles) ? ReadImage(wrinkles) : cv::Mat(grid.rows, grid.cols, CV_8U, cv::Scalar(0));
    if (detection.cols != grid.cols || detection.rows != grid.rows)
      throw FileError(wrinkles, "is " + std::to_string(detection.cols) + "x" + std::to_string(detection.rows) +
                                    " px but the grid of result.json is " + std::to_string(grid.cols) + "x" +
                                    std::to_string(grid.rows));
  } else {
    if (UpComesFromDataset(up, config, settings)) up = UpArgumentFrom(eval::ReadDataset(scan_path).scans.front(), "label");
    PerceptionOptions options = LoadPerceptionOptions(detector, config, settings, "", up, threads);
    scan = ReadScanInput(scan_path, frame);
    const PerceptionResult result = RunPerception(scan, options);
    if (!quiet) std::printf("%s: %s\n", scan_path.c_str(), result.BriefReport().c_str());
    if (result.status == PerceptionStatus::kNoPlane || result.status == PerceptionStatus::kNoGarment) {
      std::fprintf(stderr, "ironkit label: error: %s: %s: %s\n", scan_path.c_str(), ToString(result.status),
                   result.message.c_str());
      return kExitNothingToIron;
    }
    result_json = ToJson(result, scan, options);
    grid = result.grid;
    detector_name = result.detector;
    detection = result.wrinkle_region.empty() ? cv::Mat(grid.rows, grid.cols, CV_8U, cv::Scalar(0))
                                              : result.wrinkle_region.clone();
  }

  const std::string name = ScanName(scan_path);
  fs::create_directories(outdir);
  const auto out = [&](const std::string& file) { return (fs::path(outdir) / file).string(); };
  const eval::TopView top = eval::MakeTopView(scan, grid);
  WriteImage(out(name + ".top.png"), top.color);
  WriteImage(out(name + ".relief.png"), top.relief);
  cv::Mat det = detection > 0;
  WriteImage(out(name + ".detection.png"), det);
  {
    // The grid eval needs beside NAME.labels.png, and how to read the scan again (--import).
    json grid_json = {{"input", EscapeInvalidUtf8(fs::absolute(scan_path).lexically_normal().string())},
                      {"detector", detector_name},
                      {"status", result_json.value("status", std::string())},
                      {"grid", ToJson(grid)}};
    const json frame_json = FrameJson(scan_path, scan, frame);
    if (frame_json.contains("frame")) grid_json["frame"] = frame_json["frame"];
    std::ofstream f(out(name + ".result.json"));
    if (!f) throw FileError(out(name + ".result.json"), "cannot open for writing");
    f << grid_json.dump(2) << "\n";
  }
  eval::LabelPageInput page;
  page.name = name;
  page.scan = scan_path;
  page.top_png = out(name + ".top.png");
  page.relief_png = out(name + ".relief.png");
  page.detection_png = out(name + ".detection.png");
  page.detector = detector_name;
  page.start_from_detection = start_from_detection;
  page.cols = grid.cols;
  page.rows = grid.rows;
  page.pixel_size = grid.pixel_size;
  {
    std::ofstream f(out("label.html"));
    if (!f) throw FileError(out("label.html"), "cannot open for writing");
    f << eval::LabelPageHtml(page);
  }
  if (!quiet) {
    std::printf("  top view %dx%d px of %.1f mm (%d px with cloth, %s), detection %d px (%s), mask starts %s\n", grid.cols, grid.rows,
                grid.pixel_size * 1000, top.filled_pixels, top.from_colors ? "colour" : "relief: no colours",
                cv::countNonZero(det), detector_name.c_str(), start_from_detection ? "from the detection" : "empty (blind)");
    std::printf("  open %s in a browser; save writes %s.labels.png; then put it beside the scan with %s,\n"
                "  or: ironkit label --import %s.labels.png %s\n",
                out("label.html").c_str(), name.c_str(), out(name + ".result.json").c_str(), name.c_str(),
                outdir.c_str());
  }
  return 0;
}

}  // namespace ironkit::cli
