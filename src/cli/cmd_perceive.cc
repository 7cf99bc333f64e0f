#include <CLI/CLI.hpp>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/perceive_output.h"
#include "cli/scan_input.h"
#include "core/check.h"
#include "core/log.h"
#include "core/text.h"
#include "core/threads.h"
#include "core/timer.h"
#include "eval/dataset.h"
#include "io/depth_frame.h"
#include "io/scan_io.h"
#include "perception/detectors.h"
#include "perception/options_json.h"
#include "perception/pipeline.h"
#ifdef IRONKIT_HAVE_RENDER
#include "render/figures.h"
#endif

namespace ironkit::cli {

namespace {

struct ScanOutcome {
  std::string scan, outdir;
  std::string status;   // ok, no_wrinkles, no_plane, no_garment, error
  std::string message;  // the error or the result's message
  int exit_code = 0;    // as a single-scan run would exit
  double seconds = 0.0;
};

// The per-scan figures of --figures LIST ("" or "all": every figure that needs no ground truth).
std::vector<std::string> FigureNames(const std::string& figures) {
  if (figures.empty() || figures == "all") return {"scene", "plane", "garment", "wild3d", "wild2d"};
  std::vector<std::string> names;
  std::stringstream ss(figures);
  for (std::string f; std::getline(ss, f, ',');) names.push_back(f);
  return names;
}

// One scan: read, perceive, write OUTDIR. Exit code 0, or 4 for no plane / no garment (one
// error line naming the file). @throws on bad input (the caller prints the error line).
ScanOutcome PerceiveOne(const std::string& scan_path, const DepthFrameOptions& frame, const std::string& outdir,
                        const PerceptionOptions& options, bool no_images, const std::string& figures,
                        bool want_figures, bool quiet,
                        const std::string& prefix) {
  Timer load_timer;
  const Scan scan = ReadScanInput(scan_path, frame);
  log::Progress("[perceive] " + prefix + "load " + std::to_string(load_timer.Seconds()) + " s (" +
                std::to_string(scan.size()) + " points, " + std::to_string(scan.dropped_nonfinite) +
                " non-finite dropped)");
  const PerceptionResult result = RunPerception(scan, options);
  for (const std::string& w : result.warnings) log::Warning("[perceive] " + scan_path + ": " + w);
  WritePerceptionOutputs(outdir, scan, result, options, FrameJson(scan_path, scan, frame), /*images=*/!no_images);
  if (want_figures) {
#ifdef IRONKIT_HAVE_RENDER
    const std::vector<std::string> names = FigureNames(figures);
    std::filesystem::create_directories(outdir + "/figures");
    for (const auto& [name, file] :
         render::WriteScanFigures(scan, result, nullptr, outdir + "/figures", "", render::FigureOptions{}, names))
      if (!quiet) std::printf("  figure %s: %s\n", name.c_str(), file.c_str());
#else
    throw Error("--figures needs a build with the render module (VTK + OSMesa)");
#endif
  }
  if (!quiet) std::printf("%s%s: %s\n", prefix.c_str(), scan_path.c_str(), result.BriefReport().c_str());
  ScanOutcome outcome;
  outcome.status = ToString(result.status);
  outcome.message = result.message;
  // No board or no garment: nothing to iron, so a caller must not go on as if a path came out.
  // result.json is still written (it says why); a flat garment (no_wrinkles) is a result.
  if (result.status == PerceptionStatus::kNoPlane || result.status == PerceptionStatus::kNoGarment) {
    std::fprintf(stderr, "ironkit perceive: error: %s%s: %s: %s\n", prefix.c_str(), scan_path.c_str(),
                 ToString(result.status), result.message.c_str());
    outcome.exit_code = kExitNothingToIron;
    return outcome;
  }
  if (!quiet && !result.message.empty()) std::printf("  %s\n", result.message.c_str());
  return outcome;
}

// --from-list: one scan path per line; blank lines and lines starting with # are skipped.
std::vector<std::string> ReadScanList(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw FileError(file, "cannot open scan list (missing or unreadable)");
  std::vector<std::string> paths;
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto last = line.find_last_not_of(" \t\r");
    paths.push_back(line.substr(first, last - first + 1));
  }
  if (paths.empty()) throw FileError(file, "scan list names no scan");
  return paths;
}

// OUTDIR subfolder of each scan: its name (ScanName: the file stem, without ".depth" for a
// depth frame), made safe and unique across the whole batch before anything is written
// (issue 27): a name of dots only ("." / ".." from "..ply" / "...ply") or empty becomes "scan",
// a reserved name (summary.json) gets a "scan_" prefix; the first scan of a name keeps it, and
// later ones get _2, _3, ... skipping every name another scan of the batch already has
// (d1/x.ply d2/x.ply d3/x_2.ply -> x, x_3, x_2); bytes that are not UTF-8 are written \xHH.
std::vector<std::string> ScanOutputDirs(const std::vector<std::string>& scans) {
  std::vector<std::string> base, dirs(scans.size());
  for (const std::string& s : scans) {
    // Bytes that are not UTF-8 as \xHH, so that the folder's name is exactly what summary.json says.
    std::string stem = EscapeInvalidUtf8(ScanName(s), /*one_line=*/true);
    if (stem.find_first_not_of('.') == std::string::npos) stem = "scan";
    std::string lower = stem;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower == "summary.json") stem = "scan_" + stem;
    base.push_back(stem);
  }
  std::set<std::string> taken;
  for (std::size_t i = 0; i < scans.size(); ++i)
    if (taken.insert(base[i]).second) dirs[i] = base[i];
  for (std::size_t i = 0; i < scans.size(); ++i) {
    for (int n = 2; dirs[i].empty(); ++n)
      if (taken.insert(base[i] + "_" + std::to_string(n)).second) dirs[i] = base[i] + "_" + std::to_string(n);
  }
  return dirs;
}

// OUTDIR/summary.json and the summary line; the batch's exit code: 1 when any scan failed,
// else 4 when any found no plane or garment, else 0.
int WriteBatchSummary(const std::string& outdir, const std::vector<ScanOutcome>& outcomes, double seconds,
                      bool quiet) {
  std::map<std::string, int> counts;
  int exit_code = 0;
  nlohmann::json scans = nlohmann::json::array();
  for (const ScanOutcome& o : outcomes) {
    ++counts[o.status];
    if (o.exit_code == 1) exit_code = 1;
    if (o.exit_code == kExitNothingToIron && exit_code == 0) exit_code = kExitNothingToIron;
    // File names are bytes: JSON gets them with invalid UTF-8 written as \xHH (core/text.h).
    scans.push_back({{"scan", EscapeInvalidUtf8(o.scan)}, {"output", EscapeInvalidUtf8(o.outdir)}, {"status", o.status},
                     {"message", EscapeInvalidUtf8(o.message)}, {"seconds", o.seconds}});
  }
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.2f", seconds);
  std::string line = "perceive: " + std::to_string(outcomes.size()) + " scans in " + secs + " s:";
  bool first = true;
  for (const auto& [status, n] : counts) {
    line += (first ? " " : ", ") + std::to_string(n) + " " + status;
    first = false;
  }
  std::error_code ec;
  std::filesystem::create_directories(outdir, ec);
  const std::string summary_path = (std::filesystem::path(outdir) / "summary.json").string();
  std::ofstream out(summary_path);
  if (!out) throw FileError(summary_path, "cannot open for writing");
  nlohmann::json counts_json(counts);
  out << nlohmann::json{{"scans", scans}, {"counts", counts_json}, {"seconds", seconds}}.dump(2) << "\n";
  if (!quiet) std::printf("%s (summary.json)\n", line.c_str());
  return exit_code;
}

}  // namespace


int RunPerceive(int argc, char** argv) {
  CLI::App app{
      "Run the paper's perception (Estevez et al. 2017, II-A) on a stored scan and write the ironing path.\n"
      "Stages: board-plane RANSAC -> k-means garment segmentation -> Euclidean cleanup -> normals ->\n"
      "descriptor (WiLD) -> top-view projection -> closing -> thresholds -> Zhang-Suen skeleton -> path.\n"
      "Defaults are the paper's (III-B): RANSAC 0.02, normal radius 0.02, WiLD radius 0.03,\n"
      "thresholds 0.4 < WiLD < 0.95, erosion element 11; --detector wild adds ironkit's fixes (README\n"
      "deviations table), --preset paper is the paper's pipeline exactly. The default detector is\n"
      "'height' (relief above the flat cloth; better than WiLD on every split we measured, see README).\n"
      "Exit: 0 done (status ok or no_wrinkles), 1 error (bad input), 2 usage, 4 no board plane or no\n"
      "garment found (result.json is still written).\n"
      "Many scans in one process: ironkit perceive A.ply B.ply ... -o OUTDIR (or --from-list FILE) writes\n"
      "OUTDIR/<scan name>/ per scan and OUTDIR/summary.json; one scan's error is that scan's line, the others\n"
      "carry on; exit 1 when any scan failed, else 4 when any found no plane/garment, else 0.",
      "ironkit perceive"};
  std::vector<std::string> scan_paths;
  std::string outdir, config, robot, up, detector, list_file, preset;
  std::vector<std::string> settings;
  int threads = 0;
  bool quiet = false, progress = false, print_options = false, no_images = false;
  std::string figures;
  DepthFrameOptions frame;
  app.add_option("SCAN", scan_paths, "input scan(s) (.ply ascii/binary, .pcd, depth frame NAME.depth.png)");
  AddFrameOptions(app, frame);
  app.add_option("--from-list", list_file,
                 "file listing scans, one path per line (blank lines and # comments skipped; relative paths "
                 "from the current directory); results go to OUTDIR/<scan name>/");
  app.add_option("-o,--output", outdir, "output directory (result.json, garment.ply, images, path.csv)")->required();
  app.add_option("--detector", detector, "wrinkle detector (default height; wild = the paper's method): " + [] {
    std::string s;
    for (const auto& n : RegisteredDetectors()) s += (s.empty() ? "" : ", ") + n;
    return s;
  }());
  app.add_option("--preset", preset,
                 "paper: exactly the paper's pipeline with the paper's parameters (WiLD; every README "
                 "deviation at its paper value; --config and --set still apply on top)");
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
  app.add_flag("--no-images", no_images,
               "write result.json, garment.ply and path.csv only (no .tif/.png: image I/O is never loaded)");
  app.add_flag("--print-options", print_options, "print the options actually used as JSON and exit");
  app.add_flag("-q,--quiet", quiet, "only errors on stderr");
  app.add_flag("--progress", progress, "force progress lines on stderr even when not a terminal");
  if (const int rc = ParseCommandLine(app, argc, argv, quiet, progress, &threads); rc >= 0) return rc;
  if (!list_file.empty()) {
    const std::vector<std::string> listed = ReadScanList(list_file);
    scan_paths.insert(scan_paths.end(), listed.begin(), listed.end());
  }
  if (scan_paths.empty()) {
    std::fprintf(stderr, "ironkit perceive: error: no scan given (SCAN ... or --from-list FILE)\n");
    return 2;
  }
  const bool batch = scan_paths.size() > 1 || !list_file.empty();
#ifdef IRONKIT_HAVE_RENDER
  if (app.count("--figures") > 0) {  // before any scan is read, and without the renderer module
    try {
      render::CheckScanFigureNames(FigureNames(figures), /*labels_allowed=*/false);
    } catch (const Error& e) {
      std::fprintf(stderr, "ironkit perceive: --figures: %s\n", e.what());
      return 2;
    }
  }
#endif
  if (!ApplyPerceptionPreset("perceive", "--preset", preset, !detector.empty(), &detector, &settings)) return 2;
  const bool up_from_dataset = UpComesFromDataset(up, config, settings);
  // The options of one scan: its dataset.json may give the up axis.
  const auto options_for = [&](const std::string& scan_path) {
    const std::string scan_up =
        up_from_dataset ? UpArgumentFrom(eval::ReadDataset(scan_path).scans.front(), "perceive") : up;
    PerceptionOptions options = LoadPerceptionOptions(detector, config, settings, robot, scan_up, threads);
    if (up_from_dataset && !options.plane.estimate_up) options.plane.up_source = "dataset.json";
    return options;
  };
  if (print_options) {
    std::printf("%s\n", ToJson(options_for(scan_paths.front())).dump(2).c_str());
    return 0;
  }
  if (!batch) {
    const ScanOutcome outcome =
        PerceiveOne(scan_paths.front(), frame, outdir, options_for(scan_paths.front()), no_images, figures,
                    app.count("--figures") > 0, quiet, "");
    return outcome.exit_code;
  }
  // Options errors (bad --set, --config) are the command's, not a scan's: fail before the first scan.
  (void)LoadPerceptionOptions(detector, config, settings, robot, up_from_dataset ? "" : up, threads);
  const std::vector<std::string> dirs = ScanOutputDirs(scan_paths);
  std::vector<ScanOutcome> outcomes;
  Timer total;
  for (std::size_t i = 0; i < scan_paths.size(); ++i) {
    const std::string prefix = "[" + std::to_string(i + 1) + "/" + std::to_string(scan_paths.size()) + "] ";
    const std::string scan_outdir = (std::filesystem::path(outdir) / dirs[i]).string();
    // ScanOutputDirs gives one plain component: the folder lies inside OUTDIR.
    IRONKIT_CHECK(std::filesystem::path(dirs[i]).filename() == std::filesystem::path(dirs[i]) && dirs[i] != "." &&
                      dirs[i] != "..", "internal: scan folder '", dirs[i], "' would leave ", outdir);
    ScanOutcome outcome;
    Timer timer;
    try {
      outcome = PerceiveOne(scan_paths[i], frame, scan_outdir, options_for(scan_paths[i]), no_images, figures,
                            app.count("--figures") > 0, quiet, prefix);
    } catch (const std::exception& e) {  // this scan's error; the others carry on
      // One line whatever bytes the scan's name holds (a binary --from-list, a name not UTF-8).
      std::fprintf(stderr, "ironkit perceive: error: %s%s\n", prefix.c_str(), EscapeInvalidUtf8(e.what(), true).c_str());
      outcome.status = "error";
      outcome.message = e.what();
      outcome.exit_code = 1;
    }
    outcome.scan = scan_paths[i];
    outcome.outdir = scan_outdir;
    outcome.seconds = timer.Seconds();
    outcomes.push_back(outcome);
  }
  return WriteBatchSummary(outdir, outcomes, total.Seconds(), quiet);
}

}  // namespace ironkit::cli
