#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <sstream>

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
#ifdef IRONKIT_HAVE_RENDER
#include "render/figures.h"
#endif

namespace ironkit::cli {

int RunPerceive(int argc, char** argv) {
  CLI::App app{
      "Run the paper's perception (Estevez et al. 2017, II-A) on a stored scan and write the ironing path.\n"
      "Stages: board-plane RANSAC -> k-means garment segmentation -> Euclidean cleanup -> normals ->\n"
      "descriptor (WiLD) -> top-view projection -> closing -> thresholds -> Zhang-Suen skeleton -> path.\n"
      "Defaults are the paper's (III-B): RANSAC 0.02, normal radius 0.02, WiLD radius 0.03,\n"
      "thresholds 0.4 < WiLD < 0.95, erosion element 11 (--detector wild). The default detector is\n"
      "'height' (relief above the flat cloth; better than WiLD on every split we measured, see README).\n"
      "Exit: 0 done (status ok or no_wrinkles), 1 error (bad input), 2 usage, 4 no board plane or no\n"
      "garment found (result.json is still written).",
      "ironkit perceive"};
  std::string scan_path, outdir, config, robot, up, detector;
  std::vector<std::string> settings;
  int threads = 0;
  bool quiet = false, progress = false, print_options = false;
  std::string figures;
  DepthFrameOptions frame;
  app.add_option("SCAN", scan_path, "input scan (.ply ascii/binary, .pcd, depth frame NAME.depth.png)")->required();
  AddFrameOptions(app, frame);
  app.add_option("-o,--output", outdir, "output directory (result.json, garment.ply, images, path.csv)")->required();
  app.add_option("--detector", detector, "wrinkle detector (default height; wild = the paper's method): " + [] {
    std::string s;
    for (const auto& n : RegisteredDetectors()) s += (s.empty() ? "" : ", ") + n;
    return s;
  }());
  app.add_option("--config", config, "JSON file of options (as printed by --print-options)");
  app.add_option("--set", settings, "override one option, e.g. --set region.lower_threshold=0.3 (repeatable)");
  app.add_option("--robot-from-scan", robot, "4x4 robot_from_scan transform (JSON array or 16 numbers)");
  app.add_option("--up", up, kUpOptionHelp);
  app.add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("--figures", figures,
                 "also render figures off-screen into OUTDIR/figures (comma list of scene, plane, garment, "
                 "wild3d, wild2d, or 'all')")
      ->expected(0, 1)
      ->default_str("all");
  app.add_flag("--print-options", print_options, "print the options actually used as JSON and exit");
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force progress lines on stderr even when not a terminal");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress, &threads); rc >= 0) return rc;
  const bool up_from_dataset = UpComesFromDataset(up, config, settings);
  if (up_from_dataset) up = UpArgumentFrom(eval::ReadDataset(scan_path).scans.front(), "perceive");
  PerceptionOptions options = LoadPerceptionOptions(detector, config, settings, robot, up, threads);
  if (up_from_dataset && !options.plane.estimate_up) options.plane.up_source = "dataset.json";
  if (print_options) {
    std::printf("%s\n", ToJson(options).dump(2).c_str());
    return 0;
  }
  Timer load_timer;
  const Scan scan = ReadScanInput(scan_path, frame);
  log::Progress("[perceive] load " + std::to_string(load_timer.Seconds()) + " s (" + std::to_string(scan.size()) +
                " points, " + std::to_string(scan.dropped_nonfinite) + " non-finite dropped)");
  const PerceptionResult result = RunPerception(scan, options);
  for (const std::string& w : result.warnings) log::Warning("[perceive] " + scan_path + ": " + w);
  WritePerceptionOutputs(outdir, scan, result, options, FrameJson(scan_path, scan, frame));
  if (app.count("--figures")) {
#ifdef IRONKIT_HAVE_RENDER
    std::vector<std::string> names;
    if (!figures.empty() && figures != "all") {
      std::stringstream ss(figures);
      for (std::string f; std::getline(ss, f, ',');) names.push_back(f);
    } else {
      names = {"scene", "plane", "garment", "wild3d", "wild2d"};
    }
    std::filesystem::create_directories(outdir + "/figures");
    for (const auto& [name, file] :
         render::WriteScanFigures(scan, result, nullptr, outdir + "/figures", "", render::FigureOptions{}, names))
      if (!quiet) std::printf("  figure %s: %s\n", name.c_str(), file.c_str());
#else
    throw Error("--figures needs a build with the render module (VTK + OSMesa)");
#endif
  }
  if (!quiet) std::printf("%s: %s\n", scan_path.c_str(), result.BriefReport().c_str());
  // No board or no garment: nothing to iron, so a caller must not go on as if a path came out.
  // result.json is still written (it says why); a flat garment (no_wrinkles) is a result.
  if (result.status == PerceptionStatus::kNoPlane || result.status == PerceptionStatus::kNoGarment) {
    std::fprintf(stderr, "ironkit perceive: error: %s: %s: %s\n", scan_path.c_str(),
                 ToString(result.status), result.message.c_str());
    return kExitNothingToIron;
  }
  if (!quiet && !result.message.empty()) std::printf("  %s\n", result.message.c_str());
  return 0;
}

}  // namespace ironkit::cli
